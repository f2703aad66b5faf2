//! Flowers: a stem, a ring of petals and a centre, coloured per vertex.

use core::f32::consts::TAU;

use glam::{Affine3A, Quat, Vec3, Vec4};

use super::ContentError;
use super::revolve::{POLE_TO_POLE, positive, revolve};
use crate::mesh::core::MeshData;

/// Parameters of [`flower`].
/// ```
/// use bevy_walkthrough::texturing::content::{flower, FlowerParams};
/// use glam::Vec4;
/// let blue = FlowerParams { petal_color: Vec4::new(0.2, 0.3, 0.9, 1.0), ..Default::default() };
/// assert!(flower(&blue).unwrap().colors.contains(&blue.petal_color));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowerParams {
    /// Stem height, metres.
    pub height: f32,
    /// Number of petals (3..=16).
    pub petals: u32,
    /// Linear RGBA colour of the petals.
    pub petal_color: Vec4,
}

impl Default for FlowerParams {
    fn default() -> Self {
        Self {
            height: 0.35,
            petals: 6,
            petal_color: Vec4::new(0.9, 0.2, 0.35, 1.0),
        }
    }
}

/// A flower (stem, petals, centre) with vertex colours; base at the origin.
/// ```
/// use bevy_walkthrough::texturing::content::{flower, FlowerParams};
/// let f = flower(&FlowerParams::default()).unwrap();
/// assert_eq!(f.colors.len(), f.vertex_count());
/// ```
pub fn flower(params: &FlowerParams) -> Result<MeshData, ContentError> {
    let h = positive(params.height, "flower height must be positive")?;
    if !(3..=16).contains(&params.petals) {
        return Err(ContentError::Setting("a flower needs 3..=16 petals"));
    }
    let green = Vec4::new(0.15, 0.45, 0.1, 1.0);
    let mut out = revolve(
        &[(0.004, 0.0), (0.0035, 0.5 * h), (0.003, h)],
        None,
        6,
        0.0005,
        false,
    )?;
    out.set_color(green);
    let ball = [(0.0, -1.0), (0.7, -0.7), (1.0, 0.0), (0.7, 0.7), (0.0, 1.0)];
    let unit = revolve(&ball, POLE_TO_POLE, 10, 0.02, false)?;
    let mut centre = unit.clone();
    centre.transform(Affine3A::from_scale_rotation_translation(
        Vec3::new(0.018, 0.01, 0.018),
        Quat::IDENTITY,
        Vec3::Y * h,
    ));
    centre.set_color(Vec4::new(0.95, 0.8, 0.1, 1.0));
    out.append(&centre);
    for k in 0..params.petals {
        let mut petal = unit.clone();
        let spin = Quat::from_rotation_y(k as f32 * TAU / params.petals as f32);
        let tilt = Quat::from_rotation_x(-0.35);
        let place = Affine3A::from_rotation_translation(spin * tilt, Vec3::Y * h)
            * Affine3A::from_scale_rotation_translation(
                Vec3::new(0.012, 0.003, 0.03),
                Quat::IDENTITY,
                Vec3::Z * 0.035,
            );
        petal.transform(place);
        petal.set_color(params.petal_color);
        out.append(&petal);
    }
    Ok(out)
}
