//! Turns stored meshes into drawable primitives (paper III.B b: the "display list" content).
//!
//! Stages for each mesh object:
//! 1. **Object space**: vertices are stored in world space at the file's current frame; the
//!    inverse of the mesh matrix brings them back into the object's own space, as assimp and
//!    lib3ds do. A mirrored object (negative determinant) is un-mirrored along x so that the
//!    keyframer's positive-scale transform puts it back exactly.
//! 2. **Normals** from smoothing groups: at each corner, the normal is the area-weighted sum
//!    of the faces around that *position* that share a smoothing bit with the corner's face;
//!    group 0, and faces of a material with flat shading, are faceted. Positions, not vertex indices, decide who is a neighbour, because
//!    exporters split vertices at UV seams that are smooth in 3ds Max.
//! 3. **Primitives**: faces are split by material; corners with the same vertex and normal
//!    share an output vertex. V is flipped (3D Studio's origin is bottom-left, Bevy's top-left).

use glam::{Mat4, Vec2, Vec3};

use super::error::Warning;
use super::model::{Shading, ThreeDsFile, TriMesh};
use crate::mesh::core::MeshData;

/// A drawable piece of one object: the faces of one material.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Primitive {
    /// Index into [`ThreeDsFile::materials`]; `None` for faces without a known material.
    pub material: Option<usize>,
    /// Object-space positions, unit normals (one per position), texture coordinates with V
    /// pointing down (empty when the object has none) and a counter-clockwise triangle list.
    pub mesh: MeshData,
}

/// One mesh object in its own space, split by material.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectMesh {
    /// Object name.
    pub name: String,
    /// The matrix whose inverse took the stored vertices into object space.
    pub basis: Mat4,
    /// Primitives in order of first use of their material.
    pub primitives: Vec<Primitive>,
}

/// Builds object-space meshes of every mesh object of `file`, in file order.
///
/// `basis(i, mesh)` gives the matrix to take the `i`-th mesh out of world space (the mesh
/// matrix, or identity for objects placed nowhere else).
pub(super) fn object_meshes(
    file: &ThreeDsFile,
    mut basis: impl FnMut(usize, &TriMesh) -> Mat4,
    warnings: &mut Vec<Warning>,
) -> Vec<ObjectMesh> {
    file.meshes()
        .enumerate()
        .map(|(i, (name, mesh))| {
            let basis = basis(i, mesh);
            let positions = to_object_space(mesh, basis, name, warnings);
            let face_material = face_materials(file, mesh, name, warnings);
            let flat: Vec<bool> = face_material
                .iter()
                .map(|m| m.is_some_and(|m| file.materials[m].shading == Shading::Flat))
                .collect();
            let normals = corner_normals(mesh, &positions, &flat, name, warnings);
            ObjectMesh {
                name: name.to_string(),
                basis,
                primitives: split_primitives(mesh, &positions, &normals, &face_material),
            }
        })
        .collect()
}

/// Applies the inverse of `basis`, flipping x when `basis` mirrors.
fn to_object_space(
    mesh: &TriMesh,
    basis: Mat4,
    name: &str,
    warnings: &mut Vec<Warning>,
) -> Vec<Vec3> {
    let det = basis.determinant();
    if !det.is_finite() || det.abs() <= 1e-12 {
        warnings.push(Warning {
            offset: 0,
            message: format!("object {name:?}: singular mesh matrix; vertices kept in world space"),
        });
        return mesh.vertices.clone();
    }
    let mut inverse = basis.inverse();
    if det < 0.0 {
        inverse = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * inverse;
    }
    mesh.vertices
        .iter()
        .map(|&v| inverse.transform_point3(v))
        .collect()
}

/// The material index of every face; faces in no group or an unknown group get `None`.
fn face_materials(
    file: &ThreeDsFile,
    mesh: &TriMesh,
    name: &str,
    warnings: &mut Vec<Warning>,
) -> Vec<Option<usize>> {
    let mut out = vec![None; mesh.faces.len()];
    for group in &mesh.material_groups {
        let material = file.material_index(&group.material);
        if material.is_none() {
            warnings.push(Warning {
                offset: 0,
                message: format!(
                    "object {name:?} uses unknown material {:?}; its faces get the default material",
                    group.material
                ),
            });
        }
        for &face in &group.faces {
            if let Some(slot) = out.get_mut(face as usize) {
                *slot = material;
            }
        }
    }
    out
}

/// Upper bound on smoothing comparisons at one position before falling back (see below).
const MAX_PAIRS_PER_POSITION: usize = 1 << 16;

/// One normal per face corner, from smoothing groups.
fn corner_normals(
    mesh: &TriMesh,
    positions: &[Vec3],
    flat: &[bool],
    name: &str,
    warnings: &mut Vec<Warning>,
) -> Vec<[Vec3; 3]> {
    let face_normals: Vec<Vec3> = mesh
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.indices.map(|i| positions[usize::from(i)]);
            (b - a).cross(c - a)
        })
        .collect();
    let groups = PositionFaces::new(mesh);
    let mask = |f: usize| mesh.smoothing.get(f).copied().unwrap_or(0);
    let mut fallback = false;
    let normals = mesh
        .faces
        .iter()
        .enumerate()
        .map(|(f, face)| {
            face.indices.map(|i| {
                let own = mask(f);
                let faceted = face_normals[f];
                if own == 0 || flat[f] {
                    return unit_or(faceted, Vec3::Z);
                }
                let around = groups.around(i);
                let sum = if around.len() * around.len() > MAX_PAIRS_PER_POSITION {
                    // Thousands of faces meeting at one point: only hostile files do that.
                    // Smooth over every face there instead of comparing all pairs.
                    fallback = true;
                    around.iter().map(|&g| face_normals[g as usize]).sum()
                } else {
                    around
                        .iter()
                        .filter(|&&g| g as usize == f || mask(g as usize) & own != 0)
                        .map(|&g| face_normals[g as usize])
                        .sum::<Vec3>()
                };
                unit_or(sum, unit_or(faceted, Vec3::Z))
            })
        })
        .collect();
    if fallback {
        warnings.push(Warning {
            offset: 0,
            message: format!("object {name:?}: too many faces meet at one point; smoothing groups there were merged"),
        });
    }
    normals
}

fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    v.try_normalize().unwrap_or(fallback)
}

/// Bit pattern of a stored position, for exact grouping (+0 and -0 are one position).
fn key(p: Vec3) -> [u32; 3] {
    p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// The faces around each distinct stored position, as compressed rows.
struct PositionFaces {
    /// Position id of every vertex.
    position_of: Vec<u32>,
    /// Faces of position `p` are `faces[start[p]..start[p + 1]]`.
    start: Vec<u32>,
    faces: Vec<u32>,
}

impl PositionFaces {
    /// Groups vertices by exact position (a sort, no hashing), then buckets faces by position.
    fn new(mesh: &TriMesh) -> Self {
        let mut keyed: Vec<([u32; 3], u32)> = mesh
            .vertices
            .iter()
            .enumerate()
            .map(|(i, &v)| (key(v), i as u32))
            .collect();
        keyed.sort_unstable();
        let mut position_of = vec![0u32; keyed.len()];
        let mut positions = 0u32;
        for (i, &(k, v)) in keyed.iter().enumerate() {
            if i > 0 && k != keyed[i - 1].0 {
                positions += 1;
            }
            position_of[v as usize] = positions;
        }
        let positions = if keyed.is_empty() {
            0
        } else {
            positions as usize + 1
        };
        let corners = |face: &super::model::Face| {
            let p = face.indices.map(|i| position_of[usize::from(i)]);
            // A degenerate face touching one position twice is listed once there.
            [
                Some(p[0]),
                (p[1] != p[0]).then_some(p[1]),
                (p[2] != p[0] && p[2] != p[1]).then_some(p[2]),
            ]
        };
        let mut start = vec![0u32; positions + 1];
        for face in &mesh.faces {
            for p in corners(face).into_iter().flatten() {
                start[p as usize + 1] += 1;
            }
        }
        for i in 0..positions {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut faces = vec![0u32; start[positions] as usize];
        for (f, face) in mesh.faces.iter().enumerate() {
            for p in corners(face).into_iter().flatten() {
                faces[fill[p as usize] as usize] = f as u32;
                fill[p as usize] += 1;
            }
        }
        Self {
            position_of,
            start,
            faces,
        }
    }

    /// The faces around vertex `v`'s position.
    fn around(&self, v: u16) -> &[u32] {
        let p = self.position_of[usize::from(v)] as usize;
        &self.faces[self.start[p] as usize..self.start[p + 1] as usize]
    }
}

/// Splits faces by material; corners with the same vertex and normal share an output vertex.
///
/// Primitives come in order of first use of their material. Each is built in one pass over
/// its faces; a per-vertex chain of the output vertices made so far finds duplicates
/// without hashing.
fn split_primitives(
    mesh: &TriMesh,
    positions: &[Vec3],
    normals: &[[Vec3; 3]],
    face_material: &[Option<usize>],
) -> Vec<Primitive> {
    // Slot of each material (index 0 is "no material"), in order of first use.
    let material_count = face_material.iter().flatten().max().map_or(0, |&m| m + 1);
    let mut slot_of: Vec<Option<usize>> = vec![None; material_count + 1];
    let mut materials: Vec<Option<usize>> = Vec::new();
    let face_slot: Vec<usize> = face_material
        .iter()
        .map(|&m| {
            *slot_of[m.map_or(0, |m| m + 1)].get_or_insert_with(|| {
                materials.push(m);
                materials.len() - 1
            })
        })
        .collect();
    // Faces bucketed by slot (a counting sort, stable in face order).
    let mut slot_start = vec![0usize; materials.len() + 1];
    for &slot in &face_slot {
        slot_start[slot + 1] += 1;
    }
    for i in 0..materials.len() {
        slot_start[i + 1] += slot_start[i];
    }
    let mut fill = slot_start.clone();
    let mut by_slot = vec![0usize; face_slot.len()];
    for (f, &slot) in face_slot.iter().enumerate() {
        by_slot[fill[slot]] = f;
        fill[slot] += 1;
    }
    const NONE: u32 = u32::MAX;
    let mut head = vec![NONE; mesh.vertices.len()];
    let mut touched: Vec<u16> = Vec::new();
    let mut primitives = Vec::with_capacity(materials.len());
    for (slot, &material) in materials.iter().enumerate() {
        let mut prim = Primitive {
            material,
            ..Default::default()
        };
        let mut next: Vec<u32> = Vec::new();
        for &f in &by_slot[slot_start[slot]..slot_start[slot + 1]] {
            for (corner, &v) in mesh.faces[f].indices.iter().enumerate() {
                let normal = normals[f][corner];
                let mut at = head[usize::from(v)];
                while at != NONE && prim.mesh.normals[at as usize] != normal {
                    at = next[at as usize];
                }
                if at == NONE {
                    at = prim.mesh.positions.len() as u32;
                    prim.mesh.positions.push(positions[usize::from(v)]);
                    prim.mesh.normals.push(normal);
                    if let Some(uv) = mesh.uvs.get(usize::from(v)) {
                        prim.mesh.uvs.push(Vec2::new(uv.x, 1.0 - uv.y));
                    }
                    next.push(head[usize::from(v)]);
                    if head[usize::from(v)] == NONE {
                        touched.push(v);
                    }
                    head[usize::from(v)] = at;
                }
                prim.mesh.indices.push(at);
            }
        }
        for v in touched.drain(..) {
            head[usize::from(v)] = NONE;
        }
        primitives.push(prim);
    }
    primitives
}

#[cfg(test)]
mod tests {
    use super::super::model::{Face, Material, MaterialGroup};
    use super::*;

    /// Two triangles folded 90 degrees along the shared edge x = 0.
    fn folded(smoothing: [u32; 2]) -> ThreeDsFile {
        let mesh = TriMesh {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            faces: vec![
                Face {
                    indices: [0, 2, 1],
                    flags: 0,
                },
                Face {
                    indices: [0, 1, 3],
                    flags: 0,
                },
            ],
            smoothing: smoothing.to_vec(),
            matrix: Mat4::IDENTITY,
            ..Default::default()
        };
        ThreeDsFile {
            objects: vec![super::super::model::Object {
                name: "fold".into(),
                hidden: false,
                kind: super::super::model::ObjectKind::Mesh(mesh),
            }],
            ..Default::default()
        }
    }

    fn normals_at_origin(file: &ThreeDsFile) -> Vec<Vec3> {
        let meshes = object_meshes(file, |_, m| m.matrix, &mut Vec::new());
        let prim = &meshes[0].primitives[0];
        prim.mesh
            .positions
            .iter()
            .zip(&prim.mesh.normals)
            .filter(|(p, _)| **p == Vec3::ZERO)
            .map(|(_, n)| *n)
            .collect()
    }

    #[test]
    fn shared_smoothing_bit_gives_one_normal() {
        let normals = normals_at_origin(&folded([1, 1]));
        assert_eq!(normals.len(), 1);
        let expected = (Vec3::Z + Vec3::X).normalize();
        assert!(normals[0].abs_diff_eq(expected, 1e-6), "{normals:?}");
    }

    #[test]
    fn group_zero_and_disjoint_bits_are_faceted() {
        for smoothing in [[0, 0], [1, 2]] {
            let normals = normals_at_origin(&folded(smoothing));
            assert_eq!(normals.len(), 2, "{smoothing:?}");
        }
    }

    #[test]
    fn mirrored_matrix_is_undone_on_x() {
        let mut file = folded([1, 1]);
        let ObjectKind::Mesh(mesh) = &mut file.objects[0].kind else {
            unreachable!()
        };
        mesh.matrix = Mat4::from_scale(Vec3::new(-2.0, 1.0, 1.0));
        let meshes = object_meshes(&file, |_, m| m.matrix, &mut Vec::new());
        // inverse scales x by -1/2, the flip makes it +1/2.
        assert!(
            meshes[0].primitives[0]
                .mesh
                .positions
                .contains(&Vec3::new(0.5, 0.0, 0.0))
        );
    }

    #[test]
    fn faces_split_by_material() {
        let mut file = folded([1, 1]);
        file.materials.push(Material::named("RED"));
        let ObjectKind::Mesh(mesh) = &mut file.objects[0].kind else {
            unreachable!()
        };
        mesh.material_groups.push(MaterialGroup {
            material: "red".into(),
            faces: vec![1],
        });
        let meshes = object_meshes(&file, |_, m| m.matrix, &mut Vec::new());
        let mats: Vec<_> = meshes[0].primitives.iter().map(|p| p.material).collect();
        assert_eq!(mats, vec![None, Some(0)]);
    }

    use super::super::model::ObjectKind;
}
