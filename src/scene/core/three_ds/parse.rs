//! Walks the chunk tree of a `.3ds` file into a [`ThreeDsFile`] (paper III.B a).
//!
//! Stages: main chunk → editor chunk (master scale, ambient, materials, named objects) and
//! keyframer chunk (see [`super::keyframer`]). Each known chunk has a small reader; every
//! unknown chunk is skipped by its length.

use glam::{Mat4, Vec2, Vec3, Vec4};

use super::chunk::{Chunk, Reader, f32_at, root_chunk, u16_at};
use super::error::{ThreeDsError, Warning};
use super::ids;
use super::keyframer::parse_keyframer;
use super::model::*;

/// Smallest file the reference importers accept: a main chunk and a version chunk.
const MIN_FILE_LEN: usize = 16;

/// Parses a `.3ds` file from memory.
///
/// Damage the reference importers recover from is kept in [`ThreeDsFile::warnings`].
///
/// ```
/// use bevy_walkthrough::scene::three_ds::{parse, ThreeDsError};
/// assert_eq!(parse(&[]), Err(ThreeDsError::Empty));
/// ```
pub fn parse(bytes: &[u8]) -> Result<ThreeDsFile, ThreeDsError> {
    if bytes.is_empty() {
        return Err(ThreeDsError::Empty);
    }
    if bytes.len() < MIN_FILE_LEN {
        return Err(ThreeDsError::TooShort { len: bytes.len() });
    }
    let mut warnings = Vec::new();
    let root = root_chunk(bytes, &mut warnings)?;
    if !matches!(root.id, ids::MAIN | ids::PROJECT | ids::MATERIAL_LIBRARY) {
        return Err(ThreeDsError::NotThreeDs { found: root.id });
    }
    let mut file = ThreeDsFile {
        master_scale: 1.0,
        ..Default::default()
    };
    let mut ctx = Ctx { warnings };
    for chunk in collect_children(&root, 0, &mut ctx) {
        match chunk.id {
            ids::M3D_VERSION => file.version = Some(chunk.reader().u32()?),
            ids::EDITOR => parse_editor(&chunk, &mut file, &mut ctx)?,
            ids::MAT_ENTRY => file.materials.push(parse_material(&chunk, &mut ctx)?),
            ids::KFDATA => file.keyframer = Some(parse_keyframer(&chunk, &mut ctx)?),
            _ => {}
        }
    }
    file.warnings = ctx.warnings;
    Ok(file)
}

/// Parsing state shared by the chunk readers.
pub(super) struct Ctx {
    pub warnings: Vec<Warning>,
}

impl Ctx {
    pub fn warn(&mut self, offset: usize, message: impl Into<String>) {
        self.warnings.push(Warning {
            offset,
            message: message.into(),
        });
    }
}

/// The sub-chunks of `chunk` starting `skip` bytes into its data.
///
/// Collected so the caller can keep borrowing the context; the list is bounded by the chunk's
/// size (at most one entry per 6 bytes).
pub(super) fn collect_children<'a>(
    chunk: &Chunk<'a>,
    skip: usize,
    ctx: &mut Ctx,
) -> Vec<Chunk<'a>> {
    chunk.children(skip, &mut ctx.warnings).collect()
}

fn parse_editor(editor: &Chunk, file: &mut ThreeDsFile, ctx: &mut Ctx) -> Result<(), ThreeDsError> {
    for chunk in collect_children(editor, 0, ctx) {
        match chunk.id {
            ids::MESH_VERSION => file.mesh_version = Some(chunk.reader().u32()?),
            ids::MASTER_SCALE => {
                let scale = chunk.reader().f32()?;
                file.master_scale = if scale.is_finite() && scale > 0.0 {
                    scale
                } else {
                    ctx.warn(chunk.offset, format!("master scale {scale} replaced by 1"));
                    1.0
                };
            }
            ids::AMBIENT_LIGHT => file.ambient_light = parse_color(&chunk, ctx)?,
            ids::MAT_ENTRY => file.materials.push(parse_material(&chunk, ctx)?),
            ids::NAMED_OBJECT => file.objects.push(parse_object(&chunk, ctx)?),
            _ => {}
        }
    }
    Ok(())
}

/// Reads a colour chunk's sub-chunks, preferring the linear encodings when both are present.
fn parse_color(parent: &Chunk, ctx: &mut Ctx) -> Result<Option<Rgb>, ThreeDsError> {
    let mut gamma = None;
    let mut linear = None;
    for chunk in collect_children(parent, 0, ctx) {
        let mut r = chunk.reader();
        match chunk.id {
            ids::COLOR_F32 => gamma = Some(read_f32_rgb(&mut r)?),
            ids::LIN_COLOR_F32 => linear = Some(read_f32_rgb(&mut r)?),
            ids::COLOR_U8 => gamma = Some(read_u8_rgb(&mut r)?),
            ids::LIN_COLOR_U8 => linear = Some(read_u8_rgb(&mut r)?),
            _ => {}
        }
    }
    let color = linear.or(gamma);
    if let Some(c) = color
        && c.iter().any(|v| !v.is_finite())
    {
        ctx.warn(parent.offset, "colour with a non-finite channel ignored");
        return Ok(None);
    }
    Ok(color)
}

fn read_f32_rgb(r: &mut Reader) -> Result<Rgb, ThreeDsError> {
    Ok([r.f32()?, r.f32()?, r.f32()?])
}

fn read_u8_rgb(r: &mut Reader) -> Result<Rgb, ThreeDsError> {
    let b = r.bytes(3)?;
    Ok([b[0], b[1], b[2]].map(|v| f32::from(v) / 255.0))
}

/// Reads a percentage chunk's sub-chunk as a fraction 0..1.
fn parse_percent(parent: &Chunk, ctx: &mut Ctx) -> Result<Option<f32>, ThreeDsError> {
    let mut value = None;
    for chunk in collect_children(parent, 0, ctx) {
        let mut r = chunk.reader();
        let percent = match chunk.id {
            ids::PERCENT_U16 => f32::from(r.u16()?),
            ids::PERCENT_F32 => r.f32()?,
            ids::PERCENT_F64 => r.f64()? as f32,
            _ => continue,
        };
        if percent.is_finite() {
            value = Some(percent / 100.0);
        } else {
            ctx.warn(chunk.offset, "non-finite percentage ignored");
        }
    }
    Ok(value)
}

fn parse_material(entry: &Chunk, ctx: &mut Ctx) -> Result<Material, ThreeDsError> {
    let mut mat = Material::named("");
    for chunk in collect_children(entry, 0, ctx) {
        match chunk.id {
            ids::MAT_NAME => mat.name = chunk.reader().cstring(&mut ctx.warnings),
            ids::MAT_AMBIENT => mat.ambient = parse_color(&chunk, ctx)?,
            ids::MAT_DIFFUSE => mat.diffuse = parse_color(&chunk, ctx)?,
            ids::MAT_SPECULAR => mat.specular = parse_color(&chunk, ctx)?,
            ids::MAT_SHININESS => mat.shininess = parse_percent(&chunk, ctx)?,
            ids::MAT_SHIN_STRENGTH => mat.shininess_strength = parse_percent(&chunk, ctx)?,
            ids::MAT_TRANSPARENCY => mat.transparency = parse_percent(&chunk, ctx)?,
            ids::MAT_XPFALL => mat.transparency_falloff = parse_percent(&chunk, ctx)?,
            ids::MAT_REFBLUR => mat.reflection_blur = parse_percent(&chunk, ctx)?,
            ids::MAT_SELF_ILPCT => mat.self_illumination = parse_percent(&chunk, ctx)?,
            ids::MAT_TWO_SIDE => mat.two_sided = true,
            ids::MAT_ADDITIVE => mat.additive = true,
            ids::MAT_WIRE => mat.wireframe = true,
            ids::MAT_SHADING => mat.shading = Shading::from_u16(chunk.reader().u16()?),
            ids::MAT_TEXMAP => mat.texture = parse_map(&chunk, ctx)?,
            ids::MAT_SPECMAP => mat.specular_map = parse_map(&chunk, ctx)?,
            ids::MAT_OPACMAP => mat.opacity_map = parse_map(&chunk, ctx)?,
            ids::MAT_REFLMAP => mat.reflection_map = parse_map(&chunk, ctx)?,
            ids::MAT_BUMPMAP => mat.bump_map = parse_map(&chunk, ctx)?,
            ids::MAT_SHINMAP => mat.shininess_map = parse_map(&chunk, ctx)?,
            ids::MAT_SELFIMAP => mat.self_illumination_map = parse_map(&chunk, ctx)?,
            _ => {}
        }
    }
    if mat.name.is_empty() {
        ctx.warn(entry.offset, "material without a name");
    }
    Ok(mat)
}

/// Reads a texture map chunk. A map without a file name is dropped with a warning.
fn parse_map(parent: &Chunk, ctx: &mut Ctx) -> Result<Option<TextureMap>, ThreeDsError> {
    let mut map = TextureMap::new("");
    for chunk in collect_children(parent, 0, ctx) {
        let mut r = chunk.reader();
        match chunk.id {
            ids::MAP_FILENAME => map.file = r.cstring(&mut ctx.warnings),
            ids::PERCENT_U16 => map.amount = Some(f32::from(r.u16()?) / 100.0),
            ids::PERCENT_F32 => map.amount = Some(r.f32()? / 100.0),
            ids::MAP_TILING => map.tiling = Tiling(r.u16()?),
            ids::MAP_U_SCALE => map.u_scale = finite_or(r.f32()?, 1.0, chunk.offset, ctx),
            ids::MAP_V_SCALE => map.v_scale = finite_or(r.f32()?, 1.0, chunk.offset, ctx),
            ids::MAP_U_OFFSET => map.u_offset = finite_or(r.f32()?, 0.0, chunk.offset, ctx),
            ids::MAP_V_OFFSET => map.v_offset = finite_or(r.f32()?, 0.0, chunk.offset, ctx),
            ids::MAP_ANGLE => map.rotation_degrees = finite_or(r.f32()?, 0.0, chunk.offset, ctx),
            _ => {}
        }
    }
    if map.file.is_empty() {
        ctx.warn(
            parent.offset,
            format!("map 0x{:04X} without a file name ignored", parent.id),
        );
        return Ok(None);
    }
    Ok(Some(map))
}

fn finite_or(value: f32, default: f32, offset: usize, ctx: &mut Ctx) -> f32 {
    if value.is_finite() {
        value
    } else {
        ctx.warn(offset, format!("non-finite value replaced by {default}"));
        default
    }
}

fn parse_object(chunk: &Chunk, ctx: &mut Ctx) -> Result<Object, ThreeDsError> {
    let mut reader = chunk.reader();
    let name = reader.cstring(&mut ctx.warnings);
    let mut object = Object {
        name,
        hidden: false,
        kind: ObjectKind::Empty,
    };
    for child in collect_children(chunk, reader.position(), ctx) {
        match child.id {
            ids::OBJ_HIDDEN => object.hidden = true,
            ids::TRIMESH => {
                object.kind = ObjectKind::Mesh(parse_trimesh(&child, &object.name, ctx)?)
            }
            ids::LIGHT => object.kind = ObjectKind::Light(parse_light(&child, ctx)?),
            ids::CAMERA => object.kind = ObjectKind::Camera(parse_camera(&child, ctx)?),
            _ => {}
        }
    }
    Ok(object)
}

fn parse_trimesh(chunk: &Chunk, name: &str, ctx: &mut Ctx) -> Result<TriMesh, ThreeDsError> {
    let mut mesh = TriMesh {
        matrix: Mat4::IDENTITY,
        ..Default::default()
    };
    for child in collect_children(chunk, 0, ctx) {
        let mut r = child.reader();
        match child.id {
            ids::POINT_ARRAY => mesh.vertices.extend(
                r.counted_bytes(12)?
                    .map(|c| Vec3::new(f32_at(c, 0), f32_at(c, 4), f32_at(c, 8))),
            ),
            ids::TEX_VERTS => {
                mesh.uvs = r
                    .counted_bytes(8)?
                    .map(|c| Vec2::new(f32_at(c, 0), f32_at(c, 4)))
                    .collect();
            }
            ids::FACE_ARRAY => parse_faces(&child, &mut mesh, name, ctx)?,
            ids::MESH_MATRIX => {
                let mut m = [0.0f32; 12];
                for v in &mut m {
                    *v = r.f32()?;
                }
                mesh.matrix = mesh_matrix(&m);
                mesh.has_matrix = true;
                if !mesh.matrix.is_finite() {
                    ctx.warn(
                        child.offset,
                        format!("object {name:?}: non-finite mesh matrix replaced by identity"),
                    );
                    mesh.matrix = Mat4::IDENTITY;
                }
            }
            ids::MESH_COLOR => mesh.color_index = Some(r.bytes(1)?[0]),
            _ => {}
        }
    }
    validate_mesh(&mut mesh, name, chunk.offset, ctx)?;
    Ok(mesh)
}

/// The stored mesh matrix rows are the object's X, Y and Z axes and its origin.
fn mesh_matrix(m: &[f32; 12]) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(m[0], m[1], m[2], 0.0),
        Vec4::new(m[3], m[4], m[5], 0.0),
        Vec4::new(m[6], m[7], m[8], 0.0),
        Vec4::new(m[9], m[10], m[11], 1.0),
    )
}

/// Reads the face array and the material and smoothing groups nested inside it.
fn parse_faces(
    chunk: &Chunk,
    mesh: &mut TriMesh,
    name: &str,
    ctx: &mut Ctx,
) -> Result<(), ThreeDsError> {
    let mut r = chunk.reader();
    let first = mesh.faces.len();
    let faces = r.counted_bytes(8)?.map(|c| Face {
        indices: [u16_at(c, 0), u16_at(c, 2), u16_at(c, 4)],
        flags: u16_at(c, 6),
    });
    mesh.faces.extend(faces);
    let count = mesh.faces.len() - first;
    for child in collect_children(chunk, r.position(), ctx) {
        let mut r = child.reader();
        match child.id {
            ids::MSH_MAT_GROUP => {
                let material = r.cstring(&mut ctx.warnings);
                let indices = r.counted(2, |r| r.u16())?;
                let (faces, dropped): (Vec<u16>, Vec<u16>) =
                    indices.into_iter().partition(|&f| usize::from(f) < count);
                if !dropped.is_empty() {
                    ctx.warn(
                        child.offset,
                        format!(
                            "object {name:?}: {} face indices of material {material:?} are out of range and ignored",
                            dropped.len()
                        ),
                    );
                }
                // Face indices are relative to this face array; shift them when an object has
                // several face arrays.
                let faces = faces
                    .into_iter()
                    .map(|f| u32::from(f) + first as u32)
                    .collect();
                mesh.material_groups.push(MaterialGroup { material, faces });
            }
            ids::SMOOTH_GROUP => {
                let entries = r.remaining() / 4;
                if entries > count {
                    return Err(ThreeDsError::SmoothingOverflow {
                        object: name.to_string(),
                        entries,
                        faces: count,
                    });
                }
                mesh.smoothing.resize(first, 0);
                for _ in 0..entries {
                    mesh.smoothing.push(r.u32()?);
                }
                if entries < count {
                    ctx.warn(
                        child.offset,
                        format!("object {name:?}: {entries} smoothing entries for {count} faces; the rest are faceted"),
                    );
                    mesh.smoothing.resize(first + count, 0);
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Checks indices and array lengths of a mesh, dropping faces that cannot be drawn.
fn validate_mesh(
    mesh: &mut TriMesh,
    name: &str,
    offset: usize,
    ctx: &mut Ctx,
) -> Result<(), ThreeDsError> {
    if mesh.vertices.is_empty() && !mesh.faces.is_empty() {
        return Err(ThreeDsError::FacesWithoutVertices {
            object: name.to_string(),
            faces: mesh.faces.len(),
        });
    }
    if !mesh.smoothing.is_empty() {
        mesh.smoothing.resize(mesh.faces.len(), 0);
    }
    if !mesh.uvs.is_empty() && mesh.uvs.len() != mesh.vertices.len() {
        ctx.warn(
            offset,
            format!(
                "object {name:?}: {} uvs for {} vertices; missing ones are (0, 0)",
                mesh.uvs.len(),
                mesh.vertices.len()
            ),
        );
        mesh.uvs.resize(mesh.vertices.len(), Vec2::ZERO);
    }
    let bad_vertices = mesh.vertices.iter().filter(|v| !v.is_finite()).count();
    if bad_vertices > 0 {
        ctx.warn(
            offset,
            format!(
                "object {name:?}: {bad_vertices} non-finite vertices; faces using them are dropped"
            ),
        );
    }
    let usable: Vec<bool> = mesh.vertices.iter().map(|v| v.is_finite()).collect();
    let valid = |f: &Face| {
        f.indices
            .iter()
            .all(|&i| usable.get(usize::from(i)).copied().unwrap_or(false))
    };
    let bad_faces = mesh.faces.iter().filter(|f| !valid(f)).count();
    if bad_faces > 0 {
        ctx.warn(
            offset,
            format!("object {name:?}: {bad_faces} faces reference missing or non-finite vertices and are dropped"),
        );
        drop_faces(mesh, |f| valid(f));
    }
    Ok(())
}

/// Removes faces failing `keep`, renumbering material groups and smoothing entries.
fn drop_faces(mesh: &mut TriMesh, keep: impl Fn(&Face) -> bool) {
    let mut remap = vec![None; mesh.faces.len()];
    let mut kept = Vec::with_capacity(mesh.faces.len());
    let mut smoothing = Vec::new();
    for (i, face) in mesh.faces.iter().enumerate() {
        if keep(face) {
            remap[i] = Some(kept.len() as u32);
            kept.push(*face);
            if let Some(&s) = mesh.smoothing.get(i) {
                smoothing.push(s);
            }
        }
    }
    mesh.faces = kept;
    mesh.smoothing = smoothing;
    for group in &mut mesh.material_groups {
        group.faces = group
            .faces
            .iter()
            .filter_map(|&f| remap.get(f as usize).copied().flatten())
            .collect();
    }
}

fn parse_light(chunk: &Chunk, ctx: &mut Ctx) -> Result<Light, ThreeDsError> {
    let mut r = chunk.reader();
    let position = r.vec3()?;
    let mut light = Light {
        position,
        color: [1.0; 3],
        off: false,
        multiplier: 1.0,
        attenuate: false,
        inner_range: None,
        outer_range: None,
        spot: None,
    };
    for child in collect_children(chunk, r.position(), ctx) {
        let mut cr = child.reader();
        match child.id {
            ids::COLOR_F32 => light.color = read_f32_rgb(&mut cr)?,
            ids::COLOR_U8 => light.color = read_u8_rgb(&mut cr)?,
            ids::LIGHT_OFF => light.off = true,
            ids::LIGHT_ATTENUATE => light.attenuate = true,
            ids::LIGHT_MULTIPLIER => {
                light.multiplier = finite_or(cr.f32()?, 1.0, child.offset, ctx)
            }
            ids::LIGHT_INNER_RANGE => light.inner_range = Some(cr.f32()?),
            ids::LIGHT_OUTER_RANGE => light.outer_range = Some(cr.f32()?),
            ids::SPOTLIGHT => {
                light.spot = Some(Spot {
                    target: cr.vec3()?,
                    hotspot_degrees: cr.f32()?,
                    falloff_degrees: cr.f32()?,
                });
            }
            _ => {}
        }
    }
    Ok(light)
}

fn parse_camera(chunk: &Chunk, ctx: &mut Ctx) -> Result<Camera, ThreeDsError> {
    let mut r = chunk.reader();
    let mut camera = Camera {
        position: r.vec3()?,
        target: r.vec3()?,
        roll_degrees: r.f32()?,
        lens_mm: r.f32()?,
        ranges: None,
    };
    for child in collect_children(chunk, r.position(), ctx) {
        if child.id == ids::CAMERA_RANGES {
            let mut cr = child.reader();
            camera.ranges = Some((cr.f32()?, cr.f32()?));
        }
    }
    if !(camera.position.is_finite() && camera.target.is_finite()) {
        ctx.warn(chunk.offset, "camera with non-finite position or target");
    }
    Ok(camera)
}
