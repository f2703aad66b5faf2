//! Stage 3: each row sampled for point, unit normal and tangent, and `v` by arc length.

use glam::Vec2;

use super::{LatheSettings, Profile};

/// One row of the grid.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowSample {
    pub(super) p: Vec2,
    /// Unit contour normal `(y', -x')`.
    pub(super) n: Vec2,
    /// Unit contour tangent.
    pub(super) t: Vec2,
    pub(super) v: f32,
    pub(super) on_axis: bool,
}

pub(super) fn sample_rows(
    profile: &impl Profile,
    rows: &[f32],
    extent: f32,
    s: &LatheSettings,
) -> Vec<RowSample> {
    let mut arc = Vec::with_capacity(rows.len());
    let mut total = 0.0f32;
    arc.push(0.0);
    for w in rows.windows(2) {
        total += profile.arc_length_between(w[0], w[1]);
        arc.push(total);
    }
    let v_len = s.v_length.unwrap_or(total);
    rows.iter()
        .zip(&arc)
        .enumerate()
        .map(|(i, (&u, &len))| {
            let p = profile.point(u);
            let d = profile.derivative(u);
            // Where the derivative vanishes, the chord between neighbouring rows stands in.
            let t = if d.length() > 1e-7 * extent {
                d.normalize()
            } else {
                let (a, b) = (rows[i.saturating_sub(1)], rows[(i + 1).min(rows.len() - 1)]);
                (profile.point(b) - profile.point(a)).normalize_or(Vec2::Y)
            };
            let on_axis = p.x.abs() <= 1e-5 * extent;
            RowSample {
                p: Vec2::new(if on_axis { 0.0 } else { p.x.max(0.0) }, p.y),
                n: Vec2::new(t.y, -t.x),
                t,
                v: (total - len) / v_len,
                on_axis,
            }
        })
        .collect()
}
