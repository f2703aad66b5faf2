//! Step 2, hierarchical LOD: a leaf holds its items at full detail; an inner tile holds the
//! QEM simplification ([`crate::lod::qem`]) of what its children hold, and its geometric error
//! is measured, not guessed: the one-sided Hausdorff distance, in metres, from the full
//! detail it stands for (every leaf item below it) to its content, bounded from above by
//! branch and bound over the full-detail triangles (`lod::metrics::hausdorff_bound`: a
//! guarantee, not a sample) to within a tolerance of a distance some point really has, and
//! never below a child's error (3D Tiles' REPLACE refinement needs errors to shrink going
//! down).
//!
//! Content meshes carry each triangle's feature in `triangle_materials`; the simplifier
//! keeps the borders between features like material seams, so every triangle of a
//! simplified tile still belongs to one building.

use std::collections::{HashMap, HashSet};

use glam::Vec3;

use super::content::shaded;
use super::scene::TileScene;
use super::tiling::estimated_bytes;
use crate::lod::core::metrics::{Bvh, HausdorffBound, hausdorff_bound};
use crate::lod::core::qem::{SimplifyOptions, simplify};
use crate::mesh::core::MeshData;

/// How inner tiles are simplified and measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HlodOptions {
    /// An inner tile keeps at most this share of its children's triangles (default 0.5) …
    pub ratio: f32,
    /// … and at most this many (the tile budget; default 20,000) …
    pub max_triangles: usize,
    /// … in at most this many bytes as `tiling::estimated_bytes` counts them once shaded
    /// (default 1 MiB).
    pub max_bytes: usize,
    /// The error is bounded to within this fraction above a distance found (default 0.02).
    pub tolerance: f32,
    /// … plus this many metres (default 0.001), below which differences do not matter.
    pub slack: f32,
    /// At most this many pieces per full-detail triangle are measured (default 64); past
    /// that the bound stays a guarantee but may be looser than `tolerance`.
    pub pieces_per_triangle: usize,
}

impl Default for HlodOptions {
    fn default() -> Self {
        Self {
            ratio: 0.5,
            max_triangles: 20_000,
            max_bytes: 1 << 20,
            tolerance: 0.02,
            slack: 0.001,
            pieces_per_triangle: 64,
        }
    }
}

/// A leaf's content: its items merged, each triangle tagged with its feature; normals kept
/// when every item has them.
pub fn leaf_content(scene: &TileScene, items: &[u32]) -> MeshData {
    let all_normals = items
        .iter()
        .all(|&i| !scene.items[i as usize].mesh.normals.is_empty());
    let mut out = MeshData::default();
    for &i in items {
        let item = &scene.items[i as usize];
        let mesh = &item.mesh;
        let base = out.positions.len() as u32;
        out.positions.extend_from_slice(&mesh.positions);
        if all_normals {
            out.normals.extend_from_slice(&mesh.normals);
        }
        out.indices.extend(mesh.indices.iter().map(|v| v + base));
        out.triangle_materials
            .extend(std::iter::repeat_n(item.feature, mesh.triangle_count()));
    }
    out
}

/// An inner tile's content: the children's contents merged (positions and features only)
/// and simplified to `options.ratio` of their triangles, at most `options.max_triangles`:
/// by the QEM, and where that cannot go far enough (edge collapses never join separate
/// pieces, so a city of closed buildings keeps at least four triangles per building) by
/// vertex clustering on a grid as fine as reaches the target ([`cluster_to`]). It comes
/// back with crease normals ([`shaded`]), as it will be written.
pub fn inner_content(children: &[&MeshData], options: &HlodOptions) -> MeshData {
    let mut merged = MeshData::default();
    for child in children {
        let base = merged.positions.len() as u32;
        merged.positions.extend_from_slice(&child.positions);
        merged
            .indices
            .extend(child.indices.iter().map(|v| v + base));
        merged
            .triangle_materials
            .extend_from_slice(&child.triangle_materials);
    }
    let total = merged.triangle_count();
    let mut target = ((total as f32 * options.ratio) as usize)
        .min(options.max_triangles)
        .max(1);
    loop {
        // Shaded here, as it will be written, so the byte count is the real one and the
        // writer has nothing left to do.
        let out = shaded(&simplify_to(&merged, target)).into_owned();
        let bytes = estimated_bytes(&out);
        if bytes <= options.max_bytes || target == 1 {
            return out;
        }
        // Flat shading splits vertices: aim lower by the overshoot.
        let scale = options.max_bytes as f64 / bytes as f64;
        target = ((target as f64 * scale * 0.95) as usize).max(1);
    }
}

/// The QEM to `target` triangles, then clustering if the QEM stopped short.
fn simplify_to(merged: &MeshData, target: usize) -> MeshData {
    let simplified = match simplify(merged, &SimplifyOptions::to_triangles(target)) {
        Ok(s) => s.mesh,
        // Children are valid meshes, so this does not happen; keep full detail if it did.
        Err(_) => merged.clone(),
    };
    if simplified.triangle_count() == 0 {
        // Open pieces can collapse to nothing; a tile is never emptied.
        return cluster_to(merged, target);
    }
    if simplified.triangle_count() <= target + target / 20 {
        return simplified;
    }
    cluster_to(&simplified, target)
}

/// Vertex clustering (Rossignac and Borrel): the vertices in each cell of a grid become
/// their mean, triangles left with two corners in one cell go, and so do repeats. The cell
/// starts at a thousandth of the box's diagonal and grows by half until at most `target`
/// triangles are left; if a grid leaves none, the last one that left some is kept.
///
/// ```
/// use bevy_walkthrough::tiles::hlod::cluster_to;
/// use bevy_walkthrough::mesh::MeshData;
/// use glam::Vec3;
/// // A 20 × 20 grid of unit squares (800 triangles), each square its own feature.
/// let mut mesh = MeshData::default();
/// for z in 0..=20 {
///     for x in 0..=20 {
///         mesh.positions.push(Vec3::new(x as f32, 0.0, z as f32));
///     }
/// }
/// for z in 0..20u32 {
///     for x in 0..20u32 {
///         let a = z * 21 + x;
///         mesh.indices.extend([a, a + 21, a + 1, a + 1, a + 21, a + 22]);
///         mesh.triangle_materials.extend([z * 20 + x; 2]);
///     }
/// }
/// let out = cluster_to(&mesh, 100);
/// assert!(out.triangle_count() <= 100 && out.triangle_count() >= 20, "{}", out.triangle_count());
/// assert_eq!(out.triangle_materials.len(), out.triangle_count());
/// ```
pub fn cluster_to(mesh: &MeshData, target: usize) -> MeshData {
    let Some((lo, hi)) = mesh.bounds() else {
        return mesh.clone();
    };
    let mut cell = (hi - lo).length().max(f32::MIN_POSITIVE) * 1e-3;
    let mut last = mesh.clone();
    loop {
        let out = cluster(mesh, lo, cell);
        if out.triangle_count() == 0 {
            return last;
        }
        if out.triangle_count() <= target {
            return out;
        }
        last = out;
        cell *= 1.5;
    }
}

/// One clustering pass with cubic cells of side `cell` from `origin`.
fn cluster(mesh: &MeshData, origin: Vec3, cell: f32) -> MeshData {
    let mut cells: HashMap<[i32; 3], u32> = HashMap::new();
    let mut sums: Vec<(Vec3, u32)> = Vec::new();
    let ids: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = ((*p - origin) / cell).floor().as_ivec3().to_array();
            let id = *cells.entry(key).or_insert_with(|| {
                sums.push((Vec3::ZERO, 0));
                sums.len() as u32 - 1
            });
            sums[id as usize].0 += *p;
            sums[id as usize].1 += 1;
            id
        })
        .collect();
    let mut out = MeshData {
        positions: sums.iter().map(|(s, n)| *s / *n as f32).collect(),
        ..MeshData::default()
    };
    let mut seen = HashSet::new();
    for (t, corners) in mesh.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| ids[corners[k] as usize]);
        if a == b || b == c || c == a {
            continue;
        }
        // The same triangle, turned, is a repeat whatever its feature.
        let m = a.min(b).min(c);
        let key = if m == a {
            [a, b, c]
        } else if m == b {
            [b, c, a]
        } else {
            [c, a, b]
        };
        if seen.insert(key) {
            out.indices.extend(key);
            out.triangle_materials
                .push(mesh.triangle_materials.get(t).copied().unwrap_or(0));
        }
    }
    out
}

/// Bounds on the one-sided Hausdorff distance from the full detail of `items` to `content`:
/// its `upper` is a guarantee, within `options.tolerance` (and `slack`) of its `lower`.
pub fn full_detail_distance(
    scene: &TileScene,
    items: &[u32],
    content: &MeshData,
    options: &HlodOptions,
) -> HausdorffBound {
    let bvh = Bvh::new(&content.positions, &content.indices);
    let mut out = HausdorffBound::default();
    for &i in items {
        let mesh = &scene.items[i as usize].mesh;
        let b = hausdorff_bound(
            &mesh.positions,
            &mesh.indices,
            &bvh,
            options.tolerance,
            options.slack,
            out.lower,
            mesh.triangle_count()
                .saturating_mul(options.pieces_per_triangle),
        );
        out = HausdorffBound {
            lower: out.lower.max(b.lower),
            upper: out.upper.max(b.upper),
            pieces: out.pieces + b.pieces,
        };
    }
    out
}

/// The geometric error written for a tile whose content is at most `measured` metres from
/// its full detail: never below a child's error.
pub fn geometric_error(measured: f32, children: impl IntoIterator<Item = f64>) -> f64 {
    children.into_iter().fold(f64::from(measured), f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tiles::core::scene::{SceneItem, TileMaterial};

    /// A grid of `n`×`n` flat squares (two triangles each) of side 1, lifted by `bump` at the
    /// centre vertex of every other row, as one item.
    fn bumpy(n: usize, bump: f32) -> TileScene {
        let mut scene = TileScene::new("t");
        let m = scene.add_material(TileMaterial {
            name: "m".into(),
            color: [1.0; 4],
            double_sided: false,
        });
        let f = scene.add_feature(Default::default(), m);
        let mut mesh = MeshData::default();
        for z in 0..=n {
            for x in 0..=n {
                let y = if z % 2 == 1 && x == n / 2 { bump } else { 0.0 };
                mesh.positions.push(Vec3::new(x as f32, y, z as f32));
            }
        }
        let w = (n + 1) as u32;
        for z in 0..n as u32 {
            for x in 0..n as u32 {
                let (a, b, c, d) = (
                    z * w + x,
                    z * w + x + 1,
                    (z + 1) * w + x,
                    (z + 1) * w + x + 1,
                );
                mesh.indices.extend([a, c, b, b, c, d]);
            }
        }
        scene.items.push(SceneItem {
            mesh,
            feature: f,
            keep_whole: true,
        });
        scene
    }

    #[test]
    fn the_distance_finds_a_removed_bump() {
        let scene = bumpy(8, 0.5);
        let full = leaf_content(&scene, &[0]);
        let same = full_detail_distance(&scene, &[0], &full, &HlodOptions::default());
        assert!(same.upper <= 1e-5, "{same:?}");
        let flat = bumpy(8, 0.0);
        let d = full_detail_distance(
            &scene,
            &[0],
            &leaf_content(&flat, &[0]),
            &HlodOptions::default(),
        );
        assert!(
            (d.lower - 0.5).abs() < 1e-6,
            "the bump's top is 0.5 above the flat grid: {d:?}"
        );
        assert!(d.upper >= 0.5 && d.upper <= 0.5 * 1.02 + 0.001, "{d:?}");
    }

    #[test]
    fn inner_content_halves_and_keeps_features() {
        let scene = bumpy(8, 0.5);
        let a = leaf_content(&scene, &[0]);
        let mut b = a.clone();
        b.positions.iter_mut().for_each(|p| p.x += 10.0);
        b.triangle_materials.iter_mut().for_each(|f| *f = 7);
        let simplified = inner_content(&[&a, &b], &HlodOptions::default());
        assert!(
            simplified.triangle_count() <= a.triangle_count(),
            "{}",
            simplified.triangle_count()
        );
        assert_eq!(
            simplified.triangle_materials.len(),
            simplified.triangle_count()
        );
        assert!(
            simplified.triangle_materials.contains(&0)
                && simplified.triangle_materials.contains(&7)
        );
    }

    #[test]
    fn errors_never_shrink_upwards() {
        assert_eq!(geometric_error(1.0, [0.5]), 1.0);
        assert_eq!(geometric_error(1.0, [2.0, 0.1]), 2.0);
        assert_eq!(geometric_error(0.0, []), 0.0);
    }
}
