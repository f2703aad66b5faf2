//! The paper's Fig. 5 scene as Bevy entities: a [`Landscape`] spawns the meadow of
//! [`content::meadow`] (terrain and the land round it, pond bed and
//! water, trees, flowers, grass, a vase and pillars, optionally a sun) with textured
//! materials, and a [`ProceduralSky`] camera gets the generated sky as skybox and environment
//! light, which is what the water reflects ("the water body can map the scene in the sky").
//! The water is blended over its bed ("the river bottom can be seen"), and [`Ripples`] scroll
//! its normal map. The grass sways in the [`Wind`]: morph targets (a lean and a wave along
//! x, a slower wave along z, from [`content::grass_sway`]) blended
//! on the GPU by weights that change with time, each tuft a little after the one upwind.
//!
//! Textures and materials are made once, when the first landscape or sky appears, and kept
//! in [`LandscapeMaterials`].

use bevy::image::ImageSampler;
use bevy::light::{
    CascadeShadowConfigBuilder, GeneratedEnvironmentMapLight, NotShadowCaster, Skybox,
};
use bevy::math::Affine2;
use bevy::mesh::morph::{MeshMorphWeights, MorphAttributes};
use bevy::pbr::{DistanceFog, FogFalloff};
use bevy::prelude::*;

use super::content::{self, Meadow, Placement};
use super::images::LandscapeTextures;
use super::mesh::TexturingError;
use super::plugin::TexturingSettings;
use super::terrain::Terrain;
use super::textures::sun_direction;
use super::wind;
use crate::mesh::MeshData;
use crate::roam::{RoamGround, RoamObstacle};
use bevy::mesh::MeshBuilder;

/// Spawns the Fig. 5 meadow as children of this entity (in its local space: a 40 m square
/// centred on it, y up) once it is added; [`LandscapeSpawned`] is triggered when done.
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
/// fn setup(mut commands: Commands) {
///     commands.spawn(Landscape { seed: 3, ..default() });
/// }
/// ```
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
#[require(Transform, Visibility)]
pub struct Landscape {
    /// Seed of the layout (where trees, flowers and grass stand, crown shapes).
    pub seed: u64,
    /// Also spawn a sun: a shadow-casting directional light from the sky's sun direction.
    pub sun: bool,
    /// Mark the parts for roaming: the terrain [`RoamGround`], tree trunks, stones and the
    /// water [`RoamObstacle`] (so roaming agents walk the meadow around them; harmless
    /// without the `RoamPlugin`).
    pub roam: bool,
}

impl Default for Landscape {
    fn default() -> Self {
        Self {
            seed: 1,
            sun: true,
            roam: true,
        }
    }
}

/// What a spawned landscape entity is.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq, Hash)]
pub enum LandscapePart {
    /// The ground.
    Terrain,
    /// The land round the ground, out into the fog (casts no shadows, not walkable).
    Backdrop,
    /// The pond's floor.
    PondBed,
    /// The pond's water surface.
    Water,
    /// A tree trunk.
    Trunk,
    /// A tree crown.
    Canopy,
    /// A flower.
    Flower,
    /// The grass tufts of one patch ([`content::GrassPatch`]).
    Grass,
    /// A vase or a pillar.
    Stone,
    /// The directional light.
    Sun,
}

/// The ground of a spawned landscape, for standing things on it (in the landscape's space).
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct LandscapeGround {
    /// Heightfield and parameters (its mesh is not kept).
    pub terrain: Terrain,
    /// Height of the pond's water.
    pub water_level: f32,
}

impl LandscapeGround {
    /// Ground height at `(x, z)` of the landscape's space.
    pub fn height_at(&self, x: f32, z: f32) -> f32 {
        self.terrain.height_at(x, z)
    }
}

/// A [`Landscape`]'s children were spawned.
#[derive(EntityEvent, Debug, Clone, Copy)]
pub struct LandscapeSpawned {
    /// The entity with the [`Landscape`].
    pub entity: Entity,
}

/// Gives a camera the generated sky: a `Skybox` and a `GeneratedEnvironmentMapLight` of the
/// same cubemap (filtered on the GPU), so glossy surfaces, the water above all, reflect it.
/// Brightness and intensity are in cd/m², as Bevy's.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct ProceduralSky {
    /// Skybox brightness.
    pub brightness: f32,
    /// Environment light intensity.
    pub intensity: f32,
}

impl Default for ProceduralSky {
    fn default() -> Self {
        Self {
            brightness: 1000.0,
            intensity: 1800.0,
        }
    }
}

impl ProceduralSky {
    /// Distance fog in the colours of the generated sky's horizon, with sunlit haze: a
    /// camera with [`ProceduralSky`] and this fog sees far hills fade into the sky (visibility
    /// 140 m).
    ///
    /// ```
    /// use bevy_walkthrough::texturing::ProceduralSky;
    /// let fog = ProceduralSky::haze();
    /// assert!(fog.directional_light_exponent > 1.0);
    /// ```
    pub fn haze() -> DistanceFog {
        DistanceFog {
            color: Color::srgb(0.74, 0.80, 0.86),
            directional_light_color: Color::srgba(1.0, 0.95, 0.85, 0.3),
            directional_light_exponent: 30.0,
            falloff: FogFalloff::from_visibility_colors(
                140.0,
                Color::srgb(0.55, 0.62, 0.7),
                Color::srgb(0.8, 0.85, 0.9),
            ),
        }
    }
}

/// Scrolls the normal map of this entity's `StandardMaterial` at `velocity` texture repeats
/// per second (the material's `uv_transform` is set from the elapsed time).
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct Ripples {
    /// Texture repeats per second in u and v.
    pub velocity: Vec2,
}

impl Default for Ripples {
    fn default() -> Self {
        Self {
            velocity: Vec2::new(0.02, 0.012),
        }
    }
}

/// The generated textures and the landscape's materials.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Debug, Clone)]
pub struct LandscapeMaterials {
    /// Every texture.
    pub textures: LandscapeTextures,
    /// Grass-textured ground.
    pub terrain: Handle<StandardMaterial>,
    /// Grass-textured distant land ([`LandscapePart::Backdrop`]): the same texture sampled
    /// without anisotropic filtering, which the haze would hide and which costs many texture
    /// taps per pixel on the grazing slopes near the horizon.
    pub backdrop: Handle<StandardMaterial>,
    /// Sandy pond bed (tinted by depth through vertex colours).
    pub bed: Handle<StandardMaterial>,
    /// Water: glossy, premultiplied-alpha blended, rippled normal map (each landscape gets a
    /// copy, so its ripples move on their own).
    pub water: Handle<StandardMaterial>,
    /// Bark.
    pub bark: Handle<StandardMaterial>,
    /// Foliage.
    pub leaves: Handle<StandardMaterial>,
    /// Stone for vases and pillars.
    pub stone: Handle<StandardMaterial>,
    /// White, for meshes coloured by their vertices (flowers).
    pub vertex_colour: Handle<StandardMaterial>,
    /// Grass blades: vertex colours, two-sided.
    pub grass_blades: Handle<StandardMaterial>,
}

impl LandscapeMaterials {
    /// Generates the textures and builds the materials.
    pub fn new(
        images: &mut Assets<Image>,
        materials: &mut Assets<StandardMaterial>,
        settings: &TexturingSettings,
    ) -> Result<Self, TexturingError> {
        let t = LandscapeTextures::generate(
            images,
            settings.texture_size,
            settings.sky_size,
            settings.seed,
        )?;
        let textured = |texture: &Handle<Image>, roughness: f32| StandardMaterial {
            base_color_texture: Some(texture.clone()),
            perceptual_roughness: roughness,
            reflectance: 0.3,
            ..default()
        };
        let water = StandardMaterial {
            // Premultiplied: the colour is what the water itself adds; the bed shows through
            // with weight 1 - alpha, while the sky's reflection is added at full strength.
            base_color: Color::linear_rgba(0.004, 0.012, 0.012, 0.42),
            alpha_mode: AlphaMode::Premultiplied,
            perceptual_roughness: 0.06,
            reflectance: 0.35,
            normal_map_texture: Some(t.water_normals.clone()),
            ..default()
        };
        let far_grass = images.get(&t.grass).cloned().map(|mut image| {
            if let ImageSampler::Descriptor(sampler) = &mut image.sampler {
                sampler.anisotropy_clamp = 1;
            }
            images.add(image)
        });
        let backdrop = textured(far_grass.as_ref().unwrap_or(&t.grass), 0.95);
        Ok(Self {
            terrain: materials.add(textured(&t.grass, 0.95)),
            backdrop: materials.add(backdrop),
            bed: materials.add(textured(&t.sand, 0.9)),
            water: materials.add(water),
            bark: materials.add(textured(&t.bark, 0.9)),
            leaves: materials.add(StandardMaterial {
                diffuse_transmission: 0.25,
                ..textured(&t.leaves, 0.8)
            }),
            stone: materials.add(textured(&t.stone, 0.55)),
            vertex_colour: materials.add(StandardMaterial {
                perceptual_roughness: 0.6,
                ..default()
            }),
            grass_blades: materials.add(StandardMaterial {
                perceptual_roughness: 0.85,
                reflectance: 0.25,
                double_sided: true,
                cull_mode: None,
                ..default()
            }),
            textures: t,
        })
    }
}

/// Entities that need the materials.
type NewLandscapeOrSky = Or<(Added<Landscape>, Added<ProceduralSky>)>;

/// Makes [`LandscapeMaterials`] when the first landscape or sky appears.
pub(super) fn prepare_materials(
    mut commands: Commands,
    existing: Option<Res<LandscapeMaterials>>,
    wanted: Query<(), NewLandscapeOrSky>,
    settings: Res<TexturingSettings>,
    mut images: ResMut<Assets<Image>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    if existing.is_some() || wanted.is_empty() {
        return;
    }
    match LandscapeMaterials::new(&mut images, &mut materials, &settings) {
        Ok(m) => commands.insert_resource(m),
        Err(e) => error!("landscape textures: {e}"),
    }
}

/// Spawns the children of new [`Landscape`]s.
pub(super) fn spawn_landscapes(
    mut commands: Commands,
    added: Query<(Entity, &Landscape), Added<Landscape>>,
    library: Option<Res<LandscapeMaterials>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let Some(library) = library else { return };
    for (entity, landscape) in &added {
        let meadow = match content::meadow(landscape.seed) {
            Ok(m) => m,
            Err(e) => {
                error!("landscape {entity}: {e}");
                continue;
            }
        };
        let water = materials.get(&library.water).cloned().unwrap_or_default();
        let water = materials.add(water);
        let mut spawner = Spawner {
            commands: &mut commands,
            meshes: &mut meshes,
            parent: entity,
            roam: landscape.roam,
        };
        spawner.meadow(&meadow, &library, water);
        if landscape.sun {
            spawner.sun();
        }
        let mut terrain = meadow.terrain;
        terrain.mesh = Default::default();
        commands.entity(entity).insert(LandscapeGround {
            terrain,
            water_level: meadow.pond.level,
        });
        commands.trigger(LandscapeSpawned { entity });
    }
}

/// Spawns meshes under one landscape.
struct Spawner<'a, 'w, 's> {
    commands: &'a mut Commands<'w, 's>,
    meshes: &'a mut Assets<Mesh>,
    parent: Entity,
    roam: bool,
}

impl Spawner<'_, '_, '_> {
    fn one(
        &mut self,
        part: LandscapePart,
        mesh: Handle<Mesh>,
        material: Handle<StandardMaterial>,
        transform: Transform,
    ) -> Entity {
        let mut entity = self.commands.spawn((
            part,
            Mesh3d(mesh),
            MeshMaterial3d(material),
            transform,
            ChildOf(self.parent),
        ));
        if self.roam {
            match part {
                LandscapePart::Terrain => {
                    entity.insert(RoamGround);
                }
                LandscapePart::Trunk | LandscapePart::Stone | LandscapePart::Water => {
                    entity.insert(RoamObstacle);
                }
                _ => {}
            }
        }
        entity.id()
    }

    fn many(
        &mut self,
        part: LandscapePart,
        variants: &[Handle<Mesh>],
        material: &Handle<StandardMaterial>,
        placements: &[Placement],
    ) {
        for p in placements {
            let transform = Transform::from_matrix(Mat4::from(p.transform));
            self.one(
                part,
                variants[p.variant].clone(),
                material.clone(),
                transform,
            );
        }
    }

    fn meadow(
        &mut self,
        m: &Meadow,
        library: &LandscapeMaterials,
        water: Handle<StandardMaterial>,
    ) {
        let id = Transform::IDENTITY;
        let terrain = self.meshes.add(m.terrain.mesh.build());
        self.one(LandscapePart::Terrain, terrain, library.terrain.clone(), id);
        let backdrop = self.meshes.add(m.backdrop.build());
        let far = self.one(
            LandscapePart::Backdrop,
            backdrop,
            library.backdrop.clone(),
            id,
        );
        self.commands.entity(far).insert(NotShadowCaster);
        let bed = self.meshes.add(m.pond.bed.build());
        self.one(LandscapePart::PondBed, bed, library.bed.clone(), id);
        let surface = self.meshes.add(m.pond.water.build());
        let w = self.one(LandscapePart::Water, surface, water, id);
        self.commands.entity(w).insert(Ripples::default());
        let trunks: Vec<_> = m
            .trees
            .iter()
            .map(|t| self.meshes.add(t.trunk.build()))
            .collect();
        let crowns: Vec<_> = m
            .trees
            .iter()
            .map(|t| self.meshes.add(t.canopy.build()))
            .collect();
        self.many(
            LandscapePart::Trunk,
            &trunks,
            &library.bark,
            &m.tree_placements,
        );
        self.many(
            LandscapePart::Canopy,
            &crowns,
            &library.leaves,
            &m.tree_placements,
        );
        let flowers: Vec<_> = m
            .flowers
            .iter()
            .map(|f| self.meshes.add(f.build()))
            .collect();
        self.many(
            LandscapePart::Flower,
            &flowers,
            &library.vertex_colour,
            &m.flower_placements,
        );
        let stones: Vec<_> = m
            .stones
            .iter()
            .map(|s| self.meshes.add(s.build()))
            .collect();
        self.many(
            LandscapePart::Stone,
            &stones,
            &library.stone,
            &m.stone_placements,
        );
        for patch in &m.grass {
            let mut grass = patch.mesh.build();
            grass.set_morph_targets(sway_targets(&patch.mesh));
            let grass = self.meshes.add(grass);
            let at = Transform::from_translation(patch.centre);
            let g = self.one(
                LandscapePart::Grass,
                grass,
                library.grass_blades.clone(),
                at,
            );
            let calm = MeshMorphWeights::Value {
                weights: vec![0.0; content::SWAY_TARGETS],
            };
            let wind = Wind::default().arriving_at(patch.centre);
            self.commands.entity(g).insert((wind, calm));
        }
    }

    fn sun(&mut self) {
        self.commands.spawn((
            LandscapePart::Sun,
            DirectionalLight {
                illuminance: 9_000.0,
                shadow_maps_enabled: true,
                ..default()
            },
            CascadeShadowConfigBuilder {
                maximum_distance: 60.0,
                first_cascade_far_bound: 10.0,
                ..default()
            }
            .build(),
            Transform::from_translation(sun_direction()).looking_at(Vec3::ZERO, Vec3::Y),
            ChildOf(self.parent),
        ));
    }
}

/// Gives new [`ProceduralSky`] cameras their skybox and environment light.
pub(super) fn add_sky(
    mut commands: Commands,
    added: Query<(Entity, &ProceduralSky), Added<ProceduralSky>>,
    library: Option<Res<LandscapeMaterials>>,
) {
    let Some(library) = library else { return };
    for (entity, sky) in &added {
        commands.entity(entity).insert((
            Skybox {
                image: Some(library.textures.sky.clone()),
                brightness: sky.brightness,
                ..default()
            },
            GeneratedEnvironmentMapLight {
                environment_map: library.textures.sky.clone(),
                intensity: sky.intensity,
                ..default()
            },
        ));
    }
}

/// How far a full gust moves a grass blade's tip, in metres.
pub const GUST_TIP: f32 = 0.12;

/// Sways a mesh with the morph targets of
/// [`content::grass_sway`] (a lean along x, and the quadrature
/// parts of a wave along x and of a slower one along z): the weights follow the two waves, so
/// the tips trace a wandering loop, and each vertex follows them as they roll past its `x`
/// (made for waves of `GUST_SPEED × period` metres). The landscape puts it on its grass.
/// ```
/// use bevy_walkthrough::texturing::Wind;
/// let calm = Wind { strength: 0.0, ..Default::default() };
/// assert_eq!(calm.weights(12.5), [0.0; 5]);
/// let w = Wind::default().weights(0.7);
/// assert!(w.iter().all(|w| w.abs() <= 1.0) && w != Wind::default().weights(1.9));
/// ```
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct Wind {
    /// Fraction of a full gust at the peaks (0 = calm).
    pub strength: f32,
    /// Seconds for one sway along x; the z sway takes 1.6 times as long.
    pub period: f32,
    /// Seconds the waves take to arrive here, so that gusts roll across a field.
    pub delay: f32,
}

impl Default for Wind {
    fn default() -> Self {
        Self {
            strength: 0.6,
            period: 2.8,
            delay: 0.0,
        }
    }
}

impl Wind {
    /// This wind as it arrives at `at` (metres, in the landscape's space): delayed by the
    /// time a gust takes to roll there along x at [`GUST_SPEED`](wind::GUST_SPEED).
    pub fn arriving_at(self, at: Vec3) -> Self {
        Self {
            delay: wind::gust_delay(at.x),
            ..self
        }
    }

    /// The morph weights of [`content::grass_sway`]'s targets at
    /// time `t` seconds ([`wind::sway_weights`]).
    pub fn weights(&self, t: f32) -> [f32; content::SWAY_TARGETS] {
        wind::sway_weights(self.strength, self.period, self.delay, t)
    }
}

/// Sets the morph weights of every [`Wind`] entity from the elapsed time.
pub(super) fn blow_wind(time: Res<Time>, mut swaying: Query<(&Wind, &mut MeshMorphWeights)>) {
    let t = time.elapsed_secs_wrapped();
    for (wind, mut weights) in &mut swaying {
        let now = wind.weights(t);
        match &mut *weights {
            MeshMorphWeights::Value { weights } if weights.len() == now.len() => {
                weights.copy_from_slice(&now);
            }
            other => {
                *other = MeshMorphWeights::Value {
                    weights: now.to_vec(),
                }
            }
        }
    }
}

/// The morph targets of [`content::grass_sway`], target after
/// target as Bevy lays them out.
fn sway_targets(grass: &MeshData) -> Vec<MorphAttributes> {
    let wavelength = wind::GUST_SPEED * Wind::default().period;
    content::grass_sway(grass, GUST_TIP, wavelength)
        .into_iter()
        .flatten()
        .map(|d| MorphAttributes::new(d, Vec3::ZERO, Vec3::ZERO))
        .collect()
}

/// Moves the normal maps of [`Ripples`] entities.
pub(super) fn animate_ripples(
    time: Res<Time>,
    ripples: Query<(&Ripples, &MeshMaterial3d<StandardMaterial>)>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let t = time.elapsed_secs_wrapped();
    for (ripple, material) in &ripples {
        if let Some(mut m) = materials.get_mut(&material.0) {
            let shift = (ripple.velocity * t).fract_gl();
            m.uv_transform = Affine2::from_translation(shift);
        }
    }
}
