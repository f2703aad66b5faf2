//! The viewer's camera as the traversal sees it: an ECEF pose in f64, a vertical field of
//! view and a viewport in pixels, with Cesium's frustum planes (`PerspectiveFrustum`, near
//! 0.1 m, far 1e10 m) and screen-space-error denominator `2 · tan(fovy / 2)`.

use glam::DVec3;

use super::ellipsoid::{self, Cartographic};
use super::volume::Plane;

/// A perspective camera in ECEF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewCamera {
    /// Position, ECEF metres.
    pub position: DVec3,
    /// Unit view direction.
    pub direction: DVec3,
    /// Unit up, orthogonal to `direction`.
    pub up: DVec3,
    /// Vertical field of view, radians.
    pub fovy: f64,
    /// Viewport width and height in pixels.
    pub viewport: [f64; 2],
    /// Device pixels per CSS pixel (Cesium divides the SSE by it); 1 on a desktop window.
    pub pixel_ratio: f64,
    /// Near plane distance.
    pub near: f64,
    /// Far plane distance.
    pub far: f64,
}

impl ViewCamera {
    /// A camera at `position` looking along `direction` with `up` (both made unit and
    /// orthogonal), `fovy` radians, a `width × height` viewport.
    ///
    /// ```
    /// use bevy_walkthrough::tiles::stream::ViewCamera;
    /// use glam::DVec3;
    /// let c = ViewCamera::new(DVec3::new(0.0, 0.0, 10.0), -DVec3::Z, DVec3::Y, 60f64.to_radians(), [800.0, 600.0]);
    /// let planes = c.planes();
    /// assert!(planes.iter().all(|p| p.distance(DVec3::ZERO) > 0.0)); // the origin is in view
    /// assert!(planes.iter().any(|p| p.distance(DVec3::new(100.0, 0.0, 0.0)) < 0.0));
    /// ```
    pub fn new(
        position: DVec3,
        direction: DVec3,
        up: DVec3,
        fovy: f64,
        viewport: [f64; 2],
    ) -> Self {
        let direction = direction.normalize();
        let right = direction.cross(up).normalize();
        let up = right.cross(direction).normalize();
        Self {
            position,
            direction,
            up,
            fovy,
            viewport,
            pixel_ratio: 1.0,
            near: 0.1,
            far: 1e10,
        }
    }

    /// `direction × up`.
    pub fn right(&self) -> DVec3 {
        self.direction.cross(self.up)
    }

    /// Cesium's `sseDenominator`: `2 · tan(fovy / 2)`.
    pub fn sse_denominator(&self) -> f64 {
        2.0 * (self.fovy * 0.5).tan()
    }

    /// The screen-space error, in pixels, of `geometric_error` metres at `distance`.
    pub fn screen_space_error(&self, geometric_error: f64, distance: f64) -> f64 {
        if geometric_error == 0.0 {
            return 0.0;
        }
        geometric_error * self.viewport[1]
            / (distance.max(1e-7) * self.sse_denominator())
            / self.pixel_ratio
    }

    /// The geodetic position (for region distances); the origin's when at the centre.
    pub fn cartographic(&self) -> Cartographic {
        ellipsoid::to_cartographic(self.position).unwrap_or_default()
    }

    /// The six culling planes, inside positive: left, right, bottom, top, near, far.
    pub fn planes(&self) -> [Plane; 6] {
        let (p, d, u) = (self.position, self.direction, self.up);
        let r = self.right();
        let aspect = self.viewport[0] / self.viewport[1];
        let t = self.near * (self.fovy * 0.5).tan();
        let (right_edge, top) = (aspect * t, t);
        let near_center = p + d * self.near;
        let far_center = p + d * self.far;
        let edge = |offset: DVec3| (near_center + offset - p).normalize();
        let through = |n: DVec3| Plane {
            normal: n,
            d: -n.dot(p),
        };
        [
            through(edge(r * -right_edge).cross(u).normalize()),
            through(u.cross(edge(r * right_edge)).normalize()),
            through(r.cross(edge(u * -top)).normalize()),
            through(edge(u * top).cross(r).normalize()),
            Plane {
                normal: d,
                d: -d.dot(near_center),
            },
            Plane {
                normal: -d,
                d: d.dot(far_center),
            },
        ]
    }
}

impl ViewCamera {
    /// The camera of a `cesium-view --selected` report (its `camera` object: the pose the
    /// last frame used), so a run here sees exactly what CesiumJS saw.
    pub fn from_cesium_report(camera: &serde_json::Value) -> Option<Self> {
        let v3 = |k: &str| {
            let a = camera.get(k)?.as_array()?;
            Some(DVec3::new(
                a.first()?.as_f64()?,
                a.get(1)?.as_f64()?,
                a.get(2)?.as_f64()?,
            ))
        };
        let viewport = camera.get("viewport")?.as_array()?;
        Some(Self {
            position: v3("position_ecef")?,
            direction: v3("direction")?,
            up: v3("up")?,
            fovy: camera.get("fovy_rad")?.as_f64()?,
            viewport: [viewport.first()?.as_f64()?, viewport.get(1)?.as_f64()?],
            pixel_ratio: camera
                .get("pixel_ratio")
                .and_then(|p| p.as_f64())
                .unwrap_or(1.0),
            near: camera.get("near").and_then(|p| p.as_f64()).unwrap_or(0.1),
            far: camera.get("far").and_then(|p| p.as_f64()).unwrap_or(1e10),
        })
    }
}
