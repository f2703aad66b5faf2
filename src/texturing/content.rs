//! Procedural scene pieces for the walkthrough (paper IV, Fig. 5): trees, flowers, vases,
//! pillars and grass as plain mesh data, and [`meadow`], the whole scene laid out.
//!
//! Trunks, crowns, stems, petals, flower centres, vases and pillars are
//! [`lathe`](super::lathe) surfaces of B-spline contours ([`BSpline::interpolate`]), so each
//! piece is a handful of contour points. Stages: the builders ([`tree`], [`flower`], [`vase`],
//! [`pillar`], [`grass_tuft`]) return [`MeshData`]; [`meadow`] takes the terrain and pond of
//! [`super::terrain`] and scatters trees, flower beds, grass tufts and stone pieces over it by
//! dart throwing from a seed, returning mesh variants plus placements. Textures for them come from
//! [`super::textures`]. All output depends only on the arguments.
//!
//! Units are metres; y is up. Pure: std, glam, thiserror.

use core::f32::consts::{PI, TAU};

use glam::{Affine3A, Quat, Vec2, Vec3, Vec4};
use thiserror::Error;

use super::bspline::{BSpline, BSplineError};
use super::lathe::{LatheError, LatheSettings, Rows, lathe};
use super::mesh_data::MeshData;
use super::terrain::{Pond, Terrain, TerrainParams, backdrop, pond, terrain};

/// Why a scene piece could not be built.
/// ```
/// use bevy_walkthrough::texturing::content::{vase, ContentError};
/// assert!(matches!(vase(-1.0), Err(ContentError::Setting(_))));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContentError {
    /// A contour was rejected.
    #[error(transparent)]
    Spline(#[from] BSplineError),
    /// A lathe was rejected.
    #[error(transparent)]
    Lathe(#[from] LatheError),
    /// A parameter is out of range.
    #[error("invalid content parameter: {0}")]
    Setting(&'static str),
}

/// SplitMix64: a small seeded generator for layouts.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next_u64() >> 40) as f32 / (1u64 << 24) as f32)
    }
}

// ---------------------------------------------------------------------------------------------
// Lathe helpers
// ---------------------------------------------------------------------------------------------

pub(super) fn contour(
    points: &[(f32, f32)],
    ends: Option<(Vec2, Vec2)>,
) -> Result<BSpline<Vec2>, ContentError> {
    let data: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    Ok(BSpline::interpolate(&data, ends)?)
}

/// End tangents of a closed blob running from its south to its north pole.
const POLE_TO_POLE: Option<(Vec2, Vec2)> = Some((Vec2::X, Vec2::NEG_X));

/// Revolves `points` (interpolated) with `segments` around and rows within `tol`.
fn revolve(
    points: &[(f32, f32)],
    ends: Option<(Vec2, Vec2)>,
    segments: u32,
    tol: f32,
    caps: bool,
) -> Result<MeshData, ContentError> {
    let settings = LatheSettings {
        segments,
        rows: Rows::Adaptive { max_deviation: tol },
        caps,
        ..Default::default()
    };
    Ok(lathe(&contour(points, ends)?, &settings)?.mesh)
}

/// Inserts points on long legs of a polyline so no leg is much longer than the shortest one
/// (at most 64 legs' worth), for contours with very uneven spacing.
fn evenly_spaced(points: &[(f32, f32)]) -> Vec<(f32, f32)> {
    let pts: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    let legs: Vec<f32> = pts.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f32 = legs.iter().sum();
    let shortest = legs
        .iter()
        .copied()
        .filter(|l| *l > 0.0)
        .fold(f32::MAX, f32::min);
    let spacing = shortest.max(total / 64.0);
    let mut out = vec![points[0]];
    for (w, len) in pts.windows(2).zip(&legs) {
        let n = (len / spacing).round().max(1.0) as usize;
        for k in 1..=n {
            let q = w[0].lerp(w[1], k as f32 / n as f32);
            out.push((q.x, q.y));
        }
    }
    out
}

pub(super) fn positive(v: f32, what: &'static str) -> Result<f32, ContentError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ContentError::Setting(what))
    }
}

// ---------------------------------------------------------------------------------------------
// Trees, flowers, vases, pillars, grass
// ---------------------------------------------------------------------------------------------

/// The shape of a tree's crown.
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeKind, TreeParams};
/// let fir = tree(&TreeParams { kind: TreeKind::Conifer, ..Default::default() }).unwrap();
/// assert!(fir.canopy.triangle_count() > 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TreeKind {
    /// Several overlapping round crowns.
    Broadleaf,
    /// Three stacked cones.
    Conifer,
}

/// Parameters of [`tree`].
/// ```
/// use bevy_walkthrough::texturing::content::TreeParams;
/// let tall = TreeParams { height: 8.0, trunk_radius: 0.3, ..Default::default() };
/// assert_eq!(tall.seed, 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeParams {
    /// Crown shape.
    pub kind: TreeKind,
    /// Total height, metres.
    pub height: f32,
    /// Trunk radius at breast height, metres.
    pub trunk_radius: f32,
    /// Seed of the crown's variation.
    pub seed: u64,
}

impl Default for TreeParams {
    fn default() -> Self {
        Self {
            kind: TreeKind::Broadleaf,
            height: 5.0,
            trunk_radius: 0.18,
            seed: 1,
        }
    }
}

/// A tree as two meshes: the trunk (for the bark texture) and the crown (leaves texture).
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeParams};
/// let t = tree(&TreeParams::default()).unwrap();
/// assert!(t.trunk.vertex_count() < t.canopy.vertex_count());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// Trunk, base at the origin.
    pub trunk: MeshData,
    /// Crown.
    pub canopy: MeshData,
}

/// A tree whose trunk and crown are lathes of B-spline contours.
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeParams};
/// let t = tree(&TreeParams::default()).unwrap();
/// assert!(t.trunk.is_consistent() && t.canopy.is_consistent());
/// let top = t.canopy.positions.iter().map(|p| p.y).fold(0.0, f32::max);
/// assert!((top - 5.0).abs() < 0.5);
/// ```
pub fn tree(params: &TreeParams) -> Result<Tree, ContentError> {
    let h = positive(params.height, "tree height must be positive")?;
    let r = positive(params.trunk_radius, "trunk radius must be positive")?;
    let trunk_top = match params.kind {
        TreeKind::Broadleaf => 0.55 * h,
        TreeKind::Conifer => 0.35 * h,
    };
    let flare = [
        (1.7 * r, 0.0),
        (1.15 * r, 0.06 * h),
        (r, 0.2 * h),
        (0.75 * r, trunk_top),
        (0.45 * r, trunk_top + 0.1 * h),
    ];
    let mut trunk = revolve(&flare, None, 12, 0.004, true)?;
    // Bark texels roughly square: two repeats around, one per circumference along.
    for uv in &mut trunk.uvs {
        uv.x *= 2.0;
        uv.y *= (trunk_top + 0.1 * h) / (PI * r);
    }
    let mut rng = Rng(params.seed);
    let canopy = match params.kind {
        TreeKind::Broadleaf => broadleaf_crown(h, trunk_top, &mut rng)?,
        TreeKind::Conifer => conifer_crown(h, trunk_top, r)?,
    };
    Ok(Tree { trunk, canopy })
}

fn broadleaf_crown(h: f32, base: f32, rng: &mut Rng) -> Result<MeshData, ContentError> {
    let size = h - base;
    let mut crown = MeshData::default();
    for k in 0..4 {
        let rad = size * if k == 0 { 0.5 } else { rng.range(0.3, 0.4) };
        let blob = [
            (0.0, -rad),
            (0.8 * rad, -0.7 * rad),
            (rad, 0.0),
            (0.75 * rad, 0.65 * rad),
            (0.0, rad),
        ];
        let mut part = revolve(&blob, POLE_TO_POLE, 16, 0.01 * rad, false)?;
        let centre = if k == 0 {
            Vec3::new(0.0, h - 0.5 * size, 0.0)
        } else {
            let a = k as f32 * TAU / 3.0 + rng.range(-0.4, 0.4);
            Vec3::new(
                a.sin() * 0.45 * size,
                base + rng.range(0.35, 0.55) * size,
                a.cos() * 0.45 * size,
            )
        };
        let squash = Vec3::new(1.0, rng.range(0.75, 0.9), 1.0);
        part.transform(Affine3A::from_scale_rotation_translation(
            squash,
            Quat::from_rotation_y(rng.range(0.0, TAU)),
            centre,
        ));
        crown.append(&part);
    }
    Ok(crown)
}

fn conifer_crown(h: f32, base: f32, trunk_r: f32) -> Result<MeshData, ContentError> {
    let size = h - base;
    let mut crown = MeshData::default();
    for k in 0..3 {
        let (b, top) = (
            base + k as f32 * 0.25 * size,
            base + (0.5 + k as f32 * 0.25) * size,
        );
        let w = (0.42 - 0.1 * k as f32) * size;
        // A drooping cone: the rim hangs a little below the tier's base.
        let tier = [
            (trunk_r, b + 0.05 * size),
            (w, b - 0.03 * size),
            (0.55 * w, b + 0.25 * (top - b)),
            (0.0, top),
        ];
        crown.append(&revolve(&tier, None, 14, 0.01 * size, false)?);
    }
    Ok(crown)
}

/// Parameters of [`flower`].
/// ```
/// use bevy_walkthrough::texturing::content::{flower, FlowerParams};
/// use glam::Vec4;
/// let blue = FlowerParams { petal_color: Vec4::new(0.2, 0.3, 0.9, 1.0), ..Default::default() };
/// assert!(flower(&blue).unwrap().colors.contains(&blue.petal_color));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowerParams {
    /// Stem height, metres.
    pub height: f32,
    /// Number of petals (3..=16).
    pub petals: u32,
    /// Linear RGBA colour of the petals.
    pub petal_color: Vec4,
}

impl Default for FlowerParams {
    fn default() -> Self {
        Self {
            height: 0.35,
            petals: 6,
            petal_color: Vec4::new(0.9, 0.2, 0.35, 1.0),
        }
    }
}

/// A flower (stem, petals, centre) with vertex colours; base at the origin.
/// ```
/// use bevy_walkthrough::texturing::content::{flower, FlowerParams};
/// let f = flower(&FlowerParams::default()).unwrap();
/// assert_eq!(f.colors.len(), f.vertex_count());
/// ```
pub fn flower(params: &FlowerParams) -> Result<MeshData, ContentError> {
    let h = positive(params.height, "flower height must be positive")?;
    if !(3..=16).contains(&params.petals) {
        return Err(ContentError::Setting("a flower needs 3..=16 petals"));
    }
    let green = Vec4::new(0.15, 0.45, 0.1, 1.0);
    let mut out = revolve(
        &[(0.004, 0.0), (0.0035, 0.5 * h), (0.003, h)],
        None,
        6,
        0.0005,
        false,
    )?;
    out.set_color(green);
    let ball = [(0.0, -1.0), (0.7, -0.7), (1.0, 0.0), (0.7, 0.7), (0.0, 1.0)];
    let unit = revolve(&ball, POLE_TO_POLE, 10, 0.02, false)?;
    let mut centre = unit.clone();
    centre.transform(Affine3A::from_scale_rotation_translation(
        Vec3::new(0.018, 0.01, 0.018),
        Quat::IDENTITY,
        Vec3::Y * h,
    ));
    centre.set_color(Vec4::new(0.95, 0.8, 0.1, 1.0));
    out.append(&centre);
    for k in 0..params.petals {
        let mut petal = unit.clone();
        let spin = Quat::from_rotation_y(k as f32 * TAU / params.petals as f32);
        let tilt = Quat::from_rotation_x(-0.35);
        let place = Affine3A::from_rotation_translation(spin * tilt, Vec3::Y * h)
            * Affine3A::from_scale_rotation_translation(
                Vec3::new(0.012, 0.003, 0.03),
                Quat::IDENTITY,
                Vec3::Z * 0.035,
            );
        petal.transform(place);
        petal.set_color(params.petal_color);
        out.append(&petal);
    }
    Ok(out)
}

/// An amphora-like vase of the given height, base at the origin (a lathe; stone texture).
/// ```
/// let v = bevy_walkthrough::texturing::content::vase(0.6).unwrap();
/// assert!(v.is_consistent() && v.triangle_count() > 100);
/// ```
pub fn vase(height: f32) -> Result<MeshData, ContentError> {
    let h = positive(height, "vase height must be positive")?;
    // Outside from the foot up to the lip, then the inside back down to the axis.
    let p = [
        (0.0, 0.0),
        (0.16, 0.0),
        (0.2, 0.06),
        (0.32, 0.35),
        (0.28, 0.6),
        (0.14, 0.82),
        (0.12, 0.92),
        (0.18, 1.0),
        (0.16, 1.0),
        (0.105, 0.93),
        (0.11, 0.84),
        (0.0, 0.7),
    ];
    let pts: Vec<(f32, f32)> = p.iter().map(|(x, y)| (x * h, y * h)).collect();
    revolve(&pts, Some((Vec2::X, Vec2::NEG_X)), 32, 0.001 * h, false)
}

/// A column with base moulding, tapered shaft and capital, base at the origin.
/// ```
/// let p = bevy_walkthrough::texturing::content::pillar(3.0, 0.25).unwrap();
/// let top = p.positions.iter().map(|v| v.y).fold(0.0, f32::max);
/// assert!((top - 3.0).abs() < 1e-3);
/// ```
pub fn pillar(height: f32, radius: f32) -> Result<MeshData, ContentError> {
    let (h, r) = (
        positive(height, "pillar height must be positive")?,
        positive(radius, "pillar radius must be positive")?,
    );
    // Mouldings are short and the shaft is long: evening out the spacing keeps the uniform
    // spline from overshooting into loops at the joints.
    let p = [
        (1.45, 0.0),
        (1.45, 0.05),
        (1.3, 0.07),
        (1.25, 0.09),
        (1.05, 0.11),
        (1.0, 0.2),
        (0.9, 0.86),
        (0.95, 0.89),
        (1.3, 0.94),
        (1.45, 0.96),
        (1.45, 1.0),
    ];
    let pts = evenly_spaced(&p.map(|(x, y)| (x * r, y * h)));
    let mut m = revolve(&pts, None, 28, 0.002 * r, true)?;
    for uv in &mut m.uvs {
        uv.y *= h / (TAU * r);
    }
    Ok(m)
}

/// Linear colour of a grass blade at its root (in the shade of the tuft).
const BLADE_ROOT: Vec4 = Vec4::new(0.012, 0.05, 0.006, 1.0);
/// Linear colour of a blade's tip: a little lighter than the ground texture's greens, which
/// average about (0.02, 0.11, 0.01) in linear terms, so that lit tufts stay green.
const BLADE_TIP: Vec4 = Vec4::new(0.08, 0.22, 0.03, 1.0);

/// A tuft of `blades` curved grass blades (double-sided, vertex colours), base at the origin.
/// ```
/// let g = bevy_walkthrough::texturing::content::grass_tuft(8, 0.3, 1).unwrap();
/// assert_eq!(g.triangle_count(), 8 * 3 * 2);
/// ```
pub fn grass_tuft(blades: u32, height: f32, seed: u64) -> Result<MeshData, ContentError> {
    let h = positive(height, "grass height must be positive")?;
    if !(1..=64).contains(&blades) {
        return Err(ContentError::Setting("a tuft has 1..=64 blades"));
    }
    let mut rng = Rng(seed);
    let mut out = MeshData::default();
    for _ in 0..blades {
        let (yaw, lean) = (rng.range(0.0, TAU), rng.range(0.1, 0.6));
        let (len, width) = (h * rng.range(0.6, 1.0), h * rng.range(0.04, 0.07));
        let foot = Vec3::new(rng.range(-0.3, 0.3), 0.0, rng.range(-0.3, 0.3)) * h;
        let (dir, side) = (
            Vec3::new(yaw.sin(), 0.0, yaw.cos()),
            Vec3::new(yaw.cos(), 0.0, -yaw.sin()),
        );
        let base = out.positions.len() as u32;
        for k in 0..=3u32 {
            let t = k as f32 / 3.0;
            let centre = foot + Vec3::Y * len * t + dir * lean * len * t * t;
            let half = side * width * (1.0 - t) * 0.5;
            let normal = (dir * -0.3 + Vec3::Y).normalize();
            let colour = BLADE_ROOT.lerp(BLADE_TIP, t);
            for (s, u) in [(-1.0, 0.0), (1.0, 1.0)] {
                out.positions.push(centre + half * s);
                out.normals.push(normal);
                out.uvs.push(Vec2::new(u, 1.0 - t));
                out.tangents.push(side.extend(1.0));
                out.colors.push(colour);
            }
        }
        for k in 0..3 {
            let v = base + 2 * k;
            out.indices.extend([v, v + 1, v + 2, v + 1, v + 3, v + 2]);
        }
    }
    Ok(out)
}

/// How many morph targets [`grass_sway`] makes.
pub const SWAY_TARGETS: usize = 5;

/// The wind displacements of grass made by [`grass_tuft`], as [`SWAY_TARGETS`] morph targets
/// for a wind whose waves roll along +x, one wave of the sway along x every `wavelength`
/// metres (the sway along z is 1.6 times slower, so its waves are 1.6 times longer).
///
/// A full gust moves a vertex by `D = tip · h²` along its axis, where `h` is the height up the
/// blade (`uv.y` runs from 1 at the root to 0 at the tip): roots stay put, tips move `tip`
/// metres. With `β = 2π x / wavelength`, how far the wave lags at the vertex's `x`, the
/// targets are, per vertex:
/// - target 0: `D` along x, the steady lean;
/// - targets 1 and 2: `D cos β` and `−D sin β` along x, the wave's two quadrature parts;
/// - targets 3 and 4: `D cos(β / 1.6)` and `D sin(β / 1.6)` along z.
///
/// Weighted by `Wind::weights`, each vertex then sways with the waves as they pass its `x`:
/// the tufts of one mesh lean one after another instead of all at once.
/// ```
/// use bevy_walkthrough::texturing::content::{grass_sway, grass_tuft};
/// let g = grass_tuft(3, 0.3, 1).unwrap();
/// let [lean, wave_cos, _, z, _] = grass_sway(&g, 0.1, 11.0);
/// assert_eq!(lean.len(), g.vertex_count());
/// let (root, tip) = (g.uvs.iter().position(|uv| uv.y == 1.0).unwrap(), 6);
/// assert_eq!(lean[root].length(), 0.0);
/// assert!((lean[tip].x - 0.1).abs() < 1e-6);
/// assert!(z[tip].length() <= 0.1 + 1e-6 && z[tip].x == 0.0);
/// // A quarter wavelength further along x, the wave's parts trade places.
/// let mut far = g.clone();
/// far.positions.iter_mut().for_each(|p| p.x += 2.75);
/// let [_, far_cos, far_sin, ..] = grass_sway(&far, 0.1, 11.0);
/// assert!(wave_cos[tip].x > 0.09 && far_cos[tip].x.abs() < 0.02 && far_sin[tip].x < -0.09);
/// ```
pub fn grass_sway(grass: &MeshData, tip: f32, wavelength: f32) -> [Vec<Vec3>; SWAY_TARGETS] {
    let k = std::f32::consts::TAU / wavelength.max(1e-3);
    let target = |f: &dyn Fn(f32) -> Vec3| -> Vec<Vec3> {
        grass
            .positions
            .iter()
            .zip(&grass.uvs)
            .map(|(p, uv)| f(k * p.x) * tip * (1.0 - uv.y).clamp(0.0, 1.0).powi(2))
            .collect()
    };
    [
        target(&|_| Vec3::X),
        target(&|b| Vec3::X * b.cos()),
        target(&|b| Vec3::X * -b.sin()),
        target(&|b| Vec3::Z * (b / 1.6).cos()),
        target(&|b| Vec3::Z * (b / 1.6).sin()),
    ]
}

// ---------------------------------------------------------------------------------------------
// A whole meadow
// ---------------------------------------------------------------------------------------------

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
/// 7 trees, 14 flower beds, 1,000 grass tufts in patches of [`GRASS_PATCH`] metres, a vase and
/// two pillars by the water).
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
    let trees = vec![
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
    ];
    let spots = scatter(&mut rng, 7, 16.0, 4.0, &keep_out);
    let tree_placements = place(&terrain, &spots, trees.len(), &mut rng, 0.85..1.2);
    // Linear albedos kept near the foliage's, so that the sun does not bleach them white.
    let colours = [
        Vec4::new(0.32, 0.03, 0.06, 1.0),
        Vec4::new(0.34, 0.25, 0.02, 1.0),
        Vec4::new(0.14, 0.05, 0.32, 1.0),
    ];
    let flowers = colours
        .iter()
        .map(|c| {
            flower(&FlowerParams {
                height: 0.45,
                petal_color: *c,
                ..Default::default()
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let shore = [(p.centre, p.radius + 0.3)];
    let beds = scatter(&mut rng, 14, 14.0, 3.0, &shore);
    let flower_spots = flower_beds(&mut rng, beds, &shore);
    let flower_placements = place(&terrain, &flower_spots, flowers.len(), &mut rng, 0.8..1.3);
    let mut tufts = Vec::new();
    for spot in scatter(&mut rng, 1000, 17.0, 0.5, &[(p.centre, p.radius * 0.9)]) {
        let mut tuft = grass_tuft(7, rng.range(0.2, 0.4), rng.next_u64())?;
        tuft.transform(Affine3A::from_rotation_translation(
            Quat::from_rotation_y(rng.range(0.0, TAU)),
            Vec3::new(spot.x, terrain.height_at(spot.x, spot.y) - 0.02, spot.y),
        ));
        tufts.push((spot, tuft));
    }
    let grass = grass_patches(&terrain, tufts);
    let stones = vec![vase(0.7)?, pillar(2.6, 0.22)?];
    let by_water = |a: f32, r: f32| p.centre + Vec2::new(a.sin(), a.cos()) * r;
    let stone_spots = [
        by_water(2.2, p.radius + 0.8),
        by_water(3.4, p.radius + 1.2),
        by_water(4.0, p.radius + 1.2),
    ];
    let stone_placements = stone_spots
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
        .collect();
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

/// Edge length of a grass patch, metres.
pub const GRASS_PATCH: f32 = 8.0;

/// Tufts merged into one mesh per square patch of the ground.
/// ```
/// use bevy_walkthrough::texturing::content::{meadow, GRASS_PATCH};
/// let m = meadow(1).unwrap();
/// let p = &m.grass[0];
/// // Vertices are relative to the patch centre and stay within the patch (plus a blade).
/// assert!(p.mesh.positions.iter().all(|v| v.x.abs() <= GRASS_PATCH / 2.0 + 0.3));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct GrassPatch {
    /// Centre of the patch on the ground, in the meadow's space.
    pub centre: Vec3,
    /// The patch's tufts, relative to `centre`.
    pub mesh: MeshData,
}

/// Groups world-space `tufts` (each with its ground spot) into [`GRASS_PATCH`] squares, in
/// order of the squares along x, then z.
fn grass_patches(terrain: &Terrain, tufts: Vec<(Vec2, MeshData)>) -> Vec<GrassPatch> {
    let cell = |v: f32| (v / GRASS_PATCH).floor() as i32;
    let mut cells: Vec<((i32, i32), MeshData)> = Vec::new();
    for (spot, tuft) in tufts {
        let key = (cell(spot.x), cell(spot.y));
        match cells.iter_mut().find(|(k, _)| *k == key) {
            Some((_, mesh)) => mesh.append(&tuft),
            None => cells.push((key, tuft)),
        }
    }
    cells.sort_by_key(|(k, _)| *k);
    cells
        .into_iter()
        .map(|((i, j), mut mesh)| {
            let (x, z) = (
                (i as f32 + 0.5) * GRASS_PATCH,
                (j as f32 + 0.5) * GRASS_PATCH,
            );
            let centre = Vec3::new(x, terrain.height_at(x, z), z);
            mesh.transform(Affine3A::from_translation(-centre));
            GrassPatch { centre, mesh }
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_outward(m: &MeshData) {
        assert!(m.is_consistent());
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let face = (b - a).cross(c - a);
            // At sharp creases smooth normals lean away from the face; a reversed winding
            // would disagree with all three.
            let agrees = t.iter().any(|&v| face.dot(m.normals[v as usize]) > 0.0);
            assert!(face.length() < 1e-12 || agrees, "{a} {b} {c}");
        }
    }

    #[test]
    fn trees_flowers_vases_pillars_and_grass_are_well_formed() {
        for kind in [TreeKind::Broadleaf, TreeKind::Conifer] {
            let t = tree(&TreeParams {
                kind,
                height: 6.0,
                ..Default::default()
            })
            .unwrap();
            assert_outward(&t.trunk);
            assert_outward(&t.canopy);
            let low = t
                .trunk
                .positions
                .iter()
                .map(|p| p.y)
                .fold(f32::MAX, f32::min);
            let top = t.canopy.positions.iter().map(|p| p.y).fold(0.0, f32::max);
            assert!(
                low.abs() < 1e-4 && (top - 6.0).abs() < 0.6,
                "{kind:?}: {low} {top}"
            );
        }
        let f = flower(&FlowerParams {
            petals: 5,
            ..Default::default()
        })
        .unwrap();
        assert_outward(&f);
        let petal_colour = FlowerParams::default().petal_color;
        let petal_vertices = f.colors.iter().filter(|c| **c == petal_colour).count();
        let centre_vertices = f.colors.iter().filter(|c| c.x > 0.9 && c.y > 0.7).count();
        assert_eq!(petal_vertices, 5 * centre_vertices);
        for m in [vase(0.6).unwrap(), pillar(3.0, 0.3).unwrap()] {
            assert_outward(&m);
        }
        let g = grass_tuft(5, 0.3, 9).unwrap();
        assert!(g.is_consistent() && g.colors.len() == g.vertex_count());
        assert!(g.positions.iter().all(|p| p.y >= 0.0 && p.y <= 0.3 + 1e-5));
        assert!(
            tree(&TreeParams {
                height: -1.0,
                ..Default::default()
            })
            .is_err()
        );
        assert!(
            flower(&FlowerParams {
                petals: 40,
                ..Default::default()
            })
            .is_err()
        );
        assert!(grass_tuft(0, 0.3, 1).is_err() && vase(f32::NAN).is_err());
    }

    #[test]
    fn meadow_is_deterministic_and_keeps_things_out_of_the_water() {
        let m = meadow(3).unwrap();
        assert_eq!(m, meadow(3).unwrap());
        let p = m.terrain.params.pond.unwrap();
        assert_eq!(m.tree_placements.len(), 7);
        for pl in m
            .tree_placements
            .iter()
            .chain(&m.flower_placements)
            .chain(&m.stone_placements)
        {
            let at = pl.transform.translation;
            assert!(Vec2::new(at.x, at.z).distance(p.centre) > p.radius);
            assert!((at.y - m.terrain.height_at(at.x, at.z)).abs() < 0.05);
        }
        assert!(m.grass.len() >= 9);
        assert!(m.grass.iter().all(|p| p.mesh.is_consistent()));
        let vertices: usize = m.grass.iter().map(|p| p.mesh.vertex_count()).sum();
        assert!(vertices > 1000);
    }
}
