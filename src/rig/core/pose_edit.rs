//! Mouse pose editing after paper III.E, eq. (10) (pure math; picking lives in the adapter).
//!
//! # The paper's mapping
//! The user window is `O × G` pixels. Dragging the character changes the pointer by `Δf`
//! (horizontal) and `Δg` (vertical); three Euler angles `⟨α, β, γ⟩`, one per direction
//! `d, f, g`, follow from influence factors `a, b, c`:
//!
//! ```text
//! sin α = a·F·Δf / [O·(1−a)·Δg / G]      (likewise β with b, γ with c)
//! ```
//!
//! [`Eq10Form::Ratio`] implements this as written, with normalised drags `x = Δf/O`,
//! `y = Δg/G`: `sin θ_k = F_k·a_k·x / ((1−a_k)·y)`. The paper never defines `F`; here it is a
//! per-angle signed gain `F_k` (its sign picks the rotation direction, 0 switches an angle
//! off). Degenerate cases, handled in this order: a zero numerator (`a_k = 0`, `Δf = 0` or
//! `F_k = 0`) gives `θ = 0`, even when the denominator is also zero; a zero denominator
//! (`Δg = 0` or `a_k = 1`) gives `θ = ±90°` with the numerator's sign (the limit of the ratio);
//! `|sin θ| > 1` is clamped to `±1` (`θ = ±90°`). A window side `≤ 0` counts as no drag.
//!
//! As written, the ratio depends only on the drag's *direction*: a one-pixel drag can turn a
//! joint by 90°, and a purely horizontal drag always does. That does not make a usable editor,
//! so [`Eq10Form::Weighted`] (the default) reads the two bracketed terms as the drag's two
//! normalised components weighted by the influence factor and its complement:
//! `sin θ_k = F_k·(a_k·x + (1−a_k)·y)`. Each factor still says how much of the angle comes
//! from the horizontal (`a_k`) versus the vertical (`1 − a_k`) drag, a drag across the whole
//! window gives `|sin θ| = |F_k|`, and the magnitude matters. `|sin θ| > 1` is clamped the same way.
//!
//! # How a, b, c are chosen
//! The angles turn about the camera's axes: `α` about `d` (the view axis, pointing at the
//! viewer: camera local +Z), `β` about `f` (screen right, +X), `γ` about `g` (screen up, +Y),
//! composed as `R = R_d(α)·R_f(β)·R_g(γ)` and applied in world space on top of the joint's
//! rotation at the press (pose `t0` → `t1`). Pointer deltas are in pixels with `Δg` positive
//! *downwards* (as Bevy's `Pointer<Drag>::delta`). Presets:
//! * [`Eq10::trackball`]: `b = 0` (pitch from vertical drag only), `c = 1` (yaw from horizontal
//!   drag only), gains `F = (0, 1, 1)`: the grabbed side of the limb follows the pointer, a
//!   drag of the whole window width turns by 90°. `a = 0.5` is unused while `F_α = 0`.
//! * [`Eq10::roll`]: `a = 1`, `F_α = −1`: a horizontal drag turns the joint about the view
//!   axis, clockwise for a drag to the right.
//!
//! # Also here
//! Euler angles in six intrinsic orders both ways ([`EulerOrder`], from `euler.rs`), joint
//! limits that clamp
//! ([`JointLimit`]), undo/redo ([`EditHistory`]), and saving a pose as a key of a clip
//! ([`save_key`], [`save_key_bvh`]).

use glam::{Quat, Vec2, Vec3};

use super::bvh::convert::BvhRig;
use super::bvh::error::BvhError;
use super::bvh::model::Bvh;
pub use super::euler::EulerOrder;
use super::skeleton::{Pose, PoseClip, Skeleton, SkeletonError};

/// Which reading of eq. (10) to use (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Eq10Form {
    /// `sin θ = F·a·x / ((1−a)·y)`, the paper as written: depends on drag direction only.
    Ratio,
    /// `sin θ = F·(a·x + (1−a)·y)`: weighted normalised drag components.
    #[default]
    Weighted,
}

/// Parameters of the eq. (10) mapping from a drag to Euler angles `⟨α, β, γ⟩`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eq10 {
    /// Window size `(O, G)` in pixels.
    pub window: Vec2,
    /// Influence factors `(a, b, c)` for `(α, β, γ)`, each in `[0, 1]`.
    pub influence: Vec3,
    /// Gains `(F_α, F_β, F_γ)`; the sign picks the direction, 0 disables the angle.
    pub gain: Vec3,
    /// Ratio (literal) or weighted reading.
    pub form: Eq10Form,
}

impl Eq10 {
    /// Pitch from vertical drags, yaw from horizontal drags (`b = 0`, `c = 1`, no roll).
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::Eq10;
    /// use glam::Vec2;
    /// let eq = Eq10::trackball(Vec2::new(800.0, 600.0));
    /// let angles = eq.angles(Vec2::new(400.0, 0.0));
    /// assert_eq!(angles.x, 0.0);
    /// assert_eq!(angles.y, 0.0);
    /// assert!((angles.z - 0.5f32.asin()).abs() < 1e-6);
    /// ```
    pub fn trackball(window: Vec2) -> Self {
        Self {
            window,
            influence: Vec3::new(0.5, 0.0, 1.0),
            gain: Vec3::new(0.0, 1.0, 1.0),
            form: Eq10Form::Weighted,
        }
    }

    /// Roll about the view axis from horizontal drags (`a = 1`, `F_α = −1`).
    pub fn roll(window: Vec2) -> Self {
        Self {
            window,
            influence: Vec3::new(1.0, 0.0, 1.0),
            gain: Vec3::new(-1.0, 0.0, 0.0),
            form: Eq10Form::Weighted,
        }
    }

    /// The drag normalised by the window: `(Δf/O, Δg/G)`; a non-positive side gives 0.
    pub fn normalized(&self, drag: Vec2) -> Vec2 {
        let n = |d: f32, size: f32| {
            if size > 0.0 && size.is_finite() && d.is_finite() {
                d / size
            } else {
                0.0
            }
        };
        Vec2::new(n(drag.x, self.window.x), n(drag.y, self.window.y))
    }

    /// The three right-hand sides of eq. (10) before clamping (may be infinite in `Ratio`
    /// form; `0/0` is reported as 0).
    pub fn sines(&self, drag: Vec2) -> Vec3 {
        let Vec2 { x, y } = self.normalized(drag);
        let one = |a: f32, f: f32| match self.form {
            Eq10Form::Weighted => f * (a * x + (1.0 - a) * y),
            Eq10Form::Ratio => {
                let (num, den) = (f * a * x, (1.0 - a) * y);
                if num == 0.0 {
                    0.0
                } else if den == 0.0 {
                    f32::INFINITY.copysign(num)
                } else {
                    num / den
                }
            }
        };
        let (a, f) = (self.influence, self.gain);
        Vec3::new(one(a.x, f.x), one(a.y, f.y), one(a.z, f.z))
    }

    /// `⟨α, β, γ⟩` in radians: `asin` of [`Eq10::sines`] clamped to `[−1, 1]`.
    pub fn angles(&self, drag: Vec2) -> Vec3 {
        self.sines(drag).map(|s| s.clamp(-1.0, 1.0).asin())
    }

    /// A drag that gives `angles`, from the unclamped angles with non-zero gain.
    /// `Weighted`: least squares over the linear equations (needs two independent ones).
    /// `Ratio`: only the direction is determined; returns a unit drag with `Δg ≥ 0`.
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::Eq10;
    /// use glam::Vec2;
    /// let eq = Eq10::trackball(Vec2::new(800.0, 600.0));
    /// let drag = Vec2::new(-120.0, 45.0);
    /// let back = eq.drag_for_angles(eq.angles(drag)).unwrap();
    /// assert!((back - drag).length() < 1e-3);
    /// ```
    pub fn drag_for_angles(&self, angles: Vec3) -> Option<Vec2> {
        let usable =
            |k: usize| self.gain[k] != 0.0 && angles[k].abs() < std::f32::consts::FRAC_PI_2 - 1e-4;
        match self.form {
            Eq10Form::Weighted => {
                let (mut ata, mut atb) = (glam::Mat2::ZERO, Vec2::ZERO);
                for k in (0..3).filter(|&k| usable(k)) {
                    let row = Vec2::new(self.influence[k], 1.0 - self.influence[k]);
                    let rhs = angles[k].sin() / self.gain[k];
                    ata += glam::Mat2::from_cols(row * row.x, row * row.y);
                    atb += row * rhs;
                }
                if ata.determinant().abs() < 1e-9 {
                    return None;
                }
                let xy = ata.inverse() * atb;
                Some(xy * self.window)
            }
            Eq10Form::Ratio => {
                let k = (0..3)
                    .find(|&k| usable(k) && self.influence[k] != 0.0 && self.influence[k] != 1.0)?;
                let (a, f) = (self.influence[k], self.gain[k]);
                let ratio = angles[k].sin() * (1.0 - a) / (f * a);
                let d = Vec2::new(ratio * self.window.x, self.window.y);
                Some(d.normalize_or_zero())
            }
        }
    }

    /// The world-space rotation for a drag, given the camera's rotation (its local X = screen
    /// right, Y = up, Z = towards the viewer): `C·R_d(α)·R_f(β)·R_g(γ)·C⁻¹`.
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::Eq10;
    /// use glam::{Quat, Vec2, Vec3};
    /// let eq = Eq10::trackball(Vec2::new(100.0, 100.0));
    /// // Dragging right turns the side facing the camera (+Z) towards screen right (+X).
    /// let r = eq.rotation(Vec2::new(50.0, 0.0), Quat::IDENTITY);
    /// assert!((r * Vec3::Z).x > 0.4);
    /// ```
    pub fn rotation(&self, drag: Vec2, camera: Quat) -> Quat {
        let e = self.angles(drag);
        let local =
            Quat::from_rotation_z(e.x) * Quat::from_rotation_x(e.y) * Quat::from_rotation_y(e.z);
        (camera * local * camera.inverse()).normalize()
    }
}

/// A drag in progress on one joint: pose `t0` is remembered, the drag accumulates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragSession {
    /// The dragged joint.
    pub joint: usize,
    /// Its local rotation when the drag began.
    pub start: Quat,
    /// Total pointer movement since the press, in pixels.
    pub total: Vec2,
}

impl DragSession {
    /// Starts a drag on `joint` of `pose`.
    pub fn begin(joint: usize, pose: &Pose) -> Option<Self> {
        Some(Self {
            joint,
            start: *pose.rotations.get(joint)?,
            total: Vec2::ZERO,
        })
    }

    /// Applies one pointer delta: accumulates it, then sets the joint's local rotation to the
    /// start rotation turned by eq. (10) in world space, clamped by `limit`. `camera` is the
    /// camera rotation in the skeleton's model space. Returns the new local rotation.
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::{DragSession, Eq10};
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// use glam::{Quat, Vec2, Vec3};
    /// let s = Skeleton::new(vec![
    ///     Joint::new("shoulder", None, JointTransform::IDENTITY),
    ///     Joint::new("hand", Some(0), JointTransform::from_translation(Vec3::Z)),
    /// ]).unwrap();
    /// let mut pose = s.rest_pose();
    /// let mut drag = DragSession::begin(0, &pose).unwrap();
    /// let eq = Eq10::trackball(Vec2::new(200.0, 200.0));
    /// drag.drag(Vec2::new(100.0, 0.0), &s, &mut pose, &eq, Quat::IDENTITY, None);
    /// let hand = s.model_positions(&pose)[1];
    /// assert!((hand.x - 0.5).abs() < 1e-5); // sin γ = 0.5
    /// ```
    pub fn drag(
        &mut self,
        delta: Vec2,
        skeleton: &Skeleton,
        pose: &mut Pose,
        eq10: &Eq10,
        camera: Quat,
        limit: Option<&JointLimit>,
    ) -> Quat {
        self.total += delta;
        let parent = skeleton
            .parent(self.joint)
            .map_or(Quat::IDENTITY, |p| skeleton.model_rotations(pose)[p]);
        let world = eq10.rotation(self.total, camera);
        let mut local = (parent.inverse() * world * parent * self.start).normalize();
        if let (Some(limit), Some(joint)) = (limit, skeleton.joint(self.joint)) {
            local = limit.clamp(joint.rest.rotation, local);
        }
        if let Some(r) = pose.rotations.get_mut(self.joint) {
            *r = local;
        }
        local
    }

    /// Ends the drag, returning the edit for the undo history.
    pub fn finish(self, pose: &Pose) -> Edit {
        Edit {
            joint: self.joint,
            before: self.start,
            after: pose
                .rotations
                .get(self.joint)
                .copied()
                .unwrap_or(self.start),
        }
    }
}

/// Per-joint Euler limits (radians) on the rotation relative to rest, `rest⁻¹·rotation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Order of the three angles.
    pub order: EulerOrder,
    /// Lower bounds.
    pub min: Vec3,
    /// Upper bounds.
    pub max: Vec3,
}

impl JointLimit {
    /// A limit given in degrees.
    pub fn from_degrees(order: EulerOrder, min: Vec3, max: Vec3) -> Self {
        Self {
            order,
            min: min.map(f32::to_radians),
            max: max.map(f32::to_radians),
        }
    }

    /// How far each angle lies outside the range (radians, 0 inside), for the Euler solution
    /// of `rest⁻¹·rotation` that is closest to the box.
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::{EulerOrder, JointLimit};
    /// use glam::{Quat, Vec3};
    /// let knee = JointLimit::from_degrees(EulerOrder::XZY, Vec3::new(-5.0, -10.0, -10.0), Vec3::new(150.0, 10.0, 10.0));
    /// assert_eq!(knee.excess(Quat::IDENTITY, Quat::from_rotation_x(1.0)), Vec3::ZERO);
    /// let hyper = knee.excess(Quat::IDENTITY, Quat::from_rotation_x(-30f32.to_radians()));
    /// assert!((hyper.x.to_degrees() + 25.0).abs() < 1e-3);
    /// ```
    pub fn excess(&self, rest: Quat, rotation: Quat) -> Vec3 {
        let angles = self.best_angles(rest, rotation);
        angles - angles.clamp(self.min, self.max)
    }

    /// The rotation with its angles clamped into the range.
    pub fn clamp(&self, rest: Quat, rotation: Quat) -> Quat {
        let angles = self.best_angles(rest, rotation);
        let clamped = angles.clamp(self.min, self.max);
        if clamped == angles {
            rotation
        } else {
            (rest * self.order.to_quat(clamped)).normalize()
        }
    }

    /// Of the two Euler solutions (shifted by turns towards the box centre), the one nearest the box.
    fn best_angles(&self, rest: Quat, rotation: Quat) -> Vec3 {
        let q = (rest.inverse() * rotation).normalize();
        let centre = (self.min + self.max) * 0.5;
        let first = self.order.to_euler_near(q, centre);
        let pi = std::f32::consts::PI;
        let second = self
            .order
            .to_euler_near(q, Vec3::new(first.x + pi, pi - first.y, first.z + pi));
        let outside = |v: Vec3| (v - v.clamp(self.min, self.max)).abs().max_element();
        if outside(second) < outside(first) {
            second
        } else {
            first
        }
    }
}

/// One undoable change of a joint's local rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edit {
    /// The joint.
    pub joint: usize,
    /// Rotation before the edit.
    pub before: Quat,
    /// Rotation after the edit.
    pub after: Quat,
}

/// Undo/redo stacks of edits, bounded by `capacity` (oldest edits are dropped first).
#[derive(Debug, Clone, PartialEq)]
pub struct EditHistory {
    undo: Vec<Edit>,
    redo: Vec<Edit>,
    /// Most edits kept.
    pub capacity: usize,
}

impl Default for EditHistory {
    fn default() -> Self {
        Self::new(256)
    }
}

impl EditHistory {
    /// An empty history keeping at most `capacity` edits.
    pub fn new(capacity: usize) -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            capacity,
        }
    }

    /// Records an edit already applied; clears the redo stack. No-op edits are ignored.
    ///
    /// ```
    /// use bevy_walkthrough::rig::pose_edit::{Edit, EditHistory};
    /// use bevy_walkthrough::rig::skeleton::Pose;
    /// use glam::{Quat, Vec3};
    /// let mut pose = Pose { translations: vec![Vec3::ZERO], rotations: vec![Quat::from_rotation_x(1.0)] };
    /// let mut history = EditHistory::default();
    /// history.push(Edit { joint: 0, before: Quat::IDENTITY, after: pose.rotations[0] });
    /// history.undo(&mut pose);
    /// assert_eq!(pose.rotations[0], Quat::IDENTITY);
    /// history.redo(&mut pose);
    /// assert_eq!(pose.rotations[0], Quat::from_rotation_x(1.0));
    /// ```
    pub fn push(&mut self, edit: Edit) {
        if edit.before.angle_between(edit.after) < 1e-7 {
            return;
        }
        self.redo.clear();
        self.undo.push(edit);
        if self.undo.len() > self.capacity {
            let excess = self.undo.len() - self.capacity;
            self.undo.drain(..excess);
        }
    }

    /// Reverts the latest edit on `pose`.
    pub fn undo(&mut self, pose: &mut Pose) -> Option<Edit> {
        let edit = self.undo.pop()?;
        if let Some(r) = pose.rotations.get_mut(edit.joint) {
            *r = edit.before;
        }
        self.redo.push(edit);
        Some(edit)
    }

    /// Re-applies the latest undone edit on `pose`.
    pub fn redo(&mut self, pose: &mut Pose) -> Option<Edit> {
        let edit = self.redo.pop()?;
        if let Some(r) = pose.rotations.get_mut(edit.joint) {
            *r = edit.after;
        }
        self.undo.push(edit);
        Some(edit)
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

/// A joint's local rotation as Euler angles in degrees (for editable fields).
///
/// ```
/// use bevy_walkthrough::rig::pose_edit::{euler_degrees, set_euler_degrees, EulerOrder};
/// use bevy_walkthrough::rig::skeleton::Pose;
/// use glam::{Quat, Vec3};
/// let mut pose = Pose { translations: vec![Vec3::ZERO], rotations: vec![Quat::IDENTITY] };
/// let edit = set_euler_degrees(&mut pose, 0, EulerOrder::YXZ, Vec3::new(10.0, 20.0, 30.0)).unwrap();
/// assert_eq!(edit.before, Quat::IDENTITY);
/// let back = euler_degrees(&pose, 0, EulerOrder::YXZ).unwrap();
/// assert!((back - Vec3::new(10.0, 20.0, 30.0)).abs().max_element() < 1e-3);
/// ```
pub fn euler_degrees(pose: &Pose, joint: usize, order: EulerOrder) -> Option<Vec3> {
    pose.rotations
        .get(joint)
        .map(|&q| order.to_euler(q).map(f32::to_degrees))
}

/// Sets a joint's local rotation from Euler angles in degrees; returns the edit.
pub fn set_euler_degrees(
    pose: &mut Pose,
    joint: usize,
    order: EulerOrder,
    degrees: Vec3,
) -> Option<Edit> {
    let slot = pose.rotations.get_mut(joint)?;
    let before = *slot;
    *slot = order.to_quat(degrees.map(f32::to_radians));
    Some(Edit {
        joint,
        before,
        after: *slot,
    })
}

/// Stores `pose` as frame `frame` of `clip`, replacing it, or appending when `frame` equals
/// the clip's length.
///
/// ```
/// use bevy_walkthrough::rig::pose_edit::save_key;
/// use bevy_walkthrough::rig::skeleton::{Pose, PoseClip};
/// let mut clip = PoseClip { frame_time: 0.1, poses: vec![] };
/// save_key(&mut clip, 0, &Pose::default()).unwrap();
/// assert_eq!(clip.poses.len(), 1);
/// assert!(save_key(&mut clip, 5, &Pose::default()).is_err());
/// ```
pub fn save_key(clip: &mut PoseClip, frame: usize, pose: &Pose) -> Result<(), SkeletonError> {
    if let Some(first) = clip.poses.first().filter(|p| p.len() != pose.len()) {
        return Err(SkeletonError::PoseMismatch(format!(
            "pose has {} joints, clip {}",
            pose.len(),
            first.len()
        )));
    }
    match frame.cmp(&clip.poses.len()) {
        std::cmp::Ordering::Less => clip.poses[frame] = pose.clone(),
        std::cmp::Ordering::Equal => clip.poses.push(pose.clone()),
        std::cmp::Ordering::Greater => {
            return Err(SkeletonError::PoseMismatch(format!(
                "frame {frame} beyond {} frames",
                clip.poses.len()
            )));
        }
    }
    Ok(())
}

/// Stores `pose` as frame `frame` of a BVH clip (replacing or appending), solving each joint's
/// channels from the pose; angles stay close to the replaced frame's (or the previous one's).
pub fn save_key_bvh(
    bvh: &mut Bvh,
    rig: &BvhRig,
    frame: usize,
    pose: &Pose,
) -> Result<(), BvhError> {
    if frame > bvh.frame_count {
        return Err(BvhError::InvalidClip(format!(
            "frame {frame} beyond {} frames",
            bvh.frame_count
        )));
    }
    let reference = bvh
        .frame(frame)
        .or_else(|| bvh.frame(frame.wrapping_sub(1)))
        .map(<[f32]>::to_vec);
    let values = rig.frame_values(bvh, pose, reference.as_deref())?;
    match bvh.frame_mut(frame) {
        Some(row) => row.copy_from_slice(&values),
        None => {
            bvh.frames.extend_from_slice(&values);
            bvh.frame_count += 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn ratio_form_follows_the_paper_and_its_degenerate_cases() {
        let mut eq = Eq10 {
            form: Eq10Form::Ratio,
            ..Eq10::trackball(Vec2::new(100.0, 50.0))
        };
        eq.influence = Vec3::new(0.5, 0.25, 1.0);
        eq.gain = Vec3::ONE;
        // sin β = 0.25·(10/100) / (0.75·(20/50)) = 1/12.
        let s = eq.sines(Vec2::new(10.0, 20.0));
        assert!((s.y - 1.0 / 12.0).abs() < 1e-6);
        assert_eq!(s.z, f32::INFINITY, "c = 1: zero denominator");
        assert!((eq.angles(Vec2::new(10.0, 20.0)).z - FRAC_PI_2).abs() < 1e-6);
        // Δg = 0: ±90° with the sign of Δf; Δf = 0 as well: no rotation.
        assert!((eq.angles(Vec2::new(-3.0, 0.0)).x + FRAC_PI_2).abs() < 1e-6);
        assert_eq!(eq.angles(Vec2::ZERO), Vec3::ZERO);
        // Only the direction matters.
        assert_eq!(
            eq.angles(Vec2::new(1.0, 2.0)),
            eq.angles(Vec2::new(100.0, 200.0))
        );
        let d = Vec2::new(7.0, 9.0);
        let back = eq.drag_for_angles(eq.angles(d)).unwrap();
        assert!((eq.angles(back) - eq.angles(d)).abs().max_element() < 1e-4);
    }

    #[test]
    fn weighted_form_clamps_and_inverts() {
        let eq = Eq10::trackball(Vec2::new(100.0, 100.0));
        assert!(
            (eq.angles(Vec2::new(0.0, 500.0)).y - FRAC_PI_2).abs() < 1e-6,
            "|sin| > 1 clamps"
        );
        assert_eq!(
            eq.drag_for_angles(Vec3::new(0.0, FRAC_PI_2, 0.0)),
            None,
            "a clamped angle has no inverse"
        );
        let zero_window = Eq10::trackball(Vec2::ZERO);
        assert_eq!(zero_window.angles(Vec2::new(5.0, 5.0)), Vec3::ZERO);
        let roll = Eq10::roll(Vec2::new(100.0, 100.0));
        let r = roll.rotation(Vec2::new(30.0, 0.0), Quat::IDENTITY);
        assert!(
            (r * Vec3::Y).x > 0.0,
            "dragging right turns the top clockwise"
        );
    }

    #[test]
    fn drag_respects_camera_and_parent_frames() {
        let s = Skeleton::new(vec![
            super::super::skeleton::Joint::new("root", None, Default::default()),
            super::super::skeleton::Joint::new("arm", Some(0), Default::default()),
            super::super::skeleton::Joint::new(
                "hand",
                Some(1),
                super::super::skeleton::JointTransform::from_translation(Vec3::Z),
            ),
        ])
        .unwrap();
        let mut pose = s.rest_pose();
        pose.rotations[0] = Quat::from_rotation_y(1.0);
        let eq = Eq10::trackball(Vec2::new(100.0, 100.0));
        // Camera looking along -X: its +Z (towards the viewer) is world +X, its right is -Z.
        let camera = Quat::from_rotation_y(FRAC_PI_2);
        let mut drag = DragSession::begin(1, &pose).unwrap();
        drag.drag(Vec2::new(0.0, 30.0), &s, &mut pose, &eq, camera, None);
        let world = s.model_rotations(&pose)[1];
        let expected = eq.rotation(Vec2::new(0.0, 30.0), camera) * Quat::from_rotation_y(1.0);
        assert!(world.angle_between(expected) < 1e-5);
        let edit = drag.finish(&pose);
        assert_eq!(edit.before, Quat::IDENTITY);
    }

    #[test]
    fn limits_clamp_into_range_and_accept_equivalent_solutions() {
        let limit = JointLimit::from_degrees(
            EulerOrder::XZY,
            Vec3::new(-5.0, -20.0, -30.0),
            Vec3::new(150.0, 20.0, 30.0),
        );
        let bent = Quat::from_rotation_x(170f32.to_radians());
        let clamped = limit.clamp(Quat::IDENTITY, bent);
        assert!(clamped.angle_between(Quat::from_rotation_x(150f32.to_radians())) < 1e-4);
        assert!(limit.excess(Quat::IDENTITY, clamped).abs().max_element() < 1e-4);
        let inside = Quat::from_rotation_x(1.0);
        assert_eq!(limit.clamp(Quat::IDENTITY, inside), inside);
        // With a rest rotation the limit applies to rest⁻¹·rotation.
        let rest = Quat::from_rotation_z(0.7);
        assert_eq!(limit.excess(rest, rest * inside), Vec3::ZERO);
    }

    #[test]
    fn history_is_bounded_and_redo_is_cleared_by_new_edits() {
        let mut pose = Pose {
            translations: vec![Vec3::ZERO; 2],
            rotations: vec![Quat::IDENTITY; 2],
        };
        let mut h = EditHistory::new(2);
        for i in 1..=3 {
            let after = Quat::from_rotation_x(i as f32 * 0.1);
            h.push(Edit {
                joint: 0,
                before: pose.rotations[0],
                after,
            });
            pose.rotations[0] = after;
        }
        assert!(h.undo(&mut pose).is_some() && h.undo(&mut pose).is_some());
        assert!(
            h.undo(&mut pose).is_none(),
            "capacity 2 dropped the first edit"
        );
        assert!(pose.rotations[0].angle_between(Quat::from_rotation_x(0.1)) < 1e-6);
        h.push(Edit {
            joint: 1,
            before: Quat::IDENTITY,
            after: Quat::from_rotation_y(0.2),
        });
        assert!(!h.can_redo());
    }
}
