//! Step 4, tile content: one tile's mesh as glTF 2.0 binary (`.glb`), written with the
//! `gltf` crate's JSON types and [`gltf::binary::Glb`]. Positions are relative to the tile's
//! centre (the node's translation), so they stay small whatever the scene's extent; axes are
//! glTF's y-up, which 3D Tiles turns into its z-up tile frame. One primitive per material;
//! each vertex carries its feature id (`_FEATURE_ID_0`, `EXT_mesh_features`) and the tile
//! holds a property table of its features (`EXT_structural_metadata`).
//!
//! [`read_glb`] reads such a file (or any glTF binary) back into world-space triangles.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};

use glam::{Mat4, Vec3};
use gltf::json::{self as gj, validation::Checked::Valid, validation::USize64};
use serde_json::{Value as Json, json};

use super::TilesError;
use super::metadata::Schema;
use super::scene::TileScene;
use crate::gis::core::Attributes;
use crate::mesh::core::MeshData;

/// Normals are split where faces meet at more than this angle (degrees).
pub const CREASE_DEGREES: f32 = 40.0;

/// What one written `.glb` holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ContentStats {
    /// Triangles.
    pub triangles: usize,
    /// Vertices.
    pub vertices: usize,
    /// Features in its property table.
    pub features: usize,
    /// Bytes of the file.
    pub bytes: usize,
}

/// Writes `mesh` (y-up scene positions, each triangle's feature in `triangle_materials`) as
/// a glTF binary around `centre`, with the materials and feature attributes of `scene`.
pub fn write_glb(
    mesh: &MeshData,
    centre: Vec3,
    scene: &TileScene,
    schema: &Schema,
) -> Result<(Vec<u8>, ContentStats), TilesError> {
    mesh.validate()
        .map_err(|e| TilesError::Gltf(e.to_string()))?;
    let known = |f: &u32| {
        (*f as usize) < scene.features.len()
            && (scene.features[*f as usize].material as usize) < scene.materials.len()
    };
    if mesh.triangle_materials.len() != mesh.triangle_count()
        || !mesh.triangle_materials.iter().all(known)
    {
        return Err(TilesError::Gltf(
            "each triangle needs a feature of the scene (triangle_materials)".into(),
        ));
    }
    let mesh = shaded(mesh);
    // Local feature ids in order of first use, and triangles grouped by material.
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut rows: Vec<&Attributes> = Vec::new();
    let mut groups: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (t, &global) in mesh.triangle_materials.iter().enumerate() {
        let feature = &scene.features[global as usize];
        local.entry(global).or_insert_with(|| {
            rows.push(&feature.attributes);
            rows.len() as u32 - 1
        });
        groups.entry(feature.material).or_default().push(t);
    }
    let mut out = Writer::default();
    let mut stats = ContentStats {
        features: rows.len(),
        ..ContentStats::default()
    };
    let mut materials = HashMap::new();
    let mut primitives = Vec::new();
    for (material, tris) in &groups {
        let m = &scene.materials[*material as usize];
        let index = *materials.entry(*material).or_insert_with(|| {
            out.root.push(gj::Material {
                name: Some(m.name.clone()),
                double_sided: m.double_sided,
                pbr_metallic_roughness: gj::material::PbrMetallicRoughness {
                    base_color_factor: gj::material::PbrBaseColorFactor(m.color),
                    metallic_factor: gj::material::StrengthFactor(0.0),
                    roughness_factor: gj::material::StrengthFactor(1.0),
                    ..Default::default()
                },
                ..Default::default()
            })
        });
        let p = out.primitive(&mesh, tris, centre, &local, index);
        stats.triangles += tris.len();
        stats.vertices += p.1;
        primitives.push(p.0);
    }
    let table = out.property_table(schema, &rows);
    let root = &mut out.root;
    let mesh_index = root.push(gj::Mesh {
        extensions: None,
        extras: Default::default(),
        name: None,
        primitives,
        weights: None,
    });
    let node = root.push(gj::Node {
        mesh: Some(mesh_index),
        translation: Some(centre.to_array()),
        ..Default::default()
    });
    let scene_index = root.push(gj::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: vec![node],
    });
    root.scene = Some(scene_index);
    root.asset.generator = Some(concat!("bevy_walkthrough ", env!("CARGO_PKG_VERSION")).into());
    root.extensions_used = vec!["EXT_mesh_features".into(), "EXT_structural_metadata".into()];
    let mut ext = gj::extensions::root::Root::default();
    ext.others.insert(
        "EXT_structural_metadata".into(),
        json!({ "schema": schema.to_json(), "propertyTables": [table] }),
    );
    root.extensions = Some(ext);
    let bytes = out.finish()?;
    stats.bytes = bytes.len();
    Ok((bytes, stats))
}

/// The glTF being built: its JSON and its binary chunk.
#[derive(Default)]
struct Writer {
    root: gj::Root,
    bin: Vec<u8>,
}

impl Writer {
    /// Appends `data` as a buffer view (8-byte aligned).
    fn view(
        &mut self,
        data: &[u8],
        target: Option<gj::buffer::Target>,
    ) -> gj::Index<gj::buffer::View> {
        self.bin.resize(self.bin.len().next_multiple_of(8), 0);
        let offset = self.bin.len();
        self.bin.extend_from_slice(data);
        self.root.push(gj::buffer::View {
            buffer: gj::Index::new(0),
            byte_length: USize64(data.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    /// A tightly packed accessor over a new view of `data`.
    fn accessor(
        &mut self,
        data: &[u8],
        count: usize,
        kind: gj::accessor::Type,
        component: gj::accessor::ComponentType,
        target: Option<gj::buffer::Target>,
        bounds: Option<(Json, Json)>,
    ) -> gj::Index<gj::Accessor> {
        let view = self.view(data, target);
        let (min, max) = bounds.unzip();
        self.root.push(gj::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(gj::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// One primitive of triangles `tris`; returns it and its vertex count.
    fn primitive(
        &mut self,
        mesh: &MeshData,
        tris: &[usize],
        centre: Vec3,
        local: &HashMap<u32, u32>,
        material: gj::Index<gj::Material>,
    ) -> (gj::mesh::Primitive, usize) {
        use gj::accessor::{ComponentType as C, Type as T};
        use gj::buffer::Target;
        let mut remap: HashMap<(u32, u32), u32> = HashMap::new();
        let (mut pos, mut nrm, mut fid, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        let mut features = std::collections::HashSet::new();
        for &t in tris {
            let feature = local[&mesh.triangle_materials[t]];
            features.insert(feature);
            for &v in &mesh.indices[3 * t..3 * t + 3] {
                let next = remap.len() as u32;
                let i = *remap.entry((v, feature)).or_insert_with(|| {
                    let p = mesh.positions[v as usize] - centre;
                    (lo, hi) = (lo.min(p), hi.max(p));
                    pos.extend(p.to_array().map(f32::to_le_bytes).concat());
                    nrm.extend(
                        mesh.normals[v as usize]
                            .to_array()
                            .map(f32::to_le_bytes)
                            .concat(),
                    );
                    fid.extend((feature as f32).to_le_bytes());
                    next
                });
                idx.extend(i.to_le_bytes());
            }
        }
        let n = remap.len();
        let bounds = Some((json!(lo.to_array()), json!(hi.to_array())));
        let array = Some(Target::ArrayBuffer);
        let position = self.accessor(&pos, n, T::Vec3, C::F32, array, bounds);
        let normal = self.accessor(&nrm, n, T::Vec3, C::F32, array, None);
        let feature = self.accessor(&fid, n, T::Scalar, C::F32, array, None);
        let indices = self.accessor(
            &idx,
            3 * tris.len(),
            T::Scalar,
            C::U32,
            Some(Target::ElementArrayBuffer),
            None,
        );
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(gj::mesh::Semantic::Positions), position);
        attributes.insert(Valid(gj::mesh::Semantic::Normals), normal);
        attributes.insert(
            Valid(gj::mesh::Semantic::Extras("FEATURE_ID_0".into())),
            feature,
        );
        let mut ext = gj::extensions::mesh::Primitive::default();
        ext.others.insert(
            "EXT_mesh_features".into(),
            json!({ "featureIds": [{ "featureCount": features.len(), "attribute": 0, "propertyTable": 0 }] }),
        );
        let primitive = gj::mesh::Primitive {
            attributes,
            extensions: Some(ext),
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(gj::mesh::Mode::Triangles),
            targets: None,
        };
        (primitive, n)
    }

    /// The property table of `rows`, its columns stored as buffer views.
    fn property_table(&mut self, schema: &Schema, rows: &[&Attributes]) -> Json {
        let mut properties = serde_json::Map::new();
        for column in schema.columns(rows) {
            if column.values.is_empty() {
                // Only strings can be empty, and only when every one is: the property is
                // left out (it is optional; a viewer reads its `noData`, ""), because glTF
                // buffer views cannot be empty.
                continue;
            }
            let values = self.view(&column.values, None).value();
            let mut p = json!({ "values": values });
            if let Some(offsets) = &column.offsets {
                p["stringOffsets"] = json!(self.view(offsets, None).value());
                p["stringOffsetType"] = json!("UINT32");
            }
            properties.insert(schema.properties[column.property].id.clone(), p);
        }
        json!({ "class": schema.class, "count": rows.len(), "properties": properties })
    }

    /// The `.glb` bytes.
    fn finish(mut self) -> Result<Vec<u8>, TilesError> {
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        self.root.buffers.push(gj::Buffer {
            byte_length: USize64(self.bin.len() as u64),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let mut json = self
            .root
            .to_vec()
            .map_err(|e| TilesError::Gltf(e.to_string()))?;
        json.resize(json.len().next_multiple_of(4), b' ');
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: (12 + 8 + json.len() + 8 + self.bin.len()) as u32,
            },
            json: json.into(),
            bin: Some(self.bin.into()),
        };
        glb.to_vec().map_err(|e| TilesError::Gltf(e.to_string()))
    }
}

/// `mesh` with a unit normal per vertex: its own normals when every one is usable, else
/// normals of the faces around each vertex, split where faces meet at more than
/// [`CREASE_DEGREES`] (walls and roofs keep hard edges).
pub fn shaded(mesh: &MeshData) -> Cow<'_, MeshData> {
    let usable = mesh.normals.len() == mesh.positions.len()
        && mesh
            .normals
            .iter()
            .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-2);
    if usable {
        return Cow::Borrowed(mesh);
    }
    let faces: Vec<Vec3> = mesh
        .triangles()
        .map(|[a, b, c]| (b - a).cross(c - a))
        .collect();
    let cos = CREASE_DEGREES.to_radians().cos();
    // Per vertex, clusters of its faces: (vertex, seed normal, summed normal, new index).
    let mut clusters: Vec<Vec<(Vec3, Vec3, u32)>> = vec![Vec::new(); mesh.vertex_count()];
    let mut out = MeshData {
        triangle_materials: mesh.triangle_materials.clone(),
        ..MeshData::default()
    };
    for (t, corners) in mesh.indices.chunks_exact(3).enumerate() {
        let face = faces[t];
        let unit = face.normalize_or_zero();
        for &v in corners {
            let list = &mut clusters[v as usize];
            let at = list.iter().position(|(seed, _, _)| seed.dot(unit) >= cos);
            let at = at.unwrap_or_else(|| {
                list.push((unit, Vec3::ZERO, out.positions.len() as u32));
                out.positions.push(mesh.positions[v as usize]);
                list.len() - 1
            });
            list[at].1 += face;
            out.indices.push(list[at].2);
        }
    }
    out.normals = vec![Vec3::Y; out.positions.len()];
    for (seed, sum, index) in clusters.into_iter().flatten() {
        let n = sum.normalize_or_zero();
        out.normals[index as usize] = if n == Vec3::ZERO {
            seed.normalize_or(Vec3::Y)
        } else {
            n
        };
    }
    Cow::Owned(out)
}

/// The triangles of a glTF binary: every mesh of the default scene (or the first) in world
/// space (node transforms applied), y-up as written; each triangle's `triangle_materials`
/// is its `_FEATURE_ID_0` (0 without one). Returns the mesh and the property-table rows.
pub fn read_glb(bytes: &[u8]) -> Result<(MeshData, usize), TilesError> {
    let gltf = parse_gltf(bytes)?;
    let blob = gltf.blob.as_deref().unwrap_or_default();
    let meshes = gltf_meshes(&gltf.document, &[blob])?;
    let mut out = MeshData::default();
    for m in meshes {
        out.append(&m.mesh);
    }
    let features = gltf
        .document
        .extensions()
        .and_then(|e| e.get("EXT_structural_metadata"))
        .and_then(|m| m["propertyTables"][0]["count"].as_u64())
        .unwrap_or(0) as usize;
    Ok((out, features))
}

/// Parses and validates a glTF (JSON or binary). The `gltf` crate panics on some broken files
/// (an index past an empty array while validating); that is caught and becomes an error.
pub fn parse_gltf(bytes: &[u8]) -> Result<gltf::Gltf, TilesError> {
    guarded(|| gltf::Gltf::from_slice(bytes).map_err(|e| TilesError::Gltf(e.to_string())))
}

/// Runs `f`, turning a panic inside the `gltf` crate into an error.
fn guarded<T>(f: impl FnOnce() -> Result<T, TilesError>) -> Result<T, TilesError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(TilesError::Gltf(format!(
            "the file is broken (the glTF reader failed: {why})"
        )))
    })
}

/// One primitive of a glTF scene in world space.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfMesh {
    /// The node's name (or `node{i}`).
    pub name: String,
    /// Positions, normals when given, indices; `triangle_materials` the feature id.
    pub mesh: MeshData,
    /// The material's base colour.
    pub color: [f32; 4],
    /// The material is double-sided.
    pub double_sided: bool,
}

/// Every triangle primitive of the default scene (or the first) of `document`, in world
/// space; `buffers` are the document's buffers in order. Accessors that do not fit their
/// buffer are an error, never a panic.
pub fn gltf_meshes(
    document: &gltf::Document,
    buffers: &[&[u8]],
) -> Result<Vec<GltfMesh>, TilesError> {
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next());
    let mut stack: Vec<(gltf::Node, Mat4)> = scene
        .map(|s| s.nodes().map(|n| (n, Mat4::IDENTITY)).collect())
        .unwrap_or_default();
    let mut out = Vec::new();
    let mut visited = 0usize;
    while let Some((node, parent)) = stack.pop() {
        visited += 1;
        if visited > document.nodes().len() {
            return Err(TilesError::Gltf("the node hierarchy has a cycle".into()));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        stack.extend(node.children().map(|c| (c, world)));
        let Some(mesh) = node.mesh() else { continue };
        for primitive in mesh.primitives() {
            if primitive.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let mut data = read_primitive(&primitive, buffers)?;
            data.transform(glam::Affine3A::from_mat4(world));
            let material = primitive.material();
            out.push(GltfMesh {
                name: node
                    .name()
                    .map_or(format!("node{}", node.index()), str::to_string),
                mesh: data,
                color: material.pbr_metallic_roughness().base_color_factor(),
                double_sided: material.double_sided(),
            });
        }
    }
    Ok(out)
}

fn read_primitive(primitive: &gltf::Primitive, buffers: &[&[u8]]) -> Result<MeshData, TilesError> {
    let reader = primitive.reader(|b| buffers.get(b.index()).copied());
    let bad = |what: &str| {
        TilesError::Gltf(format!(
            "primitive {}: {what} does not fit its buffer",
            primitive.index()
        ))
    };
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| bad("POSITION"))?
        .map(Vec3::from)
        .collect();
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    let normals: Vec<Vec3> = reader
        .read_normals()
        .map(|n| n.map(Vec3::from).collect())
        .unwrap_or_default();
    let mut triangle_materials = Vec::new();
    let feature_attribute = primitive
        .attributes()
        .find(|(s, _)| *s == gltf::Semantic::Extras("FEATURE_ID_0".into()));
    if let Some((_, accessor)) = feature_attribute {
        let ids = feature_ids(accessor, buffers).ok_or_else(|| bad("_FEATURE_ID_0"))?;
        triangle_materials = indices
            .chunks_exact(3)
            .map(|t| ids.get(t[0] as usize).copied().unwrap_or(0))
            .collect();
    }
    let mut mesh = MeshData {
        positions,
        indices,
        normals,
        triangle_materials,
        ..MeshData::default()
    };
    if mesh.normals.len() != mesh.positions.len() {
        mesh.normals.clear();
    }
    mesh.indices.truncate(mesh.indices.len() / 3 * 3);
    if !mesh.triangle_materials.is_empty() {
        mesh.triangle_materials.truncate(mesh.triangle_count());
    }
    mesh.validate()
        .map_err(|e| TilesError::Gltf(format!("primitive {}: {e}", primitive.index())))?;
    Ok(mesh)
}

/// A feature-id attribute as integers (`FLOAT`, `UNSIGNED_BYTE` or `UNSIGNED_SHORT`, as
/// `EXT_mesh_features` allows); `None` when it does not fit its buffer.
fn feature_ids(accessor: gltf::Accessor, buffers: &[&[u8]]) -> Option<Vec<u32>> {
    use gltf::accessor::{DataType, Iter};
    let get = |b: gltf::Buffer| buffers.get(b.index()).copied();
    Some(match accessor.data_type() {
        DataType::F32 => Iter::<f32>::new(accessor, get)?.map(|x| x as u32).collect(),
        DataType::U8 => Iter::<u8>::new(accessor, get)?.map(u32::from).collect(),
        DataType::U16 => Iter::<u16>::new(accessor, get)?.map(u32::from).collect(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gis::core::Value;
    use crate::tiles::core::scene::{SceneItem, TileMaterial};

    fn two_boxes() -> (TileScene, MeshData) {
        let mut scene = TileScene::new("building");
        let m = scene.add_material(TileMaterial {
            name: "white".into(),
            color: [1.0; 4],
            double_sided: false,
        });
        let mut content = MeshData::default();
        for i in 0..2 {
            let name = Value::Text(format!("b{i}"));
            let f = scene.add_feature(crate::gis::core::Attributes(vec![("name".into(), name)]), m);
            let mut mesh = crate::tiles::core::tiling::tests::unit_box();
            mesh.positions
                .iter_mut()
                .for_each(|p| *p += Vec3::new(1000.0 + 3.0 * i as f32, 0.0, 0.0));
            scene.items.push(SceneItem {
                mesh,
                feature: f,
                keep_whole: true,
            });
        }
        for i in 0..2u32 {
            content.append(&scene.items[i as usize].mesh);
        }
        content.triangle_materials = (0..24).map(|t| t / 12).collect();
        (scene, content)
    }

    #[test]
    fn a_tile_round_trips_with_flat_normals_and_features() {
        let (scene, content) = two_boxes();
        let schema = Schema::infer(&scene.class, &scene.features);
        let centre = Vec3::new(1002.0, 0.5, 0.5);
        let (bytes, stats) = write_glb(&content, centre, &scene, &schema).unwrap();
        // A box's 8 corners split into 3 normals each: 24 vertices per box.
        assert_eq!(
            (stats.triangles, stats.vertices, stats.features),
            (24, 48, 2)
        );
        let (back, features) = read_glb(&bytes).unwrap();
        assert_eq!(features, 2);
        assert_eq!(back.triangle_materials, content.triangle_materials);
        for (t, tri) in back.triangles().enumerate() {
            let orig: Vec<[Vec3; 3]> = content.triangles().collect();
            for k in 0..3 {
                assert!(
                    tri[k].distance(orig[t][k]) < 1e-4,
                    "positions survive the centre shift"
                );
            }
        }
        assert!(
            back.normals
                .iter()
                .all(|n| [n.x, n.y, n.z].iter().any(|c| c.abs() > 0.999))
        );
    }

    #[test]
    fn an_all_empty_text_property_is_left_out() {
        let (mut scene, content) = two_boxes();
        for f in &mut scene.features {
            f.attributes
                .0
                .push(("note".into(), Value::Text(String::new())));
        }
        let schema = Schema::infer(&scene.class, &scene.features);
        let (bytes, _) = write_glb(&content, Vec3::ZERO, &scene, &schema).unwrap();
        let gltf = parse_gltf(&bytes).unwrap();
        assert!(gltf.views().all(|v| v.length() > 0), "no empty buffer view");
        let ext = gltf.extensions().unwrap()["EXT_structural_metadata"].clone();
        let table = &ext["propertyTables"][0]["properties"];
        assert!(table.get("note").is_none() && table.get("name").is_some());
    }

    #[test]
    fn broken_tiles_are_errors_not_panics() {
        let (scene, content) = two_boxes();
        let schema = Schema::infer(&scene.class, &scene.features);
        let (bytes, _) = write_glb(&content, Vec3::ZERO, &scene, &schema).unwrap();
        for cut in (0..bytes.len()).step_by(7) {
            assert!(read_glb(&bytes[..cut]).is_err() || cut >= bytes.len() - 4);
        }
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..2000 {
            let mut b = bytes.clone();
            for _ in 0..4 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let at = (state % b.len() as u64) as usize;
                b[at] ^= 1 << (state >> 60 & 7);
            }
            let _ = read_glb(&b);
        }
    }
}
