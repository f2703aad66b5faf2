//! Stereoscopic 3D (paper: "the essence of 3D animation is a sense of stereo vision"):
//! two parallel cameras with off-axis (asymmetric) frusta, never toe-in.
//!
//! The eyes sit `interocular` apart along the camera's +X and look the same way; each
//! frustum is sheared so that both share one window on the plane at the `convergence`
//! distance. A point on that plane lands on the same pixel in both images (zero disparity),
//! a nearer one has crossed disparity (the right eye's image point left of the left eye's)
//! and a farther one uncrossed. On the shared window a point at depth `Z` is displaced by
//! `e · (1 − C / Z)` between the eyes ([`Stereo::disparity`]), which has no vertical part and
//! no keystone, unlike toed-in cameras.

use glam::{Mat4, UVec2, Vec2, Vec3};

/// Which eye.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Eye {
    /// The left eye (−X of the rig).
    Left,
    /// The right eye (+X).
    Right,
}

impl Eye {
    fn sign(self) -> f32 {
        match self {
            Eye::Left => -1.0,
            Eye::Right => 1.0,
        }
    }
}

/// A stereo camera pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stereo {
    /// Distance between the eyes (scene units; 0.065 m for people).
    pub interocular: f32,
    /// Distance to the plane of zero disparity (the screen plane), > near.
    pub convergence: f32,
    /// Vertical field of view of each eye, radians.
    pub fov_y: f32,
    /// Width / height of each eye's image.
    pub aspect: f32,
    /// Near plane distance.
    pub near: f32,
}

impl Stereo {
    /// The eye's position in the rig's space (along ±X).
    pub fn eye_offset(&self, eye: Eye) -> Vec3 {
        Vec3::X * (eye.sign() * self.interocular / 2.0)
    }

    /// Half the width of the shared window on the convergence plane.
    fn half_window(&self) -> f32 {
        self.convergence * (self.fov_y / 2.0).tan() * self.aspect
    }

    /// The eye's frustum on its near plane: `(left, right, bottom, top)`.
    pub fn frustum(&self, eye: Eye) -> (f32, f32, f32, f32) {
        let scale = self.near / self.convergence;
        let shift = -self.eye_offset(eye).x;
        let w = self.half_window();
        let t = self.near * (self.fov_y / 2.0).tan();
        ((-w + shift) * scale, (w + shift) * scale, -t, t)
    }

    /// The eye's projection: right-handed, infinite far plane, reversed depth (as Bevy's
    /// perspective projection), sheared off-axis.
    ///
    /// ```
    /// use bevy_walkthrough::film::stereo::{Eye, Stereo};
    /// use glam::{Mat4, UVec2, Vec2, Vec3};
    /// let s = Stereo { interocular: 0.065, convergence: 3.0, fov_y: 0.8, aspect: 1.5, near: 0.1 };
    /// // A point on the convergence plane straight ahead lands mid-screen in both eyes.
    /// for eye in [Eye::Left, Eye::Right] {
    ///     let view = Mat4::from_translation(-s.eye_offset(eye));
    ///     let p = s.projection(eye).project_point3(view.transform_point3(Vec3::new(0.0, 0.0, -3.0)));
    ///     assert!(p.x.abs() < 1e-5 && p.y.abs() < 1e-5);
    /// }
    /// ```
    pub fn projection(&self, eye: Eye) -> Mat4 {
        Self::frustum_projection(self.frustum(eye), self.near)
    }

    /// The projection of the near-plane frustum `(left, right, bottom, top)` at `near`
    /// (right-handed, infinite far plane, reversed depth).
    pub fn frustum_projection((l, r, b, t): (f32, f32, f32, f32), near: f32) -> Mat4 {
        let n = near;
        Mat4::from_cols(
            [2.0 * n / (r - l), 0.0, 0.0, 0.0].into(),
            [0.0, 2.0 * n / (t - b), 0.0, 0.0].into(),
            [(r + l) / (r - l), (t + b) / (t - b), 0.0, -1.0].into(),
            [0.0, 0.0, n, 0.0].into(),
        )
    }

    /// The corners of the eye's frustum between view-space depths `z_near` and `z_far` (as
    /// Bevy's `CameraProjection::get_frustum_corners`: bottom right, top right, top left,
    /// bottom left on the near plane, then on the far one).
    pub fn frustum_corners(&self, eye: Eye, z_near: f32, z_far: f32) -> [Vec3; 8] {
        let (l, r, b, t) = self.frustum(eye);
        let at = |z: f32| {
            let k = z.abs() / self.near;
            [
                Vec3::new(r * k, b * k, z),
                Vec3::new(r * k, t * k, z),
                Vec3::new(l * k, t * k, z),
                Vec3::new(l * k, b * k, z),
            ]
        };
        let (a, f) = (at(z_near), at(z_far));
        [a[0], a[1], a[2], a[3], f[0], f[1], f[2], f[3]]
    }

    /// The eye's frustum as a sub-view of a wider symmetric one, for renderers that shear
    /// a plain perspective that way (Bevy's `SubCameraView`): the eye's image is `size`
    /// pixels at `offset` in a symmetric view of `full` pixels with the same vertical field
    /// of view, for an eye image `width × height` (sizes scaled by 16 so that rounding the
    /// full width moves the frustum by under 1/32 pixel).
    ///
    /// ```
    /// use bevy_walkthrough::film::stereo::{Eye, Stereo};
    /// let s = Stereo { interocular: 0.065, convergence: 3.0, fov_y: 0.8, aspect: 16.0 / 9.0, near: 0.1 };
    /// let (full, offset, size) = s.sub_view(Eye::Left, 1280, 720);
    /// assert_eq!((size.x, size.y, full.y), (1280 * 16, 720 * 16, 720 * 16));
    /// // The left eye's window is shifted right: it is the right part of the wider view.
    /// assert!(full.x > size.x && (offset.x - (full.x - size.x) as f32).abs() <= 0.5);
    /// let (_, right, _) = s.sub_view(Eye::Right, 1280, 720);
    /// assert_eq!(right.x, 0.0);
    /// ```
    pub fn sub_view(&self, eye: Eye, width: u32, height: u32) -> (UVec2, Vec2, UVec2) {
        const SCALE: u32 = 16;
        let w = self.half_window();
        let shift = -self.eye_offset(eye).x;
        let size = UVec2::new(width.max(1) * SCALE, height.max(1) * SCALE);
        let full_x = (size.x as f32 * (1.0 + shift.abs() / w)).round() as u32;
        let offset_x = size.x as f32 * (shift + shift.abs()) / (2.0 * w);
        (
            UVec2::new(full_x.max(size.x), size.y),
            Vec2::new(offset_x, 0.0),
            size,
        )
    }

    /// Horizontal disparity (right eye minus left eye) of a point at depth `depth`, in
    /// pixels of an image `width_px` wide: `e · (1 − C / Z)` on the window, scaled to pixels.
    /// Negative: crossed (nearer than the convergence plane); positive: uncrossed.
    pub fn disparity(&self, depth: f32, width_px: f32) -> f32 {
        let on_window = self.interocular * (1.0 - self.convergence / depth);
        on_window / (2.0 * self.half_window()) * width_px
    }
}
