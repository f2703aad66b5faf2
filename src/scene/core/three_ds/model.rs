//! The plain data model of a parsed `.3ds` file: what the chunks say, nothing interpreted yet.
//!
//! Positions are as stored (world space at the file's current frame), angles as stored
//! (degrees in the editor chunks, radians in keyframer rotation keys), colours in 0..1.
//! [`super::scene::SceneGraph`] turns this into object-space meshes and a node hierarchy.

use glam::{Mat4, Vec2, Vec3};

use super::error::Warning;

/// Everything read from one `.3ds` file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ThreeDsFile {
    /// File format version (0x0002), usually 3.
    pub version: Option<u32>,
    /// Mesh version (0x3D3E).
    pub mesh_version: Option<u32>,
    /// Master scale (0x0100): one file unit in scene units. 1.0 when absent or zero.
    pub master_scale: f32,
    /// Scene ambient light colour (0x2100).
    pub ambient_light: Option<Rgb>,
    /// Materials in file order.
    pub materials: Vec<Material>,
    /// Named objects in file order.
    pub objects: Vec<Object>,
    /// Keyframer data, when the file has it.
    pub keyframer: Option<Keyframer>,
    /// What the parser recovered from.
    pub warnings: Vec<Warning>,
}

impl ThreeDsFile {
    /// Index of the material with this name, compared case-insensitively (as assimp does).
    pub fn material_index(&self, name: &str) -> Option<usize> {
        self.materials
            .iter()
            .position(|m| m.name.eq_ignore_ascii_case(name))
    }

    /// Total faces over all mesh objects.
    pub fn face_count(&self) -> usize {
        self.meshes().map(|(_, m)| m.faces.len()).sum()
    }

    /// Total vertices over all mesh objects.
    pub fn vertex_count(&self) -> usize {
        self.meshes().map(|(_, m)| m.vertices.len()).sum()
    }

    /// The mesh objects with their names.
    pub fn meshes(&self) -> impl Iterator<Item = (&str, &TriMesh)> {
        self.objects.iter().filter_map(|o| match &o.kind {
            ObjectKind::Mesh(m) => Some((o.name.as_str(), m)),
            _ => None,
        })
    }
}

/// An RGB colour, each channel 0..1.
pub type Rgb = [f32; 3];

/// A named object of the editor chunk (0x4000).
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Object name (unique within a file by 3ds Max's rules, but not enforced here).
    pub name: String,
    /// Hidden in the editor (0x4010).
    pub hidden: bool,
    /// What the object is.
    pub kind: ObjectKind,
}

/// The payload of a named object.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectKind {
    /// A triangle mesh (0x4100).
    Mesh(TriMesh),
    /// A light (0x4600).
    Light(Light),
    /// A camera (0x4700).
    Camera(Camera),
    /// An object with none of the above (a dummy helper, or an unknown kind).
    Empty,
}

/// A triangle mesh as stored: vertices in world space at the file's current frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions (0x4110).
    pub vertices: Vec<Vec3>,
    /// Texture coordinates (0x4140), one per vertex when present.
    pub uvs: Vec<Vec2>,
    /// Triangles (0x4120).
    pub faces: Vec<Face>,
    /// Smoothing-group bits per face (0x4150); empty when absent, zeros where short.
    pub smoothing: Vec<u32>,
    /// Faces per material (0x4130), in file order.
    pub material_groups: Vec<MaterialGroup>,
    /// The object's matrix at save time (0x4160), axes as columns. Identity when absent.
    pub matrix: Mat4,
    /// Whether the file had a mesh matrix.
    pub has_matrix: bool,
    /// Editor colour index (0x4165).
    pub color_index: Option<u8>,
}

/// One triangle: three vertex indices and the edge-visibility flags word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Face {
    /// Vertex indices, counter-clockwise seen from the front.
    pub indices: [u16; 3],
    /// Edge visibility and wrap flags as stored.
    pub flags: u16,
}

/// Faces assigned to one material.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MaterialGroup {
    /// Material name as written (matched case-insensitively).
    pub material: String,
    /// Indices into [`TriMesh::faces`].
    pub faces: Vec<u32>,
}

/// A material entry (0xAFFF).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (0xA000).
    pub name: String,
    /// Ambient colour (0xA010).
    pub ambient: Option<Rgb>,
    /// Diffuse colour (0xA020).
    pub diffuse: Option<Rgb>,
    /// Specular colour (0xA030).
    pub specular: Option<Rgb>,
    /// Shininess 0..1 (0xA040).
    pub shininess: Option<f32>,
    /// Shininess strength 0..1 (0xA041).
    pub shininess_strength: Option<f32>,
    /// Transparency 0..1, 0 = opaque (0xA050).
    pub transparency: Option<f32>,
    /// Transparency falloff 0..1 (0xA052).
    pub transparency_falloff: Option<f32>,
    /// Reflection blur 0..1 (0xA053).
    pub reflection_blur: Option<f32>,
    /// Self-illumination 0..1 (0xA084).
    pub self_illumination: Option<f32>,
    /// Rendered from both sides (0xA081).
    pub two_sided: bool,
    /// Additive transparency (0xA083).
    pub additive: bool,
    /// Wireframe rendering (0xA085).
    pub wireframe: bool,
    /// Shading mode (0xA100).
    pub shading: Shading,
    /// Diffuse texture (0xA200).
    pub texture: Option<TextureMap>,
    /// Specular map (0xA204).
    pub specular_map: Option<TextureMap>,
    /// Opacity map (0xA210).
    pub opacity_map: Option<TextureMap>,
    /// Reflection map (0xA220).
    pub reflection_map: Option<TextureMap>,
    /// Bump map (0xA230).
    pub bump_map: Option<TextureMap>,
    /// Shininess map (0xA33C).
    pub shininess_map: Option<TextureMap>,
    /// Self-illumination map (0xA33D).
    pub self_illumination_map: Option<TextureMap>,
}

impl Material {
    /// A material with only a name; every property absent.
    pub fn named(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ambient: None,
            diffuse: None,
            specular: None,
            shininess: None,
            shininess_strength: None,
            transparency: None,
            transparency_falloff: None,
            reflection_blur: None,
            self_illumination: None,
            two_sided: false,
            additive: false,
            wireframe: false,
            shading: Shading::Gouraud,
            texture: None,
            specular_map: None,
            opacity_map: None,
            reflection_map: None,
            bump_map: None,
            shininess_map: None,
            self_illumination_map: None,
        }
    }

    /// Every texture map with the slot it fills.
    pub fn maps(&self) -> impl Iterator<Item = (MapSlot, &TextureMap)> {
        [
            (MapSlot::Diffuse, &self.texture),
            (MapSlot::Specular, &self.specular_map),
            (MapSlot::Opacity, &self.opacity_map),
            (MapSlot::Reflection, &self.reflection_map),
            (MapSlot::Bump, &self.bump_map),
            (MapSlot::Shininess, &self.shininess_map),
            (MapSlot::SelfIllumination, &self.self_illumination_map),
        ]
        .into_iter()
        .filter_map(|(slot, map)| map.as_ref().map(|m| (slot, m)))
    }
}

/// Which texture slot of a material a map fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapSlot {
    /// Diffuse colour.
    Diffuse,
    /// Specular colour.
    Specular,
    /// Opacity.
    Opacity,
    /// Environment reflection.
    Reflection,
    /// Bump (height).
    Bump,
    /// Shininess.
    Shininess,
    /// Self-illumination.
    SelfIllumination,
}

/// 3D Studio shading modes (0xA100).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// Wireframe.
    Wire,
    /// Flat (faceted).
    Flat,
    /// Gouraud (smooth).
    #[default]
    Gouraud,
    /// Phong.
    Phong,
    /// Metal.
    Metal,
}

impl Shading {
    /// Decodes the stored `u16`; unknown values read as Gouraud.
    pub fn from_u16(value: u16) -> Self {
        match value {
            0 => Self::Wire,
            1 => Self::Flat,
            3 => Self::Phong,
            4 => Self::Metal,
            _ => Self::Gouraud,
        }
    }
}

/// A texture map of a material.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureMap {
    /// File name as stored, usually upper-case 8.3 (0xA300).
    pub file: String,
    /// Blend amount 0..1 (the map's percentage chunk).
    pub amount: Option<f32>,
    /// Tiling flags (0xA351).
    pub tiling: Tiling,
    /// U scale (0xA354), 1.0 by default.
    pub u_scale: f32,
    /// V scale (0xA356), 1.0 by default.
    pub v_scale: f32,
    /// U offset (0xA358).
    pub u_offset: f32,
    /// V offset (0xA35A).
    pub v_offset: f32,
    /// Rotation in degrees (0xA35C).
    pub rotation_degrees: f32,
}

impl TextureMap {
    /// A map of this file with default placement.
    pub fn new(file: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            amount: None,
            tiling: Tiling(0),
            u_scale: 1.0,
            v_scale: 1.0,
            u_offset: 0.0,
            v_offset: 0.0,
            rotation_degrees: 0.0,
        }
    }
}

/// Map tiling flags (0xA351) as stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Tiling(pub u16);

impl Tiling {
    /// Decal mapping (bit 0x1): the map is laid over the diffuse colour.
    pub fn decal(self) -> bool {
        self.0 & 0x0001 != 0
    }
    /// Mirror tiling (bit 0x2): every other tile is mirrored.
    pub fn mirror(self) -> bool {
        self.0 & 0x0002 != 0
    }
    /// No tiling (bit 0x10, written by "clamp UV"): the map is shown once.
    pub fn no_tile(self) -> bool {
        self.0 & 0x0010 != 0
    }
    /// Summed-area filtering instead of pyramidal (bit 0x20).
    pub fn summed_area(self) -> bool {
        self.0 & 0x0020 != 0
    }
}

/// A light (0x4600) as stored in the editor chunk.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// Position in world space.
    pub position: Vec3,
    /// Colour.
    pub color: Rgb,
    /// The light is switched off (0x4620).
    pub off: bool,
    /// Intensity multiplier (0x465B), 1.0 by default.
    pub multiplier: f32,
    /// Attenuation enabled (0x4625).
    pub attenuate: bool,
    /// Inner and outer attenuation ranges (0x4659/0x465A).
    pub inner_range: Option<f32>,
    /// Outer attenuation range.
    pub outer_range: Option<f32>,
    /// Spot parameters when the light is a spot (0x4610).
    pub spot: Option<Spot>,
}

/// Spot light parameters (0x4610).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spot {
    /// Target point in world space.
    pub target: Vec3,
    /// Hotspot cone angle in degrees (full angle).
    pub hotspot_degrees: f32,
    /// Falloff cone angle in degrees (full angle).
    pub falloff_degrees: f32,
}

/// A camera (0x4700) as stored in the editor chunk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position in world space.
    pub position: Vec3,
    /// Target point in world space.
    pub target: Vec3,
    /// Roll about the view axis in degrees.
    pub roll_degrees: f32,
    /// Lens focal length in mm (35 mm film).
    pub lens_mm: f32,
    /// Near and far ranges (0x4720).
    pub ranges: Option<(f32, f32)>,
}

impl Camera {
    /// Horizontal field of view in radians for 36 mm-wide film.
    ///
    /// ```
    /// # use bevy_walkthrough::scene::three_ds::Camera;
    /// # use glam::Vec3;
    /// let cam = Camera { position: Vec3::ZERO, target: Vec3::X, roll_degrees: 0.0, lens_mm: 18.0, ranges: None };
    /// assert!((cam.horizontal_fov() - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    /// ```
    pub fn horizontal_fov(&self) -> f32 {
        let lens = if self.lens_mm > 1e-3 {
            self.lens_mm
        } else {
            43.456
        };
        2.0 * (18.0 / lens).atan()
    }
}

/// Keyframer data (0xB000).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Keyframer {
    /// First and last frame of the active segment (0xB008).
    pub segment: Option<(u32, u32)>,
    /// Current frame as stored (0xB009); see [`Keyframer::current_frame`].
    pub current_time: Option<u32>,
    /// Nodes in file order.
    pub nodes: Vec<Node>,
}

/// Ticks per frame when an exporter writes the current time in 1/4800 s ticks at 30 fps.
pub const TICKS_PER_FRAME: u32 = 160;

impl Keyframer {
    /// The frame at which the file's mesh matrices and vertices were saved.
    ///
    /// The format stores a frame number, but 3ds Max exporters often write ticks (160 per frame
    /// at 30 fps) instead; a value past the segment end that is a whole number of ticks inside
    /// the segment is read as ticks.
    pub fn current_frame(&self) -> u32 {
        let time = self.current_time.unwrap_or(0);
        let end = self.segment.map_or(u32::MAX, |(_, end)| end);
        if time > end && time.is_multiple_of(TICKS_PER_FRAME) && time / TICKS_PER_FRAME <= end {
            time / TICKS_PER_FRAME
        } else {
            time
        }
    }
}

/// The kind of a keyframer node, from its chunk id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeKind {
    /// Ambient light (0xB001).
    Ambient,
    /// Mesh object or dummy (0xB002).
    Object,
    /// Camera (0xB003).
    Camera,
    /// Camera target (0xB004).
    CameraTarget,
    /// Omni light (0xB005).
    Light,
    /// Spot light target (0xB006).
    LightTarget,
    /// Spot light (0xB007).
    Spot,
}

/// A keyframer node: hierarchy, pivot and animation tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node id (0xB030); the node's position in the file when absent.
    pub id: u16,
    /// Kind of node.
    pub kind: NodeKind,
    /// Name of the object this node animates (0xB010); `$$$DUMMY` for dummies.
    pub name: String,
    /// Instance name (0xB011), used by dummies and instances.
    pub instance_name: Option<String>,
    /// The two flag words of the node header.
    pub flags: [u16; 2],
    /// Parent node id; `None` for roots (stored as 0xFFFF).
    pub parent: Option<u16>,
    /// Pivot point in object space (0xB013).
    pub pivot: Vec3,
    /// Bounding box of a dummy (0xB014).
    pub bounds: Option<(Vec3, Vec3)>,
    /// Position track (0xB020).
    pub position: Track<Vec3>,
    /// Rotation track (0xB021): each key is an angle in radians and an axis, **relative to the
    /// previous key**.
    pub rotation: Track<AxisAngle>,
    /// Scale track (0xB022).
    pub scale: Track<Vec3>,
    /// Roll track in degrees (0xB024), cameras only.
    pub roll: Track<f32>,
    /// Field-of-view track in degrees (0xB023), cameras only.
    pub fov: Track<f32>,
    /// Hide track (0xB029): frames at which visibility toggles.
    pub hide: Track<()>,
}

impl Node {
    /// An untracked node.
    pub fn new(id: u16, kind: NodeKind, name: impl Into<String>) -> Self {
        Self {
            id,
            kind,
            name: name.into(),
            instance_name: None,
            flags: [0; 2],
            parent: None,
            pivot: Vec3::ZERO,
            bounds: None,
            position: Track::default(),
            rotation: Track::default(),
            scale: Track::default(),
            roll: Track::default(),
            fov: Track::default(),
            hide: Track::default(),
        }
    }

    /// The name shown for this node: the instance name when set, else the object name.
    pub fn display_name(&self) -> &str {
        self.instance_name.as_deref().unwrap_or(&self.name)
    }
}

/// A rotation key value: angle in radians about an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisAngle {
    /// Angle in radians.
    pub angle: f32,
    /// Rotation axis (not necessarily normalised; zero for "no rotation").
    pub axis: Vec3,
}

/// An animation track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track<T> {
    /// Track flags (bits 0-1: 0 single, 2 repeat, 3 loop).
    pub flags: u16,
    /// Keys in file order.
    pub keys: Vec<Key<T>>,
}

impl<T> Default for Track<T> {
    fn default() -> Self {
        Self {
            flags: 0,
            keys: Vec::new(),
        }
    }
}

/// One key of a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key<T> {
    /// Frame number.
    pub frame: u32,
    /// Spline parameters of the key.
    pub tcb: Tcb,
    /// The value.
    pub value: T,
}

/// Kochanek–Bartels (TCB) spline parameters of a key, with easing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tcb {
    /// Tension, -1..1.
    pub tension: f32,
    /// Continuity, -1..1.
    pub continuity: f32,
    /// Bias, -1..1.
    pub bias: f32,
    /// Ease into this key, 0..1.
    pub ease_to: f32,
    /// Ease out of this key, 0..1.
    pub ease_from: f32,
}
