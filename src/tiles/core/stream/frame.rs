//! Big coordinates: tiles live in ECEF (metres from the Earth's centre, f64); the render
//! frame is a y-up east-north-up frame whose rotation is fixed at the tileset and whose
//! origin floats near the camera, so every f32 the GPU sees is small and an Earth-placed
//! tileset shows no jitter.

use glam::{DMat3, DMat4, DVec3, Mat4, Vec3};

use super::ellipsoid;
use crate::gis::core::crs::Y_UP_FROM_ENU;

/// The y-up render frame: `render = rotation · (ecef − origin)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderFrame {
    /// The floating origin, ECEF.
    pub origin: DVec3,
    /// ECEF → render rotation (fixed; only the origin moves).
    pub rotation: DMat3,
}

/// 3D Tiles' glTF y-up → z-up turn (+90° about x).
pub const Y_UP_TO_Z_UP: DMat4 = DMat4::from_cols_array(&[
    1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
]);

impl RenderFrame {
    /// The frame at `anchor` (ECEF): east → +x, up → +y, north → −z. Near the Earth's centre
    /// (a tileset modelled without a georeference) ECEF is taken as the local z-up frame.
    ///
    /// ```
    /// use bevy_walkthrough::tiles::stream::frame::RenderFrame;
    /// use bevy_walkthrough::tiles::stream::ellipsoid::{from_cartographic, Cartographic};
    /// let p = from_cartographic(Cartographic::new(0.2, 0.7, 0.0));
    /// let f = RenderFrame::at(p);
    /// let above = from_cartographic(Cartographic::new(0.2, 0.7, 10.0));
    /// assert!((f.to_render(above) - glam::DVec3::new(0.0, 10.0, 0.0)).length() < 1e-6);
    /// ```
    pub fn at(anchor: DVec3) -> Self {
        let enu = if anchor.length() < 1e5 {
            DMat3::IDENTITY
        } else {
            let on_surface = ellipsoid::scale_to_surface(anchor).unwrap_or(anchor);
            ellipsoid::east_north_up(on_surface)
        };
        Self {
            origin: anchor,
            rotation: Y_UP_FROM_ENU * enu.transpose(),
        }
    }

    /// A point from ECEF to the render frame.
    pub fn to_render(&self, ecef: DVec3) -> DVec3 {
        self.rotation * (ecef - self.origin)
    }

    /// A point from the render frame to ECEF.
    pub fn to_ecef(&self, render: DVec3) -> DVec3 {
        self.origin + self.rotation.transpose() * render
    }

    /// A direction from the render frame to ECEF.
    pub fn direction_to_ecef(&self, render: DVec3) -> DVec3 {
        self.rotation.transpose() * render
    }

    /// The f32 render matrix of a model placed by the ECEF transform `model`: the
    /// translation is taken relative to the origin in f64 before it becomes f32.
    pub fn render_matrix(&self, model: DMat4) -> Mat4 {
        let r = DMat4::from_mat3(self.rotation);
        let mut m = r * model;
        m.w_axis -= (self.rotation * self.origin).extend(0.0);
        m.as_mat4()
    }

    /// Moves the origin to the render-frame point `to`; returns the shift every render
    /// position must take (subtract it).
    pub fn recenter(&mut self, to: Vec3) -> Vec3 {
        self.origin = self.to_ecef(to.as_dvec3());
        to
    }
}
