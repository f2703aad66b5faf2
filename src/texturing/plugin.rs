//! [`TexturingPlugin`]: spawns [`Landscape`]s, gives [`ProceduralSky`] cameras the sky and
//! animates [`Ripples`] and [`Wind`].

use bevy::prelude::*;

use super::landscape::{
    self, Landscape, LandscapeGround, LandscapeMaterials, LandscapePart, ProceduralSky, Ripples,
    Wind,
};

// The kernel's heightfield (held by `LandscapeGround`), reflected as an opaque value (core/
// stays free of Bevy).
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::texturing::terrain)
    crate::texturing::terrain::Terrain(Debug, Clone, PartialEq)
);

/// The paper's III.C texture mapping in a Bevy app: the procedural landscape of Fig. 5, its
/// sky and water. The mesh and UV helpers ([`LatheMeshBuilder`](super::LatheMeshBuilder),
/// [`with_box_uvs`](super::with_box_uvs), …) need no plugin.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// App::new()
///     .add_plugins((DefaultPlugins, TexturingPlugin))
///     .add_systems(Startup, |mut commands: Commands| {
///         commands.spawn(Landscape::default());
///         commands.spawn((Camera3d::default(), ProceduralSky::default(),
///             Transform::from_xyz(-6.0, 3.0, 10.0).looking_at(Vec3::ZERO, Vec3::Y)));
///     })
///     .run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct TexturingPlugin;

/// Sizes and seed of the generated textures, read when the first landscape or sky appears.
/// ```
/// use bevy_walkthrough::texturing::TexturingSettings;
/// let small = TexturingSettings { texture_size: 128, ..Default::default() };
/// assert_eq!(small.sky_size, 256);
/// ```
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct TexturingSettings {
    /// Side of the colour and normal textures (a power of two in 8..=2048).
    pub texture_size: u32,
    /// Side of each sky face (a power of two in 8..=2048).
    pub sky_size: u32,
    /// Texture noise seed.
    pub seed: u32,
}

impl Default for TexturingSettings {
    fn default() -> Self {
        Self {
            texture_size: 512,
            sky_size: 256,
            seed: 1,
        }
    }
}

/// System sets of [`TexturingPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TexturingSystems {
    /// Makes the materials, spawns new landscapes, gives new sky cameras their sky
    /// ([`Update`]).
    Spawn,
    /// Scrolls the water's normal maps and sways the grass ([`Update`]).
    Animate,
}

impl Plugin for TexturingPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<TexturingSettings>()
            .register_type::<TexturingSettings>()
            .register_type::<Landscape>()
            .register_type::<LandscapePart>()
            .register_type::<ProceduralSky>()
            .register_type::<Ripples>()
            .register_type::<Wind>()
            .register_type::<LandscapeMaterials>()
            .register_type::<LandscapeGround>()
            .configure_sets(
                Update,
                TexturingSystems::Spawn.before(TexturingSystems::Animate),
            )
            .add_systems(
                Update,
                (
                    landscape::prepare_materials,
                    (landscape::spawn_landscapes, landscape::add_sky),
                )
                    .chain()
                    .in_set(TexturingSystems::Spawn),
            )
            .add_systems(
                Update,
                (landscape::animate_ripples, landscape::blow_wind)
                    .in_set(TexturingSystems::Animate),
            );
    }
}
