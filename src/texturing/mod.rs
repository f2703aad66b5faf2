//! Texture mapping (paper III.C): B-spline lathe surfaces, planar and projective texture
//! coordinates, and the procedural landscape of the paper's Fig. 5 built from them.
//!
//! Pure kernels (std, glam, thiserror; `textures` also `image`), in the paper's order:
//! * [`bspline`]: cubic uniform B-splines (eq. 1–2) with derivatives, curvature, arc length.
//! * [`lathe`]: a contour revolved about y (eq. 3), rows placed by curvature (eq. 4).
//! * [`projection`]: planar projection per patch onto the plane nearest its general direction
//!   (eq. 5), and box mapping.
//! * [`projective_uv`]: the projection matrix H fitted from feature points (eq. 6–9).
//! * [`content`], [`terrain`], [`textures`]: the scene pieces (trees, flowers, vases, pillars,
//!   grass, terrain, pond) as [`MeshData`](crate::mesh::MeshData), and their generated
//!   textures.
//!
//! Bevy adapters:
//! * [`mesh`] holds [`LatheMeshBuilder`] and UV helpers for any `Mesh` ([`with_box_uvs`],
//!   [`with_patch_uvs`], [`set_projective_uvs`]).
//! * [`images`]: generated textures as mipmapped, repeating `Image`s, the sky as a cubemap.
//! * [`landscape`]: the [`Landscape`] component spawns the whole Fig. 5 meadow with
//!   materials; [`ProceduralSky`] gives a camera the sky as skybox and environment light, so
//!   water reflects it; [`Ripples`] scrolls the water's normal map.
//! * [`TexturingPlugin`]: registers them.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_walkthrough::prelude::*;
//!
//! fn setup(mut commands: Commands) {
//!     commands.spawn(Landscape::default()); // terrain, pond, trees, flowers, grass, sun
//!     commands.spawn((
//!         Camera3d::default(),
//!         ProceduralSky::default(),
//!         Transform::from_xyz(-6.0, 3.0, 10.0).looking_at(Vec3::new(3.0, 0.0, -2.0), Vec3::Y),
//!     ));
//! }
//!
//! App::new().add_plugins((DefaultPlugins, TexturingPlugin)).add_systems(Startup, setup).run();
//! ```

pub(crate) mod core;

pub use self::core::{bspline, content, lathe, projection, projective_uv, terrain, textures, wind};

pub mod images;
pub mod landscape;
pub mod mesh;
mod plugin;

pub use images::{LandscapeTextures, sky_cubemap_image, texture_image};
pub use landscape::{
    GUST_TIP, Landscape, LandscapeGround, LandscapeMaterials, LandscapePart, LandscapeSpawned,
    ProceduralSky, Ripples, Wind,
};
pub use mesh::{
    LatheMeshBuilder, TexturingError, set_projective_uvs, with_box_uvs, with_patch_uvs,
};
pub use plugin::{TexturingPlugin, TexturingSettings, TexturingSystems};
pub use wind::GUST_SPEED;
