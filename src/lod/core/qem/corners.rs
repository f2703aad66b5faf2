//! The corner table the collapse loop edits in place (paper III.F, step 4: the mesh the
//! collapses act on).
//!
//! A *corner* is one slot of one triangle, numbered `4·t + i` (so that the triangle and slot
//! come out with a shift and a mask). Each point owns a run of corner numbers in one flat
//! array. Stages of use:
//! 1. **Build** ([`Corners::new`]): a counting sort of the corners by point.
//! 2. **Gather** ([`Corners::gather`]): the live corners of a point into a scratch vector,
//!    dropping the corners of dead triangles from the point's run as it goes.
//! 3. **Relink** ([`Corners::relink`]): after a collapse, the kept point's new corners (its
//!    own and the removed point's, minus the dead ones) are appended as its new run. When the
//!    array has grown to four times its first size, it is rebuilt from the live triangles,
//!    so memory stays bounded and nothing is allocated per collapse.
//!
//! A run is read front to back and the triangles it names are independent loads, so the
//! processor fetches a point's triangles in parallel rather than one link at a time.

/// First point of a dead triangle.
pub const DEAD: u32 = u32::MAX;

/// Most triangles a corner number can address.
pub const MAX_TRIANGLES: usize = (u32::MAX >> 2) as usize;

/// The slot after each slot.
pub const NEXT: [usize; 3] = [1, 2, 0];

/// The slot before each slot.
pub const PREV: [usize; 3] = [2, 0, 1];

/// Corner number of slot `i` of triangle `t`.
pub fn corner(t: usize, i: usize) -> u32 {
    ((t as u32) << 2) | i as u32
}

/// Triangle of a corner.
pub fn tri_of(c: u32) -> usize {
    (c >> 2) as usize
}

/// Slot (0, 1 or 2) of a corner.
pub fn slot_of(c: u32) -> usize {
    (c & 3) as usize
}

/// Triangles with per-point corner runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Corners {
    /// Triangles as points; `tris[t][0] == DEAD` marks a removed triangle.
    pub tris: Vec<[u32; 3]>,
    /// Corner runs, one per point, at `start[p]..start[p] + len[p]`.
    refs: Vec<u32>,
    start: Vec<u32>,
    len: Vec<u32>,
    /// Size of `refs` that triggers a rebuild.
    limit: usize,
}

impl Corners {
    /// Builds the runs for `tris` over `points` points (every index must be below `points`,
    /// and there must be at most [`MAX_TRIANGLES`] triangles).
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::corners::Corners;
    /// let mut c = Corners::new(vec![[0, 1, 2], [0, 2, 3]], 4);
    /// let mut out = Vec::new();
    /// c.gather(0, &mut out);
    /// assert_eq!(out.len(), 2);
    /// c.gather(3, &mut out);
    /// assert_eq!(out.len(), 1);
    /// ```
    pub fn new(tris: Vec<[u32; 3]>, points: usize) -> Self {
        let mut c = Self {
            refs: Vec::new(),
            start: vec![0; points],
            len: vec![0; points],
            limit: 4 * 3 * tris.len() + 1024,
            tris,
        };
        c.rebuild();
        c
    }

    /// Rebuilds every run from the live triangles (a counting sort).
    fn rebuild(&mut self) {
        self.len.fill(0);
        for t in self.tris.iter().filter(|t| t[0] != DEAD) {
            for &p in t {
                self.len[p as usize] += 1;
            }
        }
        let mut at = 0u32;
        for (s, l) in self.start.iter_mut().zip(&self.len) {
            *s = at;
            at += l;
        }
        self.refs.clear();
        self.refs.resize(at as usize, 0);
        let mut fill = self.start.clone();
        for (t, tri) in self.tris.iter().enumerate() {
            if tri[0] == DEAD {
                continue;
            }
            for (i, &p) in tri.iter().enumerate() {
                let f = &mut fill[p as usize];
                self.refs[*f as usize] = corner(t, i);
                *f += 1;
            }
        }
    }

    /// The live corners of point `p` into `out` (cleared first); the point's run keeps only
    /// those.
    #[inline]
    pub fn gather(&mut self, p: u32, out: &mut Vec<u32>) {
        out.clear();
        let (s, l) = (
            self.start[p as usize] as usize,
            self.len[p as usize] as usize,
        );
        for i in s..s + l {
            let c = self.refs[i];
            if self.tris[tri_of(c)][0] != DEAD {
                out.push(c);
            }
        }
        if out.len() < l {
            self.refs[s..s + out.len()].copy_from_slice(out);
            self.len[p as usize] = out.len() as u32;
        }
    }

    /// Makes `corners` (skipping those of dead triangles) the whole run of point `p`, and
    /// returns how many were kept. The corners' triangles must already name `p` there.
    pub fn relink(&mut self, p: u32, corners: impl IntoIterator<Item = u32>) -> usize {
        let at = self.refs.len();
        for c in corners {
            if self.tris[tri_of(c)][0] != DEAD {
                self.refs.push(c);
            }
        }
        let kept = self.refs.len() - at;
        self.start[p as usize] = at as u32;
        self.len[p as usize] = kept as u32;
        if self.refs.len() > self.limit {
            self.rebuild();
        }
        kept
    }

    /// Empties the run of point `p`.
    pub fn clear(&mut self, p: u32) {
        self.len[p as usize] = 0;
    }

    /// The point of a corner.
    pub fn point(&self, c: u32) -> u32 {
        self.tris[tri_of(c)][slot_of(c)]
    }

    /// The two other points of a corner's triangle, in winding order after it.
    #[inline]
    pub fn others(&self, c: u32) -> [u32; 2] {
        let v = self.tris[tri_of(c)];
        let s = slot_of(c);
        [v[NEXT[s]], v[PREV[s]]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_corners_are_dropped_when_gathered() {
        let mut c = Corners::new(vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]], 4);
        let mut out = Vec::new();
        c.gather(0, &mut out);
        assert_eq!(out.len(), 3);
        c.tris[1][0] = DEAD;
        c.gather(0, &mut out);
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|&k| tri_of(k) != 1));
        assert_eq!(c.len[0], 2, "the run itself shrank");
    }

    #[test]
    fn relink_moves_corners_to_a_point_and_rebuilds_when_large() {
        let mut c = Corners::new(vec![[0, 1, 2], [3, 2, 1], [3, 1, 4]], 5);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        c.gather(1, &mut a);
        c.gather(2, &mut b);
        // Merge point 2 into point 1: triangles 0 and 1 (holding both) die.
        for &k in &b {
            c.tris[tri_of(k)][slot_of(k)] = 1;
        }
        c.tris[0][0] = DEAD;
        c.tris[1][0] = DEAD;
        assert_eq!(c.relink(1, a.iter().chain(&b).copied()), 1);
        c.clear(2);
        for _ in 0..2000 {
            c.gather(1, &mut a);
            c.relink(1, a.clone());
        }
        assert!(c.refs.len() <= c.limit);
        c.gather(1, &mut a);
        assert_eq!(a.len(), 1);
        assert!(a.iter().all(|&k| c.point(k) == 1 && tri_of(k) == 2));
        assert_eq!(c.others(a[0]), [4, 3]);
    }
}
