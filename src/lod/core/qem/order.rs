//! Spatial order of the working mesh (paper III.F, a step before the collapse loop: where the
//! data lies in memory).
//!
//! Scanned meshes list their vertices in scan order, so the three vertices of a triangle are
//! often thousands of entries apart (on bunny.off, half the triangles span over a thousand
//! vertices), and every collapse, which touches a point's whole neighbourhood, misses the
//! cache once per neighbour. Stages:
//! 1. **Points** ([`spatial_order`]): sorted along a Morton (Z-order) curve of their unit-frame
//!    positions, so that points close in space are close in memory.
//! 2. **Triangles** ([`triangle_order`]): sorted by their first point in that order, so that a
//!    point's triangles lie together too.
//!
//! The order only changes which equal-cost collapse comes first, never what a collapse
//! costs; both sorts are total orders on deterministic keys.

use glam::DVec3;

/// The 63-bit Morton code of a unit-cube position (21 bits per axis, interleaved).
///
/// ```
/// use bevy_walkthrough::lod::qem::order::morton;
/// use glam::DVec3;
/// assert_eq!(morton(DVec3::ZERO), 0);
/// assert!(morton(DVec3::new(0.1, 0.1, 0.1)) < morton(DVec3::new(0.9, 0.9, 0.9)));
/// ```
pub fn morton(p: DVec3) -> u64 {
    let scale = f64::from((1u32 << 21) - 1);
    let q = |x: f64| (x.clamp(0.0, 1.0) * scale) as u64;
    spread(q(p.x)) | (spread(q(p.y)) << 1) | (spread(q(p.z)) << 2)
}

/// Spreads the low 21 bits of `x` to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// The points in Morton order: entry `i` is the old index of the `i`-th point. Positions are
/// quantised to a 1024³ grid for the sort (points sharing a cell keep their input order).
///
/// ```
/// use bevy_walkthrough::lod::qem::order::spatial_order;
/// use glam::DVec3;
/// let p = [DVec3::ONE, DVec3::ZERO, DVec3::splat(0.5)];
/// assert_eq!(spatial_order(&p), vec![1, 2, 0]);
/// ```
pub fn spatial_order(positions: &[DVec3]) -> Vec<u32> {
    let mut keys: Vec<u64> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| ((morton(*p) >> 33) << 32) | i as u64)
        .collect();
    keys.sort_unstable();
    keys.into_iter().map(|k| k as u32).collect()
}

/// The triangles sorted by their lowest point (a counting sort; triangles with the same
/// lowest point keep their order): entry `i` is the old index of the `i`-th.
///
/// ```
/// use bevy_walkthrough::lod::qem::order::triangle_order;
/// assert_eq!(triangle_order(&[[5, 6, 7], [0, 3, 2], [4, 1, 9]], 10), vec![1, 2, 0]);
/// ```
pub fn triangle_order(tris: &[[u32; 3]], points: usize) -> Vec<u32> {
    let low = |t: &[u32; 3]| t[0].min(t[1]).min(t[2]) as usize;
    let mut start = vec![0u32; points + 1];
    for t in tris {
        start[low(t) + 1] += 1;
    }
    for i in 0..points {
        start[i + 1] += start[i];
    }
    let mut out = vec![0u32; tris.len()];
    for (i, t) in tris.iter().enumerate() {
        let s = &mut start[low(t)];
        out[*s as usize] = i as u32;
        *s += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_interleaves_bits() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0x1f_ffff).count_ones(), 21);
        assert_eq!(morton(DVec3::X) & 0b111, 0b001);
        assert_eq!(morton(DVec3::Y) & 0b111, 0b010);
    }

    #[test]
    fn neighbours_in_space_end_up_near_in_order() {
        // A 32×32 grid listed row by row, then reordered: grid neighbours one row apart are
        // 32 entries apart in the input, much closer on average after.
        let n = 32;
        let p: Vec<DVec3> = (0..n * n)
            .map(|i| DVec3::new((i % n) as f64 / n as f64, (i / n) as f64 / n as f64, 0.5))
            .collect();
        let order = spatial_order(&p);
        let mut rank = vec![0usize; p.len()];
        for (new, &old) in order.iter().enumerate() {
            rank[old as usize] = new;
        }
        let gap: usize = (0..n * (n - 1))
            .map(|i| rank[i].abs_diff(rank[i + n]))
            .sum::<usize>()
            / (n * (n - 1));
        assert!(gap < n, "mean gap {gap}");
    }
}
