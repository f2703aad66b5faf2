//! Grass: tufts of curved blades, their wind morph targets, and patches of merged tufts.

use core::f32::consts::TAU;

use glam::{Affine3A, Vec2, Vec3, Vec4};

use super::super::terrain::Terrain;
use super::revolve::positive;
use super::{ContentError, Rng};
use crate::mesh::core::MeshData;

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
pub(super) fn grass_patches(terrain: &Terrain, tufts: Vec<(Vec2, MeshData)>) -> Vec<GrassPatch> {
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
