//! Morph targets onto generated LOD levels ([`carry_morph_targets`]). The mesh itself travels
//! through [`crate::mesh::mesh_data`] and [`crate::mesh::bevy_mesh`] (positions, normals, UV0,
//! tangents, colours, skinning); other attributes (UV1, custom ones) are dropped from levels.

use bevy::mesh::Mesh;
use bevy::mesh::morph::MorphAttributes;

/// Gives `level` the morph targets (and their names) of `source`, where level vertex `v`
/// descends from source vertex `source_vertex[v]` (as [`LodLevel::source_vertex`] lists them):
/// each target displaces a level vertex as it displaces its source vertex. Returns whether
/// `level` got targets: not when `source` has none, or when they or `source_vertex` do not
/// match its vertex count.
///
/// [`LodLevel::source_vertex`]: super::chain::LodLevel::source_vertex
///
/// ```
/// use bevy::mesh::morph::MorphAttributes;
/// use bevy::prelude::*;
/// use bevy_walkthrough::lod::convert::carry_morph_targets;
/// let mut source = Triangle3d::default().mesh().build();
/// let lift = |y: f32| MorphAttributes::new(Vec3::Y * y, Vec3::ZERO, Vec3::ZERO);
/// // One target that lifts vertex i by i metres.
/// source.set_morph_targets((0..3).map(|i| lift(i as f32)).collect());
/// let mut level = source.clone();
/// assert!(carry_morph_targets(&source, &mut level, &[2, 0, 0]));
/// assert_eq!(level.morph_targets().unwrap(), &vec![lift(2.0), lift(0.0), lift(0.0)]);
/// ```
pub fn carry_morph_targets(source: &Mesh, level: &mut Mesh, source_vertex: &[u32]) -> bool {
    let vertices = source.count_vertices();
    let Ok(targets) = source.try_morph_targets() else {
        return false;
    };
    if vertices == 0
        || targets.len() % vertices != 0
        || source_vertex.iter().any(|&v| v as usize >= vertices)
    {
        return false;
    }
    let carried: Vec<MorphAttributes> = targets
        .chunks_exact(vertices)
        .flat_map(|target| source_vertex.iter().map(|&v| target[v as usize]))
        .collect();
    if level.try_set_morph_targets(carried).is_err() {
        return false;
    }
    if let Ok(Some(names)) = source.try_morph_target_names() {
        // Cannot fail: the targets were just set on the same main-world mesh.
        let _ = level.try_set_morph_target_names(names.to_vec());
    }
    true
}
