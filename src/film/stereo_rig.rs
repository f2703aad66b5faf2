//! The live stereo preview: a [`StereoRig`] camera renders through two off-axis eye cameras
//! side by side in its viewport ([`stereo`](super::stereo) is the geometry). Each eye is a
//! plain perspective sheared by Bevy's `SubCameraView`, so everything Bevy does for a
//! perspective camera (clustering, cascades, culling) applies unchanged.

use bevy::camera::{SubCameraView, Viewport};
use bevy::prelude::*;

use super::movie::MovieRun;
use super::stereo::{Eye, Stereo};

/// Stereo 3D for this camera: two parallel eyes `interocular` apart whose off-axis frusta
/// meet on the plane at `convergence`, shown side by side (each eye in half the camera's
/// viewport, unsqueezed) while `enabled`; `toggle` switches it.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct StereoRig {
    /// Distance between the eyes (scene units; 0.065 for a person in metres).
    pub interocular: f32,
    /// Distance to the zero-disparity plane.
    pub convergence: f32,
    /// Show the two eyes instead of this camera.
    pub enabled: bool,
    /// The key that switches `enabled`.
    pub toggle: KeyCode,
}

impl Default for StereoRig {
    fn default() -> Self {
        Self {
            interocular: 0.065,
            convergence: 5.0,
            enabled: false,
            toggle: KeyCode::F3,
        }
    }
}

/// One eye camera of a [`StereoRig`] (a child of the rig's camera).
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct StereoEye {
    /// The rig camera.
    pub rig: Entity,
    /// Which eye: 0 left, 1 right.
    pub right: bool,
}

/// An eye of a stereo pair as a Bevy camera: a plain perspective with the camera's field of
/// view, sheared off-axis by a `SubCameraView` of a wider symmetric view
/// ([`Stereo::sub_view`]), `interocular / 2` to the side. Eye images are `size` pixels.
pub(crate) fn eye_camera(
    stereo: Stereo,
    side: Eye,
    size: UVec2,
    far: f32,
) -> (SubCameraView, PerspectiveProjection, Transform) {
    let (full_size, offset, sub) = stereo.sub_view(side, size.x, size.y);
    (
        SubCameraView {
            full_size,
            offset,
            size: sub,
        },
        PerspectiveProjection {
            fov: stereo.fov_y,
            near: stereo.near,
            far,
            aspect_ratio: stereo.aspect,
            ..default()
        },
        Transform::from_translation(stereo.eye_offset(side)),
    )
}

/// Switches rigs by their keys.
pub(crate) fn toggle_stereo(
    keys: Option<Res<ButtonInput<KeyCode>>>,
    mut rigs: Query<&mut StereoRig>,
) {
    let Some(keys) = keys else { return };
    for mut rig in &mut rigs {
        if keys.just_pressed(rig.toggle) {
            rig.enabled = !rig.enabled;
        }
    }
}

/// A rig camera as [`update_stereo_rigs`] reads it.
type Rig = (
    Entity,
    &'static StereoRig,
    &'static Camera,
    &'static Projection,
);

/// Spawns, places and switches every rig's eye cameras. It writes through commands, and
/// only what changed, so it reads cameras alongside the systems that read them.
pub(crate) fn update_stereo_rigs(
    mut commands: Commands,
    rigs: Query<Rig, (Without<StereoEye>, Without<MovieRun>)>,
    eyes: Query<(Entity, &StereoEye, &Camera, &Projection, &Transform), Without<StereoRig>>,
) {
    let mut have = Vec::new();
    for (entity, eye, camera, projection, transform) in &eyes {
        let Ok((_, rig, rig_camera, rig_projection)) = rigs.get(eye.rig) else {
            continue;
        };
        have.push((eye.rig, eye.right));
        let side = if eye.right { Eye::Right } else { Eye::Left };
        let viewport = half_viewport(rig_camera, eye.right);
        let size = viewport.as_ref().map_or(UVec2::ONE, |v| v.physical_size);
        let stereo = stereo_of((rig.interocular, rig.convergence), rig_projection, size);
        let (sub, want, place) = eye_camera(stereo, side, size, far_of(rig_projection));
        let mut e = commands.entity(entity);
        // Bevy keeps the aspect ratio in step with the viewport; the rest is the rig's.
        let same = matches!(projection, Projection::Perspective(p)
            if (p.fov, p.near, p.far) == (want.fov, want.near, want.far));
        if !same {
            e.insert(Projection::Perspective(want));
        }
        if *transform != place {
            e.insert(place);
        }
        let order = rig_camera.order + 1 + isize::from(eye.right);
        let same_viewport = match (&camera.viewport, &viewport) {
            (Some(a), Some(b)) => {
                a.physical_position == b.physical_position && a.physical_size == b.physical_size
            }
            (a, b) => a.is_none() && b.is_none(),
        };
        if camera.is_active != rig.enabled
            || camera.order != order
            || !same_viewport
            || camera.sub_camera_view != Some(sub)
        {
            e.insert(Camera {
                is_active: rig.enabled,
                order,
                viewport,
                sub_camera_view: Some(sub),
                ..camera.clone()
            });
        }
    }
    for (entity, rig, camera, _) in &rigs {
        if camera.is_active == rig.enabled {
            commands.entity(entity).insert(Camera {
                is_active: !rig.enabled,
                ..camera.clone()
            });
        }
        for right in [false, true] {
            if !have.contains(&(entity, right)) {
                // Placed and shaped on the next run, once it exists.
                let eye = commands
                    .spawn((
                        Camera3d::default(),
                        Camera {
                            is_active: false,
                            ..default()
                        },
                        StereoEye { rig: entity, right },
                        Name::new(if right { "right eye" } else { "left eye" }),
                        ChildOf(entity),
                    ))
                    .id();
                copy_look(&mut commands, entity, eye);
            }
        }
    }
}

/// Gives camera `to` what makes camera `from`'s picture: sky and environment light, fog,
/// HDR, exposure, tonemapping, colour grading, bloom and anti-aliasing (not what moves or
/// drives it), so the eyes of a stereo pair see what the camera would.
pub(crate) fn copy_look(commands: &mut Commands, from: Entity, to: Entity) {
    use bevy::camera::{Exposure, Hdr};
    use bevy::core_pipeline::tonemapping::{DebandDither, Tonemapping};
    use bevy::light::{EnvironmentMapLight, GeneratedEnvironmentMapLight, Skybox};
    use bevy::pbr::DistanceFog;
    use bevy::post_process::bloom::Bloom;
    use bevy::render::view::{ColorGrading, Msaa};
    commands.entity(from).clone_with_opt_in(to, |b| {
        b.allow::<(
            Hdr,
            Exposure,
            Tonemapping,
            DebandDither,
            ColorGrading,
            Msaa,
            Bloom,
        )>()
        .allow::<(
            Skybox,
            EnvironmentMapLight,
            GeneratedEnvironmentMapLight,
            DistanceFog,
        )>()
        .allow::<crate::texturing::ProceduralSky>();
    });
}

/// The pair's geometry for eyes `interocular` apart converging at `convergence`, with the
/// camera's perspective projection, for eye images of `size` pixels.
pub(crate) fn stereo_of(
    (interocular, convergence): (f32, f32),
    projection: &Projection,
    size: UVec2,
) -> Stereo {
    let (fov_y, near) = match projection {
        Projection::Perspective(p) => (p.fov, p.near),
        _ => {
            let p = PerspectiveProjection::default();
            (p.fov, p.near)
        }
    };
    Stereo {
        interocular,
        convergence: convergence.max(near * 2.0),
        fov_y,
        aspect: size.x.max(1) as f32 / size.y.max(1) as f32,
        near,
    }
}

pub(crate) fn far_of(projection: &Projection) -> f32 {
    match projection {
        Projection::Perspective(p) => p.far,
        _ => PerspectiveProjection::default().far,
    }
}

/// The left or right half of the rig camera's viewport (or of its whole target).
fn half_viewport(rig: &Camera, right: bool) -> Option<Viewport> {
    let (position, size) = match &rig.viewport {
        Some(v) => (v.physical_position, v.physical_size),
        None => (UVec2::ZERO, rig.physical_target_size()?),
    };
    let half = UVec2::new((size.x / 2).max(1), size.y.max(1));
    Some(Viewport {
        physical_position: position + UVec2::new(if right { half.x } else { 0 }, 0),
        physical_size: half,
        ..default()
    })
}
