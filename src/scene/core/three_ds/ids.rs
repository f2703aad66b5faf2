//! Chunk identifiers of the `.3ds` format (paper III.B: "the functional information of the block
//! is judged according to the block ID").
//!
//! Only the chunks this crate reads are named; every other id is skipped by its length.

/// Root chunk of a `.3ds` file.
pub const MAIN: u16 = 0x4D4D;
/// Alternate roots written by 3D Studio for project (`.prj`) and material library (`.mli`) files.
pub const PROJECT: u16 = 0xC23D;
/// Material library root.
pub const MATERIAL_LIBRARY: u16 = 0x3DAA;
/// File format version (u32).
pub const M3D_VERSION: u16 = 0x0002;

/// Colour as three `f32` in 0..1 (gamma-corrected).
pub const COLOR_F32: u16 = 0x0010;
/// Colour as three `u8` (gamma-corrected).
pub const COLOR_U8: u16 = 0x0011;
/// Colour as three `u8` (linear, not gamma-corrected).
pub const LIN_COLOR_U8: u16 = 0x0012;
/// Colour as three `f32` (linear, not gamma-corrected).
pub const LIN_COLOR_F32: u16 = 0x0013;
/// Percentage as `u16` 0..100.
pub const PERCENT_U16: u16 = 0x0030;
/// Percentage as `f32` 0..100.
pub const PERCENT_F32: u16 = 0x0031;
/// Percentage as `f64` 0..100 (rare).
pub const PERCENT_F64: u16 = 0x0032;

/// Editor data: materials, objects, scale, ambient light.
pub const EDITOR: u16 = 0x3D3D;
/// Mesh version inside the editor chunk.
pub const MESH_VERSION: u16 = 0x3D3E;
/// One unit in the file equals this many of the scene's units.
pub const MASTER_SCALE: u16 = 0x0100;
/// Scene ambient light colour.
pub const AMBIENT_LIGHT: u16 = 0x2100;

/// Named object: a C string then one of trimesh, light or camera.
pub const NAMED_OBJECT: u16 = 0x4000;
/// The object is hidden in the editor.
pub const OBJ_HIDDEN: u16 = 0x4010;
/// Triangle mesh.
pub const TRIMESH: u16 = 0x4100;
/// `u16` count then that many `f32` xyz vertices, stored in world space.
pub const POINT_ARRAY: u16 = 0x4110;
/// `u16` count then that many `u16` vertex flags.
pub const POINT_FLAG_ARRAY: u16 = 0x4111;
/// `u16` count then that many faces (`u16` a, b, c, flags), followed by sub-chunks.
pub const FACE_ARRAY: u16 = 0x4120;
/// Faces using one material: C string, `u16` count, `u16` face indices.
pub const MSH_MAT_GROUP: u16 = 0x4130;
/// `u16` count then that many `f32` uv pairs.
pub const TEX_VERTS: u16 = 0x4140;
/// One `u32` smoothing-group bit mask per face.
pub const SMOOTH_GROUP: u16 = 0x4150;
/// The object's matrix at save time: three axis rows and the origin, 12 `f32`.
pub const MESH_MATRIX: u16 = 0x4160;
/// Editor colour index of the mesh.
pub const MESH_COLOR: u16 = 0x4165;

/// Light: position (3 `f32`), then colour and sub-chunks.
pub const LIGHT: u16 = 0x4600;
/// The light is off.
pub const LIGHT_OFF: u16 = 0x4620;
/// Spot light: target (3 `f32`), hotspot and falloff angles in degrees.
pub const SPOTLIGHT: u16 = 0x4610;
/// Light attenuation is on.
pub const LIGHT_ATTENUATE: u16 = 0x4625;
/// Light outer range (`f32`).
pub const LIGHT_OUTER_RANGE: u16 = 0x465A;
/// Light inner range (`f32`).
pub const LIGHT_INNER_RANGE: u16 = 0x4659;
/// Light multiplier (`f32`).
pub const LIGHT_MULTIPLIER: u16 = 0x465B;
/// Camera: position, target, roll (degrees) and lens (mm).
pub const CAMERA: u16 = 0x4700;
/// Camera near and far ranges.
pub const CAMERA_RANGES: u16 = 0x4720;

/// Material entry.
pub const MAT_ENTRY: u16 = 0xAFFF;
/// Material name (C string).
pub const MAT_NAME: u16 = 0xA000;
/// Ambient colour.
pub const MAT_AMBIENT: u16 = 0xA010;
/// Diffuse colour.
pub const MAT_DIFFUSE: u16 = 0xA020;
/// Specular colour.
pub const MAT_SPECULAR: u16 = 0xA030;
/// Shininess percentage.
pub const MAT_SHININESS: u16 = 0xA040;
/// Shininess strength percentage.
pub const MAT_SHIN_STRENGTH: u16 = 0xA041;
/// Transparency percentage.
pub const MAT_TRANSPARENCY: u16 = 0xA050;
/// Transparency falloff percentage.
pub const MAT_XPFALL: u16 = 0xA052;
/// Reflection blur percentage.
pub const MAT_REFBLUR: u16 = 0xA053;
/// Self-illumination percentage.
pub const MAT_SELF_ILPCT: u16 = 0xA084;
/// Two-sided flag (no payload).
pub const MAT_TWO_SIDE: u16 = 0xA081;
/// Additive transparency flag (no payload).
pub const MAT_ADDITIVE: u16 = 0xA083;
/// Wireframe flag (no payload).
pub const MAT_WIRE: u16 = 0xA085;
/// Shading mode (`u16`: 0 wire, 1 flat, 2 Gouraud, 3 Phong, 4 metal).
pub const MAT_SHADING: u16 = 0xA100;
/// Diffuse texture map.
pub const MAT_TEXMAP: u16 = 0xA200;
/// Specular map.
pub const MAT_SPECMAP: u16 = 0xA204;
/// Opacity map.
pub const MAT_OPACMAP: u16 = 0xA210;
/// Reflection map.
pub const MAT_REFLMAP: u16 = 0xA220;
/// Bump map.
pub const MAT_BUMPMAP: u16 = 0xA230;
/// Shininess map.
pub const MAT_SHINMAP: u16 = 0xA33C;
/// Self-illumination map.
pub const MAT_SELFIMAP: u16 = 0xA33D;
/// Map file name (C string).
pub const MAP_FILENAME: u16 = 0xA300;
/// Map tiling flags (`u16`).
pub const MAP_TILING: u16 = 0xA351;
/// Map U scale.
pub const MAP_U_SCALE: u16 = 0xA354;
/// Map V scale.
pub const MAP_V_SCALE: u16 = 0xA356;
/// Map U offset.
pub const MAP_U_OFFSET: u16 = 0xA358;
/// Map V offset.
pub const MAP_V_OFFSET: u16 = 0xA35A;
/// Map rotation in degrees.
pub const MAP_ANGLE: u16 = 0xA35C;

/// Keyframer data.
pub const KFDATA: u16 = 0xB000;
/// Ambient light node.
pub const AMBIENT_NODE: u16 = 0xB001;
/// Object (mesh or dummy) node.
pub const OBJECT_NODE: u16 = 0xB002;
/// Camera node.
pub const CAMERA_NODE: u16 = 0xB003;
/// Camera target node.
pub const TARGET_NODE: u16 = 0xB004;
/// Omni light node.
pub const LIGHT_NODE: u16 = 0xB005;
/// Spot light target node.
pub const L_TARGET_NODE: u16 = 0xB006;
/// Spot light node.
pub const SPOTLIGHT_NODE: u16 = 0xB007;
/// Active frame segment (two `u32`).
pub const KFSEG: u16 = 0xB008;
/// Current frame (`u32`; some exporters write ticks of 1/4800 s).
pub const KFCURTIME: u16 = 0xB009;
/// Keyframer header.
pub const KFHDR: u16 = 0xB00A;
/// Node header: name, two flag words, parent id.
pub const NODE_HDR: u16 = 0xB010;
/// Instance name of a node (dummies and instances).
pub const INSTANCE_NAME: u16 = 0xB011;
/// Pivot point (3 `f32`).
pub const PIVOT: u16 = 0xB013;
/// Bounding box of a dummy node (6 `f32`).
pub const BOUNDBOX: u16 = 0xB014;
/// Morph smoothing angle.
pub const MORPH_SMOOTH: u16 = 0xB015;
/// Position track.
pub const POS_TRACK_TAG: u16 = 0xB020;
/// Rotation track.
pub const ROT_TRACK_TAG: u16 = 0xB021;
/// Scale track.
pub const SCL_TRACK_TAG: u16 = 0xB022;
/// Field-of-view track.
pub const FOV_TRACK_TAG: u16 = 0xB023;
/// Roll track.
pub const ROLL_TRACK_TAG: u16 = 0xB024;
/// Hide track.
pub const HIDE_TRACK_TAG: u16 = 0xB029;
/// Node id (`u16`).
pub const NODE_ID: u16 = 0xB030;
