//! What each point stands for, and how far a collapse moves the surface from the input
//! (paper III.F, step 5: "judge whether the edge can be folded").
//!
//! The quadric cost ranks collapses, but it measures distance to planes, not to the input
//! surface: sliding a point along a curved or creased surface can cost little while the
//! surface moves a lot. So every point keeps its *footprint*: the input points and input
//! triangles that have merged into it. Both are linked lists ([`Lists`]) that join in O(1)
//! when a collapse merges two points, so the footprints always partition the input.
//!
//! A candidate collapse is measured both ways against the *star* it would leave (the kept
//! point's triangles after the collapse):
//! 1. **Input to output** ([`Footprint::input_to_star`]): the input points and input triangle
//!    centroids of both points, each to its nearest star triangle.
//! 2. **Output to input** ([`Footprint::star_to_input`]): the centroid of each star triangle
//!    that moved (and, with endpoint placement, the middle of its new spoke), to the nearest
//!    input triangle in the footprints of its corners.
//!
//! Both are distances to a subset of the other surface, so each is at least the true
//! one-sided distance at those probes: they never undercount a deviation there.
//!
//! The searches return exactly the maximum a full search gives, but test few triangles:
//! - a probe stops as soon as it is known not to raise the running maximum, which starts at
//!   the quadric's own estimate (a smaller deviation changes nothing);
//! - every triangle carries its centroid and radius (`Bounded`), and one that cannot beat
//!   the nearest found so far is skipped untested;
//! - input-to-star probes try the star triangle the previous probe ended on first, and each
//!   star triangle remembers an input triangle whose centroid came near it: the first one
//!   its own search back tries.

use glam::Vec3;

use crate::lod::core::metrics::point_triangle_distance2;

/// End of a list.
pub const NO_ITEM: u32 = u32::MAX;

/// Widens the pruning bound so that rounding never prunes the nearest triangle.
const PRUNE_SLACK: f32 = 1.0 + 1e-4;

/// Items grouped into one list per point; two lists join in O(1).
///
/// ```
/// use bevy_walkthrough::lod::qem::footprint::Lists;
/// // Items 0..4 start with points 0, 1, 1, 2.
/// let mut l = Lists::new(3, [0, 1, 1, 2].into_iter());
/// l.append(0, 1);
/// assert_eq!(l.of(0).collect::<Vec<_>>(), [0, 1, 2]);
/// assert_eq!(l.of(1).count(), 0);
/// ```
#[derive(Debug, Clone)]
pub struct Lists {
    next: Vec<u32>,
    head: Vec<u32>,
    tail: Vec<u32>,
}

impl Lists {
    /// `points` lists, where item `i` starts in the list of point `owner[i]`.
    pub fn new(points: usize, owner: impl Iterator<Item = u32>) -> Self {
        let mut l = Self {
            next: Vec::new(),
            head: vec![NO_ITEM; points],
            tail: vec![NO_ITEM; points],
        };
        for (i, p) in owner.enumerate() {
            let (i, p) = (i as u32, p as usize);
            l.next.push(NO_ITEM);
            if l.head[p] == NO_ITEM {
                l.head[p] = i;
            } else {
                l.next[l.tail[p] as usize] = i;
            }
            l.tail[p] = i;
        }
        l
    }

    /// Moves the items of point `from` to the end of point `to`'s list.
    pub fn append(&mut self, to: u32, from: u32) {
        let (to, from) = (to as usize, from as usize);
        if to == from || self.head[from] == NO_ITEM {
            return;
        }
        if self.head[to] == NO_ITEM {
            self.head[to] = self.head[from];
        } else {
            self.next[self.tail[to] as usize] = self.head[from];
        }
        self.tail[to] = self.tail[from];
        self.head[from] = NO_ITEM;
    }

    /// The items of point `p`, in the order they joined.
    pub fn of(&self, p: u32) -> impl Iterator<Item = usize> + '_ {
        let mut at = self.head[p as usize];
        std::iter::from_fn(move || {
            if at == NO_ITEM {
                return None;
            }
            let item = at as usize;
            at = self.next[item];
            Some(item)
        })
    }
}

/// The input surface each point stands for.
#[derive(Debug, Clone)]
pub struct Footprint {
    /// Input point positions.
    points: Vec<Vec3>,
    /// Input triangles.
    faces: Vec<Bounded>,
    /// Input points per point.
    point_lists: Lists,
    /// Input triangles per point.
    face_lists: Lists,
}

impl Footprint {
    /// Every point stands for itself and for the input triangles it is the first corner of.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::footprint::{Footprint, NO_ITEM, Star};
    /// use glam::Vec3;
    /// let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
    /// let mut f = Footprint::new(p.to_vec(), &[[0, 1, 2]]);
    /// // Lifting the triangle by 0.5 moves the surface 0.5 away from the input both ways.
    /// let mut star = Star::default();
    /// star.push([p[0], p[1], p[2]].map(|q| q + Vec3::Z * 0.5));
    /// let mut near = Vec::new();
    /// assert!((f.input_to_star(&[0, 1, 2], &star, 0.0, &mut near) - 0.5).abs() < 1e-6);
    /// assert_eq!(near, [0], "the input triangle's centroid found star triangle 0");
    /// let back = f.star_to_input(star.centroid(0), &[0, 1, 2], NO_ITEM, 0.0);
    /// assert!((back - 0.5).abs() < 1e-6);
    /// f.merge(1, 0);
    /// let nothing = f.input_to_star(&[0], &star, 0.0, &mut near);
    /// assert!(nothing == 0.0, "point 0 stands for nothing now");
    /// // Point 2 holds no input triangle: its input point stands in.
    /// let far = f.star_to_input(Vec3::new(0.0, 1.0, 2.0), &[2], NO_ITEM, 0.0);
    /// assert!((far - 2.0).abs() < 1e-6);
    /// ```
    pub fn new(points: Vec<Vec3>, tris: &[[u32; 3]]) -> Self {
        let faces = tris
            .iter()
            .map(|t| Bounded::new(t.map(|i| points[i as usize])))
            .collect();
        Self {
            point_lists: Lists::new(points.len(), 0..points.len() as u32),
            face_lists: Lists::new(points.len(), tris.iter().map(|t| t[0])),
            points,
            faces,
        }
    }

    /// Merges point `remove`'s footprint into point `keep`'s.
    pub fn merge(&mut self, keep: u32, remove: u32) {
        self.point_lists.append(keep, remove);
        self.face_lists.append(keep, remove);
    }

    /// The largest distance from the input points and input triangle centroids of `owners` to
    /// the nearest triangle of `star`, or `beat` if none is further. `near[t]` is set to an
    /// input triangle whose centroid lies within that distance of star triangle `t` (or
    /// [`NO_ITEM`]): the place to start the search back from `t`
    /// ([`Footprint::star_to_input`]).
    pub fn input_to_star(
        &self,
        owners: &[u32],
        star: &Star,
        beat: f32,
        near: &mut Vec<u32>,
    ) -> f32 {
        near.clear();
        near.resize(star.len(), NO_ITEM);
        let mut worst = beat;
        // Neighbouring probes tend to share their nearest triangle: try the last one first.
        let mut last = 0;
        for &p in owners {
            for i in self.point_lists.of(p) {
                let (d, at) = star.nearest_from(self.points[i], last, worst);
                worst = worst.max(d);
                last = at;
            }
            for f in self.face_lists.of(p) {
                let (d, at) = star.nearest_from(self.faces[f].centroid, last, worst);
                worst = worst.max(d);
                last = at;
                if at < near.len() {
                    near[at] = f as u32;
                }
            }
        }
        worst
    }

    /// The distance from `probe` to the nearest input triangle in the footprints of `owners`,
    /// or a value of at most `beat` once one that near is found, trying input triangle `first`
    /// (one of theirs, or [`NO_ITEM`]) before the others. When the owners hold no triangle,
    /// the nearest of their input points stands in (further than the surface, never nearer).
    pub fn star_to_input(&self, probe: Vec3, owners: &[u32], first: u32, beat: f32) -> f32 {
        let mut search = Nearest::new(probe, beat);
        if let Some(t) = self.faces.get(first as usize)
            && search.offer(t)
        {
            return search.distance();
        }
        let first = first as usize;
        for f in owners.iter().flat_map(|&p| self.face_lists.of(p)) {
            if f != first && search.offer(&self.faces[f]) {
                break;
            }
        }
        if search.found() {
            return search.distance();
        }
        owners
            .iter()
            .flat_map(|&p| self.point_lists.of(p))
            .map(|i| probe.distance(self.points[i]))
            .fold(f32::INFINITY, f32::min)
    }
}

/// The triangles a collapse would leave around its kept point, with the centroid and radius
/// of each.
#[derive(Debug, Clone, Default)]
pub struct Star {
    tris: Vec<Bounded>,
}

impl Star {
    /// Empties the star.
    pub fn clear(&mut self) {
        self.tris.clear();
    }

    /// Adds a triangle.
    pub fn push(&mut self, t: [Vec3; 3]) {
        self.tris.push(Bounded::new(t));
    }

    /// How many triangles it has.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether it has no triangle.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.tris[t].corners
    }

    /// The centroid of triangle `t`.
    pub fn centroid(&self, t: usize) -> Vec3 {
        self.tris[t].centroid
    }

    /// The distance from `p` to the nearest triangle, searched from index `start` on (and
    /// wrapping round), or, once a triangle within `beat` is found, that triangle's distance;
    /// with the index of the nearest triangle it tested.
    #[inline]
    fn nearest_from(&self, p: Vec3, start: usize, beat: f32) -> (f32, usize) {
        let mut search = Nearest::new(p, beat);
        let n = self.len();
        let mut at = start;
        for i in 0..n {
            let j = if start + i < n {
                start + i
            } else {
                start + i - n
            };
            let nearer = search.best;
            let stop = search.offer(&self.tris[j]);
            if search.best < nearer {
                at = j;
            }
            if stop {
                break;
            }
        }
        (search.distance(), at)
    }
}

/// A triangle with its centroid and the distance from it to the furthest corner: no point
/// of the triangle is nearer a probe than the centroid less that radius.
#[derive(Debug, Clone, Copy)]
struct Bounded {
    corners: [Vec3; 3],
    centroid: Vec3,
    radius: f32,
}

impl Bounded {
    fn new(corners: [Vec3; 3]) -> Self {
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let radius = corners
            .iter()
            .map(|p| p.distance(centroid))
            .fold(0.0, f32::max);
        Self {
            corners,
            centroid,
            radius,
        }
    }
}

/// A search for the triangle nearest a probe that stops once one within `beat` is found:
/// either way `beat.max(distance)` is what the full minimum gives. Triangles that cannot
/// beat the nearest so far (by their centroid and radius) are skipped untested.
struct Nearest {
    probe: Vec3,
    /// Squared distance of the nearest triangle so far.
    best: f32,
    /// Its distance.
    reach: f32,
    beat2: f32,
}

impl Nearest {
    #[inline]
    fn new(probe: Vec3, beat: f32) -> Self {
        Self {
            probe,
            best: f32::INFINITY,
            reach: f32::INFINITY,
            beat2: beat * beat,
        }
    }

    /// Offers triangle `t`; true once the search may stop.
    #[inline]
    fn offer(&mut self, t: &Bounded) -> bool {
        let lim = (self.reach + t.radius) * PRUNE_SLACK;
        if self.probe.distance_squared(t.centroid) > lim * lim {
            return false;
        }
        let d = point_triangle_distance2(self.probe, &t.corners);
        if d < self.best {
            self.best = d;
            self.reach = d.sqrt();
        }
        self.best <= self.beat2
    }

    /// Whether a triangle was tested.
    #[inline]
    fn found(&self) -> bool {
        self.best.is_finite()
    }

    /// The distance found (infinite when no triangle was tested).
    #[inline]
    fn distance(&self) -> f32 {
        self.reach
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprints_partition_the_input_through_merges() {
        let points: Vec<Vec3> = (0..6).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
        let tris = [[0, 1, 2], [2, 3, 4], [4, 5, 0], [1, 3, 5]];
        let mut f = Footprint::new(points, &tris);
        for (keep, remove) in [(1, 0), (3, 2), (1, 3), (5, 4)] {
            f.merge(keep, remove);
        }
        let mut owned: Vec<usize> = [1, 5].iter().flat_map(|&p| f.point_lists.of(p)).collect();
        owned.sort_unstable();
        assert_eq!(owned, [0, 1, 2, 3, 4, 5]);
        let faces: usize = (0..6).map(|p| f.face_lists.of(p).count()).sum();
        assert_eq!(faces, 4);
        assert_eq!(f.point_lists.of(0).count(), 0);
    }

    #[test]
    fn the_search_never_reports_less_than_the_true_deviation() {
        // A tent: the input peaks at z = 1; the star flattens it to z = 0.
        let points = [
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(0.0, -1.0, 1.0),
        ];
        let f = Footprint::new(points.to_vec(), &[[0, 1, 2], [1, 0, 3]]);
        let mut flat = Star::default();
        flat.push([points[0], points[1], Vec3::new(0.0, 1.0, 0.0)]);
        flat.push([points[1], points[0], Vec3::new(0.0, -1.0, 0.0)]);
        let d = f.input_to_star(&[0, 1, 2, 3], &flat, 0.0, &mut Vec::new());
        assert!(
            (d - 1.0).abs() < 1e-6,
            "the peaks are 1 above the flat star: {d}"
        );
        let back = f.star_to_input(Vec3::new(0.0, 0.5, 0.0), &[0, 1], NO_ITEM, 0.0);
        let slope = 0.5 / 2f32.sqrt();
        assert!((back - slope).abs() < 1e-5, "{back} vs {slope}");
    }
}
