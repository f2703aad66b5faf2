//! The minimum-area oriented bounding rectangle of a footprint: the frame of gable and hip
//! roofs, and the measure of how rectangular a footprint is.

use glam::DVec2;

/// An oriented rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    /// Its centre.
    pub center: DVec2,
    /// Unit direction of the long sides.
    pub long_axis: DVec2,
    /// Half the length of the long sides.
    pub half_long: f64,
    /// Half the length of the short sides.
    pub half_short: f64,
}

impl Rect {
    /// Unit direction of the short sides (the long axis turned a quarter counter-clockwise).
    pub fn short_axis(&self) -> DVec2 {
        self.long_axis.perp()
    }

    /// Its area.
    pub fn area(&self) -> f64 {
        4.0 * self.half_long * self.half_short
    }
}

/// The smallest-area rectangle holding `points`: one of its sides lies along an edge of the
/// convex hull, so each hull edge is tried. `None` for fewer than 3 hull points.
pub(super) fn min_area_rect(points: &[DVec2]) -> Option<Rect> {
    let hull = convex_hull(points);
    if hull.len() < 3 {
        return None;
    }
    let n = hull.len();
    (0..n)
        .filter_map(|i| {
            let axis = (hull[(i + 1) % n] - hull[i]).try_normalize()?;
            Some(rect_along(&hull, axis))
        })
        .min_by(|a, b| a.area().total_cmp(&b.area()))
}

/// The bounding rectangle of `hull` with sides along `axis`, its long axis sorted out.
fn rect_along(hull: &[DVec2], axis: DVec2) -> Rect {
    let side = axis.perp();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in hull {
        let q = DVec2::new(p.dot(axis), p.dot(side));
        (lo, hi) = (lo.min(q), hi.max(q));
    }
    let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let center = axis * mid.x + side * mid.y;
    if half.x >= half.y {
        Rect {
            center,
            long_axis: axis,
            half_long: half.x,
            half_short: half.y,
        }
    } else {
        Rect {
            center,
            long_axis: side,
            half_long: half.y,
            half_short: half.x,
        }
    }
}

/// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    sorted.dedup();
    if sorted.len() < 3 {
        return sorted;
    }
    let mut lower = half_hull(sorted.iter());
    let mut upper = half_hull(sorted.iter().rev());
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// One half of the monotone chain: the points in order, keeping only left turns.
fn half_hull<'a>(points: impl Iterator<Item = &'a DVec2>) -> Vec<DVec2> {
    let mut chain: Vec<DVec2> = Vec::new();
    for &p in points {
        while let [.., a, b] = chain[..] {
            if (b - a).perp_dot(p - b) > 0.0 {
                break;
            }
            chain.pop();
        }
        chain.push(p);
    }
    chain
}
