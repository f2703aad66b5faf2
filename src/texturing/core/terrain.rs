//! A heightfield terrain patch with a pond basin, and the pond's water and bed (paper IV,
//! Fig. 5: "the water body can map the scene in the sky … the river bottom can be seen").
//!
//! Stages: [`terrain`] samples rolling hills (seeded fractal noise) on a square grid, carves a
//! round basin `rim - (depth + bank)(1 - r²/R²)²` where a pond is asked for (zero slope at the
//! rim, so the flat triangles follow it without a crease), and gives the mesh smooth normals
//! and world-scale planar UVs (the grass texture tiles every `texture_tile` metres);
//! [`Terrain::height_at`] interpolates on the same triangles, for placing things on it.
//! [`pond`] then builds the bed as a lathe of the basin's profile, lifted just enough to clear
//! the terrain's triangles, and the water as a flat disc at the water level with planar UVs
//! for a normal map. [`backdrop`] runs the same hills on round the patch, rising into ridges,
//! out into the distance fog, so that the land does not end at the patch's edge.
//!
//! Units are metres; y is up. Pure: std, glam, thiserror.

use glam::{Affine3A, Vec2, Vec3};

use super::content::{ContentError, contour, positive};
use super::lathe::{LatheSettings, Rows, lathe};
use super::projection::{Facing, PlanarMapping};
use super::textures::fbm;
use crate::mesh::core::MeshData;

/// A pond carved into the terrain.
/// ```
/// use bevy_walkthrough::texturing::terrain::{terrain, PondParams, TerrainParams};
/// use glam::Vec2;
/// let pond = PondParams { centre: Vec2::ZERO, radius: 3.0, depth: 0.5 };
/// let t = terrain(&TerrainParams { resolution: 16, pond: Some(pond), ..Default::default() }).unwrap();
/// assert!(t.water_level.is_some());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PondParams {
    /// Centre on the ground plane (x, z).
    pub centre: Vec2,
    /// Radius of the basin, metres.
    pub radius: f32,
    /// Water depth at the centre, metres.
    pub depth: f32,
}

/// Parameters of [`terrain`].
/// ```
/// use bevy_walkthrough::texturing::terrain::TerrainParams;
/// let flat = TerrainParams { relief: 0.0, pond: None, ..Default::default() };
/// assert_eq!(flat.size, 40.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainParams {
    /// Side length of the square patch, centred on the origin, metres.
    pub size: f32,
    /// Grid cells per side (1..=1024).
    pub resolution: u32,
    /// Height of the rolling hills, metres.
    pub relief: f32,
    /// World size of one grass texture repeat, metres.
    pub texture_tile: f32,
    /// Noise seed.
    pub seed: u32,
    /// An optional pond basin.
    pub pond: Option<PondParams>,
}

impl Default for TerrainParams {
    fn default() -> Self {
        Self {
            size: 40.0,
            resolution: 96,
            relief: 1.2,
            texture_tile: 4.0,
            seed: 7,
            pond: Some(PondParams {
                centre: Vec2::new(3.0, -2.0),
                radius: 5.0,
                depth: 0.9,
            }),
        }
    }
}

/// A heightfield patch: its mesh and the grid it was made from.
/// ```
/// use bevy_walkthrough::texturing::terrain::{terrain, TerrainParams};
/// let t = terrain(&TerrainParams { resolution: 8, ..Default::default() }).unwrap();
/// assert_eq!(t.heights.len(), 81);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// Mesh with world-scale UVs (grass texture).
    pub mesh: MeshData,
    /// `(resolution + 1)²` heights, row-major in z then x.
    pub heights: Vec<f32>,
    /// The parameters it was built with.
    pub params: TerrainParams,
    /// Water level of the pond (if any): the height of the basin's rim minus its bank.
    pub water_level: Option<f32>,
}

/// How far the pond's rim stands above its water.
const BANK: f32 = 0.15;
/// Least gap between the pond bed and the terrain under it (against depth fighting).
const BED_GAP: f32 = 0.01;

/// How far the bed floats above the true basin: the gap plus the most the terrain's flat
/// triangles (diagonal `√2 cell`) can rise above a basin of largest curvature `8 (d + b) / R²`.
fn bed_lift(params: &TerrainParams, pond: PondParams) -> f32 {
    let cell = params.size / params.resolution as f32;
    let curvature = 8.0 * (pond.depth + BANK) / (pond.radius * pond.radius);
    BED_GAP + curvature * 2.0 * cell * cell / 8.0
}

/// Builds a heightfield terrain patch, with a pond basin if asked.
/// ```
/// use bevy_walkthrough::texturing::terrain::{terrain, TerrainParams};
/// let t = terrain(&TerrainParams { resolution: 16, ..Default::default() }).unwrap();
/// assert_eq!(t.mesh.vertex_count(), 17 * 17);
/// let level = t.water_level.unwrap();
/// assert!(t.height_at(3.0, -2.0) < level - 0.5); // the basin's floor is under water
/// ```
pub fn terrain(params: &TerrainParams) -> Result<Terrain, ContentError> {
    let size = positive(params.size, "terrain size must be positive")?;
    positive(params.texture_tile, "texture tile must be positive")?;
    if !(1..=1024).contains(&params.resolution) || !params.relief.is_finite() {
        return Err(ContentError::Setting(
            "terrain resolution must be in 1..=1024 and relief finite",
        ));
    }
    if let Some(p) = params.pond {
        positive(p.radius, "pond radius must be positive")?;
        positive(p.depth, "pond depth must be positive")?;
    }
    let n = params.resolution as usize + 1;
    let cell = size / params.resolution as f32;
    let level = params.pond.map(|p| rim_height(params, p) - BANK);
    let mut heights = Vec::with_capacity(n * n);
    let mut positions = Vec::with_capacity(n * n);
    for k in 0..n {
        for i in 0..n {
            let (x, z) = (-0.5 * size + i as f32 * cell, -0.5 * size + k as f32 * cell);
            let y = ground_height(params, x, z);
            heights.push(y);
            positions.push(Vec3::new(x, y, z));
        }
    }
    let normals = grid_normals(&heights, n, cell);
    let mut indices = Vec::with_capacity((n - 1) * (n - 1) * 6);
    for k in 0..n - 1 {
        for i in 0..n - 1 {
            let v = (k * n + i) as u32;
            let (right, down) = (v + 1, v + n as u32);
            indices.extend([v, down, right, right, down, down + 1]);
        }
    }
    Ok(Terrain {
        mesh: ground_mesh(positions, normals, indices, params.texture_tile),
        heights,
        params: *params,
        water_level: level,
    })
}

impl Terrain {
    /// Height of the mesh surface at `(x, z)` (clamped to the patch), interpolated on the same
    /// triangles the mesh uses.
    /// ```
    /// use bevy_walkthrough::texturing::terrain::{terrain, TerrainParams};
    /// let t = terrain(&TerrainParams { resolution: 8, pond: None, ..Default::default() }).unwrap();
    /// // At a grid point, the stored height.
    /// assert_eq!(t.height_at(-20.0, -20.0), t.heights[0]);
    /// ```
    pub fn height_at(&self, x: f32, z: f32) -> f32 {
        let p = &self.params;
        let n = p.resolution as usize + 1;
        let cell = p.size / p.resolution as f32;
        let gx = ((x + 0.5 * p.size) / cell).clamp(0.0, p.resolution as f32);
        let gz = ((z + 0.5 * p.size) / cell).clamp(0.0, p.resolution as f32);
        let (i, k) = ((gx as usize).min(n - 2), (gz as usize).min(n - 2));
        let (fx, fz) = (gx - i as f32, gz - k as f32);
        let h = |di: usize, dk: usize| self.heights[(k + dk) * n + i + di];
        if fx + fz <= 1.0 {
            h(0, 0) + fx * (h(1, 0) - h(0, 0)) + fz * (h(0, 1) - h(0, 0))
        } else {
            h(1, 1) + (1.0 - fx) * (h(0, 1) - h(1, 1)) + (1.0 - fz) * (h(1, 0) - h(1, 1))
        }
    }
}

fn hills(params: &TerrainParams, x: f32, z: f32) -> f32 {
    params.relief * (fbm(Vec2::new(x, z) / 9.0, 4, None, params.seed) - 0.5) * 2.0
}

fn rim_height(params: &TerrainParams, pond: PondParams) -> f32 {
    hills(params, pond.centre.x, pond.centre.y)
}

/// The basin's profile: `rim - (depth + bank) (1 - r²/R²)²` inside the radius; it meets the
/// rim with zero slope, so the terrain's triangles follow it without a crease.
fn basin(pond: PondParams, rim: f32, r: f32) -> f32 {
    rim - (pond.depth + BANK) * (1.0 - (r / pond.radius).powi(2)).max(0.0).powi(2)
}

fn ground_height(params: &TerrainParams, x: f32, z: f32) -> f32 {
    let y = hills(params, x, z);
    let Some(pond) = params.pond else { return y };
    let r = Vec2::new(x, z).distance(pond.centre);
    let rim = rim_height(params, pond);
    // Inside the radius (and one and a half cells beyond, so the mesh's triangles there follow
    // it too) the basin; then over 0.6 R it blends back into the hills.
    let flat = pond.radius + 1.5 * params.size / params.resolution as f32;
    let t = ((r - flat) / (0.6 * pond.radius)).clamp(0.0, 1.0);
    let w = 1.0 - t * t * (3.0 - 2.0 * t);
    y + (basin(pond, rim, r) - y) * w
}

fn grid_normals(heights: &[f32], n: usize, cell: f32) -> Vec<Vec3> {
    let at = |i: isize, k: isize| {
        heights[(k.clamp(0, n as isize - 1) as usize) * n + i.clamp(0, n as isize - 1) as usize]
    };
    (0..n * n)
        .map(|v| {
            let (i, k) = ((v % n) as isize, (v / n) as isize);
            let dx = (at(i + 1, k) - at(i - 1, k)) / (2.0 * cell);
            let dz = (at(i, k + 1) - at(i, k - 1)) / (2.0 * cell);
            Vec3::new(-dx, 1.0, -dz).normalize()
        })
        .collect()
}

/// Quads round the backdrop ring.
const BACKDROP_SECTORS: usize = 96;
/// Rings of quads from the patch out to the backdrop's reach.
const BACKDROP_RINGS: usize = 40;
/// How far inside the patch the backdrop starts, metres (it lies under the terrain there).
const BACKDROP_OVERLAP: f32 = 1.5;
/// The deepest the backdrop sinks under the terrain where the two overlap, metres.
const BACKDROP_SINK: f32 = 0.3;
/// Distance beyond the patch's edge over which the ridges rise to full height, metres.
const BACKDROP_RAMP: f32 = 60.0;

/// Land round the terrain patch, out to `reach` metres from its centre: a ring of quads
/// (rings spaced geometrically, denser near the patch) that starts just inside the patch's
/// inscribed circle, under the terrain, meets the terrain's height at the patch's edge, and
/// beyond it follows the same hills while ridges rise to at most `rise` metres over the next
/// 60 m. Smooth normals and the terrain's world-scale UVs, so it takes the same material.
/// ```
/// use bevy_walkthrough::texturing::terrain::{backdrop, terrain, TerrainParams};
/// let t = terrain(&TerrainParams { resolution: 16, ..Default::default() }).unwrap();
/// let land = backdrop(&t.params, 200.0, 8.0).unwrap();
/// let far = land.positions.iter().map(|p| p.length()).fold(0.0, f32::max);
/// assert!((far - 200.0).abs() < 10.0);
/// // The first ring lies inside the patch, under the terrain.
/// let p = land.positions[0];
/// assert!(p.length() < 20.0 && p.y < t.height_at(p.x, p.z));
/// assert!(backdrop(&t.params, 10.0, 8.0).is_err(), "reach inside the patch");
/// ```
pub fn backdrop(params: &TerrainParams, reach: f32, rise: f32) -> Result<MeshData, ContentError> {
    let inner = 0.5 * params.size - BACKDROP_OVERLAP;
    let corner = 0.5 * params.size * std::f32::consts::SQRT_2;
    if reach.is_nan() || reach <= corner || !rise.is_finite() || inner <= 0.0 {
        return Err(ContentError::Setting(
            "the backdrop must reach past the patch's corners, with a finite rise",
        ));
    }
    let height = |x: f32, z: f32| backdrop_height(params, rise, x, z);
    let (sectors, rings) = (BACKDROP_SECTORS, BACKDROP_RINGS);
    let mut positions = Vec::with_capacity(sectors * (rings + 1));
    let mut normals = Vec::with_capacity(sectors * (rings + 1));
    for j in 0..=rings {
        let r = inner * (reach / inner).powf(j as f32 / rings as f32);
        for i in 0..sectors {
            let a = std::f32::consts::TAU * i as f32 / sectors as f32;
            let (x, z) = (r * a.cos(), r * a.sin());
            positions.push(Vec3::new(x, height(x, z), z));
            // Central differences of the height field, half a metre either way.
            let dx = height(x + 0.5, z) - height(x - 0.5, z);
            let dz = height(x, z + 0.5) - height(x, z - 0.5);
            normals.push(Vec3::new(-dx, 1.0, -dz).normalize());
        }
    }
    let mut indices = Vec::with_capacity(6 * sectors * rings);
    for j in 0..rings {
        for i in 0..sectors {
            let at = |j: usize, i: usize| (j * sectors + i % sectors) as u32;
            let (a, b, c, d) = (at(j, i), at(j, i + 1), at(j + 1, i), at(j + 1, i + 1));
            // Round (+angle) then out: counter-clockwise seen from above.
            indices.extend([a, b, c, b, d, c]);
        }
    }
    Ok(ground_mesh(
        positions,
        normals,
        indices,
        params.texture_tile,
    ))
}

/// A ground mesh from its parts, with UVs projected from above (see [`top_projection`]).
fn ground_mesh(positions: Vec<Vec3>, normals: Vec<Vec3>, indices: Vec<u32>, tile: f32) -> MeshData {
    let mut mesh = MeshData {
        positions,
        normals,
        indices,
        ..Default::default()
    };
    top_projection(&mut mesh, tile);
    mesh
}

/// The backdrop's height at `(x, z)`: the hills, sunk under the terrain inside the patch
/// (not at all at its edge), and raised by ridges outside it.
fn backdrop_height(params: &TerrainParams, rise: f32, x: f32, z: f32) -> f32 {
    let outside = x.abs().max(z.abs()) - 0.5 * params.size;
    let y = ground_height(params, x, z);
    if outside <= 0.0 {
        return y - BACKDROP_SINK * (-outside / BACKDROP_OVERLAP).min(1.0);
    }
    let t = (outside / BACKDROP_RAMP).min(1.0);
    let ramp = t * t * (3.0 - 2.0 * t);
    let ridges = fbm(Vec2::new(x, z) / 45.0, 3, None, params.seed.wrapping_add(1));
    y + rise * ramp * ridges.clamp(0.0, 1.0)
}

/// A pond: the water surface and the sandy bed under it.
/// ```
/// use bevy_walkthrough::texturing::terrain::{pond, terrain, TerrainParams};
/// let t = terrain(&TerrainParams { resolution: 16, ..Default::default() }).unwrap();
/// let p = pond(&t).unwrap().unwrap();
/// assert!(p.bed.positions.iter().any(|v| v.y < p.level));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Pond {
    /// Flat water disc at `level`, world-scale UVs for the normal map.
    pub water: MeshData,
    /// The basin's floor (a lathe of its profile) just above the terrain's, sand texture,
    /// vertex colours darkening with depth.
    pub bed: MeshData,
    /// Height of the water surface.
    pub level: f32,
}

/// The water and bed of the terrain's pond; `None` if the terrain has no pond.
/// ```
/// use bevy_walkthrough::texturing::terrain::{pond, terrain, TerrainParams};
/// let t = terrain(&TerrainParams { resolution: 32, ..Default::default() }).unwrap();
/// let p = pond(&t).unwrap().unwrap();
/// assert!(p.water.positions.iter().all(|v| (v.y - p.level).abs() < 1e-5));
/// ```
pub fn pond(terrain: &Terrain) -> Result<Option<Pond>, ContentError> {
    let (Some(params), Some(level)) = (terrain.params.pond, terrain.water_level) else {
        return Ok(None);
    };
    let rim = level + BANK;
    let lift = bed_lift(&terrain.params, params);
    // From the rim inward, so the bed's faces point up; level at both ends.
    let samples: Vec<(f32, f32)> = (0..=8)
        .rev()
        .map(|k| {
            let r = params.radius * k as f32 / 8.0;
            (r, basin(params, rim, r) + lift)
        })
        .collect();
    let settings = LatheSettings {
        segments: 48,
        rows: Rows::Adaptive {
            max_deviation: 0.002,
        },
        caps: false,
        ..Default::default()
    };
    let place = Affine3A::from_translation(Vec3::new(params.centre.x, 0.0, params.centre.y));
    let mut bed = lathe(
        &contour(&samples, Some((Vec2::NEG_X, Vec2::NEG_X)))?,
        &settings,
    )?
    .mesh;
    bed.transform(place);
    top_projection(&mut bed, 1.0);
    tint_by_depth(&mut bed, level, params.depth);
    // The water disc: a lathe of a line running inward, so its face points up.
    let disc = contour(&[(params.radius, level), (0.0, level)], None)?;
    let mut water = lathe(
        &disc,
        &LatheSettings {
            rows: Rows::Uniform(8),
            ..settings
        },
    )?
    .mesh;
    water.transform(place);
    top_projection(&mut water, 1.5);
    Ok(Some(Pond { water, bed, level }))
}

/// Colour of the bed at the pond's full depth: light is absorbed on its way down and back,
/// red most, so deep sand looks darker and greener.
const DEEP_TINT: Vec3 = Vec3::new(0.38, 0.55, 0.5);

/// Vertex colours that darken the bed with depth below `level` (white at the waterline,
/// [`DEEP_TINT`] at `depth`).
fn tint_by_depth(bed: &mut MeshData, level: f32, depth: f32) {
    bed.colors = bed
        .positions
        .iter()
        .map(|p| {
            let t = ((level - p.y) / depth).clamp(0.0, 1.0).sqrt();
            Vec3::ONE.lerp(DEEP_TINT, t).extend(1.0)
        })
        .collect();
}

/// Overwrites UVs and tangents with a world-scale planar projection seen from +y.
fn top_projection(mesh: &mut MeshData, tile: f32) {
    let mapping = PlanarMapping {
        texture_size: Vec2::splat(tile),
        offset: Vec2::ZERO,
    };
    mesh.uvs = mesh
        .positions
        .iter()
        .map(|p| mapping.uv(*p, Facing::PosY))
        .collect();
    // +x is the image's right, -z its top: with a +y normal the frame is right-handed (w = 1).
    mesh.tangents = mesh
        .normals
        .iter()
        .map(|n| (Vec3::X - *n * n.x).normalize_or(Vec3::X).extend(1.0))
        .collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_up(m: &MeshData) {
        assert!(m.is_surface());
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let face = (b - a).cross(c - a);
            assert!(face.length() < 1e-12 || face.y > 0.0, "{a} {b} {c}");
        }
    }

    #[test]
    fn the_backdrop_hides_under_the_patch_meets_its_edge_and_rises_beyond() {
        let t = terrain(&TerrainParams::default()).unwrap();
        let land = backdrop(&t.params, 250.0, 8.0).unwrap();
        assert_up(&land);
        assert!(land.normals.iter().all(|n| n.y > 0.3));
        assert_eq!(land.uvs.len(), land.positions.len());
        let half = 0.5 * t.params.size;
        let (mut under, mut highest) = (0, 0.0f32);
        for p in &land.positions {
            let outside = p.x.abs().max(p.z.abs()) - half;
            if outside < 0.0 {
                // Inside the patch: under the terrain, never above it.
                assert!(p.y < t.height_at(p.x, p.z) + 1e-4, "{p}");
                under += 1;
            } else if outside > 100.0 {
                highest = highest.max(p.y - hills(&t.params, p.x, p.z));
            }
        }
        assert!(under > 0, "the ring starts inside the patch");
        assert!(highest > 2.0 && highest <= 8.0 + 1e-3, "ridges {highest}");
        // At the edge itself (at a grid point) it stands at the terrain's height.
        let z = -half + 60.0 * t.params.size / t.params.resolution as f32;
        let edge = backdrop_height(&t.params, 8.0, half, z);
        assert!((edge - t.height_at(half, z)).abs() < 1e-4);
        assert!(backdrop(&t.params, 25.0, 8.0).is_err());
        assert!(backdrop(&t.params, 250.0, f32::NAN).is_err());
    }

    #[test]
    fn terrain_height_follows_its_triangles_and_uvs_keep_world_scale() {
        let params = TerrainParams {
            resolution: 24,
            ..Default::default()
        };
        let t = terrain(&params).unwrap();
        assert_up(&t.mesh);
        assert!(t.mesh.normals.iter().all(|n| n.y > 0.3));
        for tri in t.mesh.indices.chunks_exact(3).step_by(37) {
            let [a, b, c] = [0, 1, 2].map(|k| t.mesh.positions[tri[k] as usize]);
            let centroid = (a + b + c) / 3.0;
            assert!((t.height_at(centroid.x, centroid.z) - centroid.y).abs() < 1e-4);
            assert!((t.height_at(a.x, a.z) - a.y).abs() < 1e-4);
        }
        let cell = params.size / params.resolution as f32;
        let du = t.mesh.uvs[1] - t.mesh.uvs[0];
        assert!((du.length() - cell / params.texture_tile).abs() < 1e-5);
        assert!(
            terrain(&TerrainParams {
                resolution: 0,
                ..params
            })
            .is_err()
        );
        assert!(
            terrain(&TerrainParams {
                resolution: 5000,
                ..params
            })
            .is_err()
        );
    }

    #[test]
    fn pond_bed_lies_on_the_basin_under_the_water() {
        let t = terrain(&TerrainParams {
            resolution: 64,
            ..Default::default()
        })
        .unwrap();
        let p = pond(&t).unwrap().unwrap();
        assert_up(&p.water);
        assert_up(&p.bed);
        assert!(p.water.normals.iter().all(|n| n.y > 0.999));
        let lift = bed_lift(&t.params, t.params.pond.unwrap());
        for v in &p.bed.positions {
            let ground = t.height_at(v.x, v.z);
            let gap = v.y - ground;
            assert!(
                gap > 0.5 * BED_GAP && gap < 2.0 * lift,
                "bed {} vs ground {ground}",
                v.y
            );
        }
        let deepest = p.bed.positions.iter().map(|v| v.y).fold(f32::MAX, f32::min);
        assert!(deepest < p.level - 0.75, "{deepest} vs {}", p.level);
        // Deeper bed is tinted darker; above the waterline it keeps the sand's colour.
        let tint = |y: f32| {
            let k = p.bed.positions.iter().position(|v| v.y == y).unwrap();
            p.bed.colors[k]
        };
        assert!(tint(deepest).x < 0.5 && tint(deepest).y > tint(deepest).x);
        let highest = p.bed.positions.iter().map(|v| v.y).fold(f32::MIN, f32::max);
        assert!(highest > p.level && tint(highest) == glam::Vec4::ONE);
        let no_pond = terrain(&TerrainParams {
            resolution: 8,
            pond: None,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(pond(&no_pond).unwrap(), None);
    }
}
