//! The scene world of a loaded [`City`](super::City) (paper III.B, "pull the white mold"):
//! one entity per building under a [`CityRoot`], its labelled mesh (`Building{i}`) and the
//! material of its rule class (`Material{c}`), a `RoamObstacle` with its [`BuildingInfo`];
//! and a `RoamGround` plane under it all.
//!
//! A class whose style names a facade texture gets it on its walls (`Facade{c}` with the
//! mipmapped `FacadeTexture{t}`, one per distinct texture), repeated once per storey by the
//! extruder's wall UVs and tinted by the class colour; its roofs and floors stay plain, as a
//! child entity (`Building{i}Roof`) of the building.

use bevy::asset::{AssetPath, LoadContext, RenderAssetUsages};
use bevy::prelude::*;

use super::building::{BuildingInfo, CityRoot};
use super::city::PlacedBuilding;
use super::crs::enu_to_y_up;
use super::extrude::Part;
use super::rules::{Rules, Style};
use crate::mesh::{MeshData, bevy_mesh};
use crate::roam::{RoamGround, RoamObstacle};
use crate::texturing::texture_image;
use crate::texturing::textures::TexelEncoding;

/// The buildings gathered for the scene world, and the rule classes' styles (the default
/// style first).
pub(super) struct CityParts {
    buildings: Vec<PlacedBuilding>,
    classes: Vec<(String, Style)>,
    /// The distinct facade textures the classes name, by path, decoded and mipmapped (see
    /// [`facade_image`]); read once however many classes share one.
    facades: Vec<(String, Image)>,
}

/// A class's materials: the plain one, and the facade one when it has a texture.
struct ClassMaterials {
    plain: Handle<StandardMaterial>,
    facade: Option<Handle<StandardMaterial>>,
}

impl CityParts {
    /// Nothing gathered yet, with the classes of `rules`.
    pub(super) fn new(rules: &Rules) -> Self {
        let mut classes = vec![("default".to_string(), rules.default_style.clone())];
        classes.extend(
            rules
                .classes
                .iter()
                .map(|c| (c.name.clone(), c.style.clone())),
        );
        Self {
            buildings: Vec::new(),
            facades: Vec::new(),
            classes,
        }
    }

    /// Reads and mipmaps the facade texture of every class that names one (a load
    /// dependency, so editing it reloads the city); one that cannot be read or decoded is
    /// warned about and its class keeps plain walls.
    pub(super) async fn load_facades(&mut self, load_context: &mut LoadContext<'_>) {
        let mut tried = Vec::new();
        for (name, style) in &self.classes {
            let Some(path) = &style.texture else { continue };
            if tried.contains(&path) {
                continue;
            }
            tried.push(path);
            let bytes = load_context
                .read_asset_bytes(AssetPath::parse(path).clone_owned())
                .await
                .map_err(|e| e.to_string());
            match bytes.and_then(|b| facade_image(&b)) {
                Ok(image) => self.facades.push((path.clone(), image)),
                Err(e) => warn!(
                    "{}: class {name}: facade texture {path}: {e}; plain walls",
                    load_context.path()
                ),
            }
        }
    }

    /// Gathers one building.
    pub(super) fn add(&mut self, building: PlacedBuilding) {
        self.buildings.push(building);
    }

    /// Labels the meshes and materials and builds the scene world.
    pub(super) fn finish(
        self,
        load_context: &mut LoadContext<'_>,
        ground: bool,
    ) -> (Handle<WorldAsset>, Vec<Handle<Mesh>>) {
        let textures: Vec<(String, Handle<Image>)> = (self.facades.into_iter().enumerate())
            .map(|(t, (path, image))| {
                (
                    path,
                    load_context.add_labeled_asset(format!("FacadeTexture{t}"), image),
                )
            })
            .collect();
        let materials: Vec<ClassMaterials> = (self.classes.iter().enumerate())
            .map(|(i, (_, style))| {
                let texture = textures
                    .iter()
                    .find(|(p, _)| Some(p) == style.texture.as_ref());
                class_materials(load_context, i, style, texture.map(|(_, h)| h.clone()))
            })
            .collect();
        let mut world = World::default();
        let root = world
            .spawn((
                Name::new(load_context.path().to_string()),
                CityRoot,
                Transform::default(),
                Visibility::default(),
            ))
            .id();
        let mut meshes = Vec::with_capacity(self.buildings.len());
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (i, b) in self.buildings.into_iter().enumerate() {
            let at = enu_to_y_up(b.anchor);
            if let Some((l, h)) = b.mesh.bounds() {
                (lo, hi) = (lo.min(at + l), hi.max(at + h));
            }
            let class = b.decision.class.map_or(0, |c| c + 1);
            let info = BuildingInfo::new(&b, self.classes[class].0.clone());
            let building = world
                .spawn((
                    Name::new(format!("building {}", b.record)),
                    info,
                    Transform::from_translation(at),
                    RoamObstacle,
                    ChildOf(root),
                ))
                .id();
            let label = format!("Building{i}");
            let class = &materials[class];
            let drawn = draw_building(&mut world, load_context, building, label, &b.mesh, class);
            meshes.extend(drawn);
        }
        if ground && lo.x.is_finite() {
            spawn_ground(&mut world, load_context, root, lo, hi);
        }
        let scene = load_context.add_labeled_asset("Scene0".to_string(), WorldAsset::new(world));
        (scene, meshes)
    }
}

/// Draws a building: one mesh with the plain material, or, for a facade class, its walls with
/// the facade material and its roof and floor on a child (inside the building's obstacle,
/// so not one itself) with the plain one. Returns the meshes.
fn draw_building(
    world: &mut World,
    load_context: &mut LoadContext<'_>,
    building: Entity,
    label: String,
    mesh: &MeshData,
    materials: &ClassMaterials,
) -> Vec<Handle<Mesh>> {
    let ClassMaterials { plain, facade } = materials;
    let Some(facade) = facade else {
        return vec![draw(world, load_context, building, label, mesh, plain)];
    };
    let walls = mesh.filter_triangles(|p| p == Part::Wall as u32);
    let rest = mesh.filter_triangles(|p| p != Part::Wall as u32);
    let roof = world
        .spawn((Name::new("roof"), Transform::default(), ChildOf(building)))
        .id();
    vec![
        draw(world, load_context, building, label.clone(), &walls, facade),
        draw(world, load_context, roof, label + "Roof", &rest, plain),
    ]
}

/// Gives `entity` the labelled mesh of `mesh` and `material`; returns the mesh.
fn draw(
    world: &mut World,
    load_context: &mut LoadContext<'_>,
    entity: Entity,
    label: String,
    mesh: &MeshData,
    material: &Handle<StandardMaterial>,
) -> Handle<Mesh> {
    let mesh = load_context.add_labeled_asset(label, bevy_mesh(mesh, RenderAssetUsages::default()));
    world
        .entity_mut(entity)
        .insert((Mesh3d(mesh.clone()), MeshMaterial3d(material.clone())));
    mesh
}

/// The plain material of class `i` (its colour) and, with a facade texture, the facade
/// material (the texture tinted by the colour).
fn class_materials(
    load_context: &mut LoadContext<'_>,
    i: usize,
    style: &Style,
    facade: Option<Handle<Image>>,
) -> ClassMaterials {
    let [r, g, b, a] = style.color;
    let base = StandardMaterial {
        base_color: Color::linear_rgba(r, g, b, a),
        perceptual_roughness: 0.85,
        ..default()
    };
    let facade = facade.map(|texture| {
        let material = StandardMaterial {
            base_color_texture: Some(texture),
            ..base.clone()
        };
        load_context.add_labeled_asset(format!("Facade{i}"), material)
    });
    ClassMaterials {
        plain: load_context.add_labeled_asset(format!("Material{i}"), base),
        facade,
    }
}

/// A facade texture as a repeating sRGB `Image` with its full mip chain (Bevy makes no mips
/// for PNG or JPEG, and unmipped windows shimmer at a distance): decoded, then resized to the
/// next power-of-two square (one tile covers one storey square, whatever its pixels' aspect),
/// at most [`FACADE_MAX`] pixels.
fn facade_image(bytes: &[u8]) -> Result<Image, String> {
    let decoded = ::image::load_from_memory(bytes).map_err(|e| e.to_string())?;
    let side = decoded.width().max(decoded.height()).next_power_of_two();
    let side = side.clamp(1, FACADE_MAX);
    let square = ::image::imageops::resize(
        &decoded.to_rgba8(),
        side,
        side,
        ::image::imageops::FilterType::Triangle,
    );
    texture_image(&square, TexelEncoding::Srgb).map_err(|e| e.to_string())
}

/// The largest facade texture side kept, in pixels.
const FACADE_MAX: u32 = 1024;

/// A `RoamGround` plane under the city, 30 m beyond its buildings on every side.
fn spawn_ground(
    world: &mut World,
    load_context: &mut LoadContext<'_>,
    root: Entity,
    lo: Vec3,
    hi: Vec3,
) {
    let size = Vec2::new(hi.x - lo.x, hi.z - lo.z) + Vec2::splat(60.0);
    let centre = Vec3::new((lo.x + hi.x) / 2.0, lo.y.min(0.0), (lo.z + hi.z) / 2.0);
    let mesh = Plane3d::default().mesh().size(size.x, size.y).build();
    let mesh = load_context.add_labeled_asset("Ground".to_string(), mesh);
    let material = load_context.add_labeled_asset(
        "GroundMaterial".to_string(),
        StandardMaterial {
            base_color: Color::srgb(0.36, 0.38, 0.37),
            perceptual_roughness: 0.95,
            ..default()
        },
    );
    world.spawn((
        Name::new("ground"),
        Mesh3d(mesh),
        MeshMaterial3d(material),
        Transform::from_translation(centre),
        RoamGround,
        ChildOf(root),
    ));
}
