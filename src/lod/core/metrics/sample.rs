//! Stage 1, sample: area-weighted points on a mesh from a fixed seed, plus its vertices.

use glam::Vec3;

/// A small deterministic generator (SplitMix64).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next value in `[0, 1)`.
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `count` area-weighted points on the mesh, then every referenced vertex.
///
/// ```
/// use bevy_walkthrough::lod::metrics::sample_surface;
/// use glam::Vec3;
/// let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(10.0, 0.0, 0.0)];
/// let s = sample_surface(&p, &[0, 1, 2], 100, 7);
/// assert_eq!(s.len(), 103);
/// assert!(s.iter().all(|q| q.x >= 0.0 && q.y >= 0.0 && q.x + q.y <= 1.0 + 1e-6));
/// ```
pub fn sample_surface(positions: &[Vec3], indices: &[u32], count: usize, seed: u64) -> Vec<Vec3> {
    let tris: Vec<[Vec3; 3]> = indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
        .map(|t| [0, 1, 2].map(|c| positions[t[c] as usize]))
        .collect();
    let area = |t: &[Vec3; 3]| f64::from((t[1] - t[0]).cross(t[2] - t[0]).length());
    let total: f64 = tris.iter().map(area).sum();
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(count + positions.len());
    if total > 0.0 && count > 0 {
        let step = total / count as f64;
        let mut next = f64::from(rng.next_f32()) * step;
        let mut acc = 0.0;
        for t in &tris {
            acc += area(t);
            while next < acc && out.len() < count {
                out.push(random_point(t, &mut rng));
                next += step;
            }
        }
    }
    let mut used = vec![false; positions.len()];
    for &i in indices {
        if let Some(u) = used.get_mut(i as usize) {
            *u = true;
        }
    }
    out.extend(
        positions
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(p, _)| *p),
    );
    out
}

fn random_point(t: &[Vec3; 3], rng: &mut Rng) -> Vec3 {
    let (r1, r2) = (rng.next_f32().sqrt(), rng.next_f32());
    t[0] * (1.0 - r1) + t[1] * (r1 * (1.0 - r2)) + t[2] * (r1 * r2)
}
