//! The whole meadow: terrain, pond and backdrop, with trees, flower beds, grass and stone
//! pieces scattered over it by dart throwing from one seed.

use core::f32::consts::TAU;

use glam::{Affine3A, Quat, Vec2, Vec3, Vec4};

use super::super::terrain::{Pond, PondParams, Terrain, TerrainParams, backdrop, pond, terrain};
use super::grass::grass_patches;
use super::{
    ContentError, FlowerParams, GrassPatch, Rng, Tree, TreeKind, TreeParams, flower, grass_tuft,
    pillar, tree, vase,
};
use crate::mesh::core::MeshData;

/// One instance of a mesh variant.
/// ```
/// use bevy_walkthrough::texturing::content::Placement;
/// use glam::{Affine3A, Vec3};
/// let p = Placement { variant: 0, transform: Affine3A::from_translation(Vec3::X) };
/// assert_eq!(p.transform.translation, Vec3::X.into());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Index into the variant list.
    pub variant: usize,
    /// World transform.
    pub transform: Affine3A,
}

/// The Fig. 5 scene as data: meshes (variants) and where to put them.
/// ```no_run
/// let m = bevy_walkthrough::texturing::content::meadow(2).unwrap();
/// for p in &m.tree_placements {
///     let _trunk = &m.trees[p.variant].trunk; // spawn with p.transform
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Meadow {
    /// Ground with a pond basin (grass texture).
    pub terrain: Terrain,
    /// The land round the terrain, out into the fog ([`backdrop`]; grass texture).
    pub backdrop: MeshData,
    /// Water and bed.
    pub pond: Pond,
    /// Tree variants (trunk: bark, canopy: leaves).
    pub trees: Vec<Tree>,
    /// Where trees stand.
    pub tree_placements: Vec<Placement>,
    /// Flower variants (vertex colours).
    pub flowers: Vec<MeshData>,
    /// Where flowers stand.
    pub flower_placements: Vec<Placement>,
    /// The grass tufts, merged into one mesh per patch of the ground (vertex colours,
    /// double-sided).
    pub grass: Vec<GrassPatch>,
    /// Stone pieces: `[vase, pillar]` (stone texture).
    pub stones: Vec<MeshData>,
    /// Where stone pieces stand.
    pub stone_placements: Vec<Placement>,
}

/// How far the meadow's backdrop reaches from its centre, metres (the haze hides it by then).
pub const BACKDROP_REACH: f32 = 300.0;
/// The highest its ridges rise above the hills, metres.
pub const BACKDROP_RISE: f32 = 9.0;

/// Lays out the walkthrough's meadow from `seed` (terrain 40 m and the land round it, pond,
/// 7 trees, 14 flower beds, 1,000 grass tufts in patches of [`GRASS_PATCH`](super::GRASS_PATCH)
/// metres, a vase and two pillars by the water).
/// ```no_run
/// let m = bevy_walkthrough::texturing::content::meadow(1).unwrap();
/// assert_eq!(m.tree_placements.len(), 7);
/// ```
pub fn meadow(seed: u64) -> Result<Meadow, ContentError> {
    let terrain = terrain(&TerrainParams::default())?;
    let pond = pond(&terrain)?.ok_or(ContentError::Setting("the default terrain has a pond"))?;
    let p = terrain
        .params
        .pond
        .ok_or(ContentError::Setting("the default terrain has a pond"))?;
    let mut rng = Rng(seed);
    let keep_out = [(p.centre, p.radius + 1.5)];
    let trees = tree_variants(seed)?;
    let spots = scatter(&mut rng, 7, 16.0, 4.0, &keep_out);
    let tree_placements = place(&terrain, &spots, trees.len(), &mut rng, 0.85..1.2);
    let flowers = flower_variants()?;
    let shore = [(p.centre, p.radius + 0.3)];
    let beds = scatter(&mut rng, 14, 14.0, 3.0, &shore);
    let flower_spots = flower_beds(&mut rng, beds, &shore);
    let flower_placements = place(&terrain, &flower_spots, flowers.len(), &mut rng, 0.8..1.3);
    let grass = meadow_grass(&terrain, p, &mut rng)?;
    let stones = vec![vase(0.7)?, pillar(2.6, 0.22)?];
    let stone_placements = stone_placements(&terrain, p);
    Ok(Meadow {
        backdrop: backdrop(&terrain.params, BACKDROP_REACH, BACKDROP_RISE)?,
        terrain,
        pond,
        trees,
        tree_placements,
        flowers,
        flower_placements,
        grass,
        stones,
        stone_placements,
    })
}

/// The meadow's three tree variants: two broadleaves and a conifer, seeded from `seed`.
fn tree_variants(seed: u64) -> Result<Vec<Tree>, ContentError> {
    Ok(vec![
        tree(&TreeParams {
            seed,
            ..Default::default()
        })?,
        tree(&TreeParams {
            height: 6.5,
            trunk_radius: 0.22,
            seed: seed + 1,
            ..Default::default()
        })?,
        tree(&TreeParams {
            kind: TreeKind::Conifer,
            height: 7.0,
            trunk_radius: 0.2,
            seed: seed + 2,
        })?,
    ])
}

/// The meadow's flower variants, one per petal colour.
fn flower_variants() -> Result<Vec<MeshData>, ContentError> {
    // Linear albedos kept near the foliage's, so that the sun does not bleach them white.
    let colours = [
        Vec4::new(0.32, 0.03, 0.06, 1.0),
        Vec4::new(0.34, 0.25, 0.02, 1.0),
        Vec4::new(0.14, 0.05, 0.32, 1.0),
    ];
    colours
        .iter()
        .map(|c| {
            flower(&FlowerParams {
                height: 0.45,
                petal_color: *c,
                ..Default::default()
            })
        })
        .collect::<Result<Vec<_>, _>>()
}

/// 1,000 grass tufts off the water, set on the ground and merged into patches.
fn meadow_grass(
    terrain: &Terrain,
    p: PondParams,
    rng: &mut Rng,
) -> Result<Vec<GrassPatch>, ContentError> {
    let mut tufts = Vec::new();
    for spot in scatter(rng, 1000, 17.0, 0.5, &[(p.centre, p.radius * 0.9)]) {
        let mut tuft = grass_tuft(7, rng.range(0.2, 0.4), rng.next_u64())?;
        tuft.transform(Affine3A::from_rotation_translation(
            Quat::from_rotation_y(rng.range(0.0, TAU)),
            Vec3::new(spot.x, terrain.height_at(spot.x, spot.y) - 0.02, spot.y),
        ));
        tufts.push((spot, tuft));
    }
    Ok(grass_patches(terrain, tufts))
}

/// Where the vase and the two pillars stand by the water.
fn stone_placements(terrain: &Terrain, p: PondParams) -> Vec<Placement> {
    let by_water = |a: f32, r: f32| p.centre + Vec2::new(a.sin(), a.cos()) * r;
    let stone_spots = [
        by_water(2.2, p.radius + 0.8),
        by_water(3.4, p.radius + 1.2),
        by_water(4.0, p.radius + 1.2),
    ];
    stone_spots
        .iter()
        .zip([0, 1, 1])
        .map(|(s, variant)| Placement {
            variant,
            transform: Affine3A::from_translation(Vec3::new(
                s.x,
                terrain.height_at(s.x, s.y) - 0.02,
                s.y,
            )),
        })
        .collect()
}

/// Up to `count` points in the square `[-half, half]²`, at least `spacing` apart and outside
/// every `(centre, radius)` of `avoid` (dart throwing with a bounded number of tries).
fn scatter(
    rng: &mut Rng,
    count: usize,
    half: f32,
    spacing: f32,
    avoid: &[(Vec2, f32)],
) -> Vec<Vec2> {
    let mut out: Vec<Vec2> = Vec::with_capacity(count);
    for _ in 0..count * 40 {
        if out.len() == count {
            break;
        }
        let p = Vec2::new(rng.range(-half, half), rng.range(-half, half));
        let free = avoid.iter().all(|(c, r)| p.distance(*c) > *r)
            && out.iter().all(|q| q.distance(p) >= spacing);
        if free {
            out.push(p);
        }
    }
    out
}

/// Flowers per bed, and a bed's radius in metres.
const BED: (usize, f32) = (9, 1.1);

/// Up to [`BED`]`.0` flower spots around each of `centres`, none in `avoid`.
fn flower_beds(rng: &mut Rng, centres: Vec<Vec2>, avoid: &[(Vec2, f32)]) -> Vec<Vec2> {
    let (per_bed, radius) = BED;
    let mut out = Vec::with_capacity(centres.len() * per_bed);
    for c in centres {
        for _ in 0..per_bed {
            let (a, r) = (rng.range(0.0, TAU), radius * rng.range(0.0, 1.0).sqrt());
            let at = c + Vec2::new(a.cos(), a.sin()) * r;
            if avoid.iter().all(|(q, keep)| at.distance(*q) > *keep) {
                out.push(at);
            }
        }
    }
    out
}

fn place(
    terrain: &Terrain,
    spots: &[Vec2],
    variants: usize,
    rng: &mut Rng,
    scale: core::ops::Range<f32>,
) -> Vec<Placement> {
    spots
        .iter()
        .enumerate()
        .map(|(i, s)| Placement {
            variant: i % variants,
            transform: Affine3A::from_scale_rotation_translation(
                Vec3::splat(rng.range(scale.start, scale.end)),
                Quat::from_rotation_y(rng.range(0.0, TAU)),
                Vec3::new(s.x, terrain.height_at(s.x, s.y) - 0.03, s.y),
            ),
        })
        .collect()
}
