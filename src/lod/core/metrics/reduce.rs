//! Stage 3, reduce: one-sided distances of many samples, in fixed chunks over scoped threads.

use glam::Vec3;

use super::{Bvh, OneSided};

/// Distances from `samples` to the surface in `bvh`, in fixed chunks over scoped threads.
pub fn one_sided(samples: &[Vec3], bvh: &Bvh, threads: usize) -> OneSided {
    if samples.is_empty() {
        return OneSided::default();
    }
    if bvh.is_empty() {
        return OneSided {
            max: f32::INFINITY,
            mean: f32::INFINITY,
            rms: f32::INFINITY,
            samples: samples.len(),
        };
    }
    const CHUNK: usize = 4096;
    let chunks: Vec<&[Vec3]> = samples.chunks(CHUNK).collect();
    let workers = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(8)),
        n => n,
    }
    .min(chunks.len());
    let mut partial = vec![(0.0f32, 0.0f64, 0.0f64); chunks.len()];
    let per = chunks.len().div_ceil(workers);
    std::thread::scope(|s| {
        for (slots, work) in partial.chunks_mut(per).zip(chunks.chunks(per)) {
            s.spawn(move || {
                for (slot, chunk) in slots.iter_mut().zip(work) {
                    *slot = chunk_distances(chunk, bvh);
                }
            });
        }
    });
    let (max, sum, sum2) = partial
        .iter()
        .fold((0.0f32, 0.0f64, 0.0f64), |(m, s, q), p| {
            (m.max(p.0), s + p.1, q + p.2)
        });
    let n = samples.len() as f64;
    OneSided {
        max,
        mean: (sum / n) as f32,
        rms: (sum2 / n).sqrt() as f32,
        samples: samples.len(),
    }
}

fn chunk_distances(chunk: &[Vec3], bvh: &Bvh) -> (f32, f64, f64) {
    let mut hint = 0;
    let mut out = (0.0f32, 0.0f64, 0.0f64);
    for p in chunk {
        let d2 = bvh
            .nearest_from(*p, &mut hint)
            .map_or(f32::INFINITY, |(d, _)| d);
        let d = d2.sqrt();
        out.0 = out.0.max(d);
        out.1 += f64::from(d);
        out.2 += f64::from(d2);
    }
    out
}
