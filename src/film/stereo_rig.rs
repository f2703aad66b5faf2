//! The live stereo preview: a [`StereoRig`] camera renders through two off-axis eye cameras
//! side by side in its viewport ([`stereo`](super::stereo) is the geometry).

use bevy::camera::{CameraProjection, SubCameraView, Viewport};
use bevy::math::Vec3A;
use bevy::prelude::*;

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

/// An eye's off-axis projection as a Bevy camera projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffAxisProjection {
    /// The pair's geometry (its `aspect` follows the viewport).
    pub stereo: Stereo,
    /// This eye.
    pub eye: Eye,
    /// Far distance for culling.
    pub far: f32,
}

impl CameraProjection for OffAxisProjection {
    fn get_clip_from_view(&self) -> Mat4 {
        self.stereo.projection(self.eye)
    }

    fn get_clip_from_view_for_sub(&self, sub: &SubCameraView) -> Mat4 {
        let (l, r, b, t) = self.stereo.frustum(self.eye);
        let full = sub.full_size.as_vec2();
        let (x0, x1) = (
            sub.offset.x / full.x,
            (sub.offset.x + sub.size.x as f32) / full.x,
        );
        let y_top = sub.offset.y / full.y;
        let y_bottom = (sub.offset.y + sub.size.y as f32) / full.y;
        let sub_frustum = (
            l + (r - l) * x0,
            l + (r - l) * x1,
            t - (t - b) * y_bottom,
            t - (t - b) * y_top,
        );
        Stereo::frustum_projection(sub_frustum, self.stereo.near)
    }

    fn update(&mut self, width: f32, height: f32) {
        if width > 0.0 && height > 0.0 {
            self.stereo.aspect = width / height;
        }
    }

    fn far(&self) -> f32 {
        self.far
    }

    fn get_frustum_corners(&self, z_near: f32, z_far: f32) -> [Vec3A; 8] {
        self.stereo
            .frustum_corners(self.eye, z_near, z_far)
            .map(Vec3A::from)
    }
}

/// Switches rigs by their keys.
pub fn toggle_stereo(keys: Option<Res<ButtonInput<KeyCode>>>, mut rigs: Query<&mut StereoRig>) {
    let Some(keys) = keys else { return };
    for mut rig in &mut rigs {
        if keys.just_pressed(rig.toggle) {
            rig.enabled = !rig.enabled;
        }
    }
}

/// Spawns, places and switches every rig's eye cameras. It writes through commands, and
/// only what changed, so it reads cameras alongside the systems that read them.
pub fn update_stereo_rigs(
    mut commands: Commands,
    rigs: Query<(Entity, &StereoRig, &Camera, &Projection), Without<StereoEye>>,
    eyes: Query<(Entity, &StereoEye, &Camera, &Projection, &Transform), Without<StereoRig>>,
) {
    let mut have = Vec::new();
    for (entity, eye, camera, projection, transform) in &eyes {
        let Ok((_, rig, rig_camera, rig_projection)) = rigs.get(eye.rig) else {
            continue;
        };
        have.push((eye.rig, eye.right));
        let side = if eye.right { Eye::Right } else { Eye::Left };
        let current = match projection {
            Projection::Custom(c) => c.get::<OffAxisProjection>().copied(),
            _ => None,
        };
        let stereo = stereo_of(rig, rig_projection);
        let wanted = OffAxisProjection {
            // The aspect follows the viewport (Bevy updates it).
            stereo: Stereo {
                aspect: current.map_or(stereo.aspect, |c| c.stereo.aspect),
                ..stereo
            },
            eye: side,
            far: far_of(rig_projection),
        };
        let mut e = commands.entity(entity);
        if current != Some(wanted) {
            e.insert(Projection::custom(wanted));
        }
        let offset = stereo.eye_offset(side);
        if transform.translation != offset {
            e.insert(Transform::from_translation(offset));
        }
        let order = rig_camera.order + 1 + isize::from(eye.right);
        let viewport = half_viewport(rig_camera, eye.right);
        let same_viewport = match (&camera.viewport, &viewport) {
            (Some(a), Some(b)) => {
                a.physical_position == b.physical_position && a.physical_size == b.physical_size
            }
            (a, b) => a.is_none() && b.is_none(),
        };
        if camera.is_active != rig.enabled || camera.order != order || !same_viewport {
            e.insert(Camera {
                is_active: rig.enabled,
                order,
                viewport,
                ..camera.clone()
            });
        }
    }
    for (entity, rig, camera, projection) in &rigs {
        if camera.is_active == rig.enabled {
            commands.entity(entity).insert(Camera {
                is_active: !rig.enabled,
                ..camera.clone()
            });
        }
        for right in [false, true] {
            if !have.contains(&(entity, right)) {
                let side = if right { Eye::Right } else { Eye::Left };
                let stereo = stereo_of(rig, projection);
                commands.spawn((
                    Camera3d::default(),
                    Camera {
                        is_active: false,
                        ..default()
                    },
                    Projection::custom(OffAxisProjection {
                        stereo,
                        eye: side,
                        far: far_of(projection),
                    }),
                    Transform::from_translation(stereo.eye_offset(side)),
                    StereoEye { rig: entity, right },
                    Name::new(if right { "right eye" } else { "left eye" }),
                    ChildOf(entity),
                ));
            }
        }
    }
}

/// The pair's geometry from the rig and its camera's perspective projection.
fn stereo_of(rig: &StereoRig, projection: &Projection) -> Stereo {
    let (fov_y, near, aspect) = match projection {
        Projection::Perspective(p) => (p.fov, p.near, p.aspect_ratio),
        _ => {
            let p = PerspectiveProjection::default();
            (p.fov, p.near, p.aspect_ratio)
        }
    };
    Stereo {
        interocular: rig.interocular,
        convergence: rig.convergence.max(near * 2.0),
        fov_y,
        aspect: aspect / 2.0,
        near,
    }
}

fn far_of(projection: &Projection) -> f32 {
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
