//! The paper's Table I experiment (IV): texture coordinates computed by a fitted projection
//! matrix against the actual ones, for 15 feature points on a textured scene model.
//!
//! The model is a lathe vase (40 cm tall, from a B-spline contour) with a 32 × 24 cm image
//! projected onto it by a slide projector. The projector is a pinhole camera with a known
//! position, orientation and focal length, so every vertex's actual texture coordinate comes
//! from that construction, never from the fit. Fifteen vertices facing the projector are the
//! feature points; `fit_general` (normalised DLT) fits `H` from them, and the table compares
//! computed and actual coordinates in cm, like the paper. The maximum deviation is taken over
//! every vertex the projector lights (about a thousand), not just the fifteen.
//!
//! Then the reduced form (eq. 7–9): a projector on the z axis fitted from 3 feature points
//! (`fit_reduced`), and a wall with a texture of known size placed by a single feature point
//! (`from_single_feature`).
//!
//! Then the deviation against Gaussian noise of standard deviation σ (cm) added to both the
//! positions and the texture coordinates of the 15 feature points: for each σ, the median over
//! 25 seeded trials of the maximum deviation over all lit vertices.
//!
//! Last, the vertex savings of adaptive (eq. 4) over uniform rows at equal chord error.
//!
//! `cargo run --release --example texture_accuracy [-- --json]`; `--json` prints one line
//! `{"points", "max_dev", "noise_curve": [[noise, max_dev], ...]}`.

use bevy_walkthrough::texturing::bspline::BSpline;
use bevy_walkthrough::texturing::lathe::{
    Lathe, LatheSettings, Rows, adaptive_rows, lathe, uniform_rows_for,
};
use bevy_walkthrough::texturing::projection::Plane;
use bevy_walkthrough::texturing::projective_uv::{
    FeaturePoint, ProjectiveH, ReducedH, fit_general, fit_reduced, from_single_feature,
};
use glam::{DMat3, DVec2, DVec3, Vec2};

/// Texture size in cm (the image spans `[0, 32] × [0, 24]`).
const TEXTURE_CM: (f64, f64) = (32.0, 24.0);
const NOISE: [f64; 8] = [0.0, 0.001, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2];
const TRIALS: usize = 25;
/// Where the slide projector stands (cm).
const PROJECTOR: DVec3 = DVec3::new(25.0, 35.0, 85.0);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let json = std::env::args().any(|a| a == "--json");
    let vase = vase_model()?;
    let projector = slide_projector();
    let lit = lit_vertices(&vase, &projector);
    let features = pick_features(&lit);
    let fit = fit_general(&features)?;
    let max_dev = max_deviation(&fit.h, &lit);
    let curve: Vec<(f64, f64)> = NOISE
        .iter()
        .map(|&s| (s, noisy_max_deviation(&features, &lit, s)))
        .collect();
    if json {
        let pairs: Vec<String> = curve
            .iter()
            .map(|(s, d)| format!("[{s}, {d:.3e}]"))
            .collect();
        println!(
            "{{\"points\": {}, \"max_dev\": {max_dev:.3e}, \"noise_curve\": [{}]}}",
            features.len(),
            pairs.join(", ")
        );
        return Ok(());
    }
    println!(
        "Model: lathe vase, {} vertices; {} lit by the projector.",
        vase.mesh.vertex_count(),
        lit.len()
    );
    print_table(&features, &fit.h, &projector);
    let verdict = if max_dev <= 1e-4 { "met" } else { "NOT met" };
    println!(
        "\nMax deviation over all {} lit vertices: {max_dev:.2e} cm (target 1e-4: {verdict}; paper: 0.01)",
        lit.len()
    );
    println!(
        "Fit residuals on the 15 feature points: rms {:.2e}, max {:.2e} cm",
        fit.rms, fit.max
    );
    reduced_forms(&vase)?;
    println!("\nNoise on the 15 feature points (positions and texture coordinates, σ in cm)");
    println!("{:>8}  {:>12}", "σ", "max dev (median of 25)");
    for (s, d) in &curve {
        println!("{s:>8.3}  {d:>12.4e}");
    }
    vertex_savings()?;
    Ok(())
}

/// The vase's contour points (radius, height) in cm.
const VASE_CONTOUR: [(f32, f32); 8] = [
    (0.0, 0.0),
    (7.0, 0.5),
    (11.0, 8.0),
    (12.5, 16.0),
    (10.0, 26.0),
    (6.0, 33.0),
    (6.5, 37.0),
    (8.5, 40.0),
];

/// The vase, in cm: a B-spline through [`VASE_CONTOUR`], revolved with 48 segments.
fn vase_model() -> Result<Lathe, Box<dyn std::error::Error>> {
    let points: Vec<Vec2> = VASE_CONTOUR.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    let spline = BSpline::interpolate(&points, Some((Vec2::X, Vec2::new(1.0, 1.0))))?;
    let settings = LatheSettings {
        segments: 48,
        rows: Rows::Adaptive {
            max_deviation: 0.02,
        },
        caps: false,
        ..Default::default()
    };
    Ok(lathe(&spline, &settings)?)
}

/// A pinhole projector 90 cm in front of the vase, a little to the side and above, aimed at
/// its middle; image coordinates in cm of the 32 × 24 cm slide.
fn slide_projector() -> ProjectiveH {
    let centre = PROJECTOR;
    let target = DVec3::new(0.0, 20.0, 0.0);
    let forward = (target - centre).normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let down = forward.cross(right);
    // Rows of R: the slide's x (right), y (down) and the viewing direction.
    let r = DMat3::from_cols(right, down, forward).transpose();
    let focal = 45.0; // cm of slide per unit of tan(angle): the vase fills most of the slide
    let k = DMat3::from_cols(
        DVec3::new(focal, 0.0, 0.0),
        DVec3::new(0.0, focal, 0.0),
        DVec3::new(16.0, 12.0, 1.0),
    );
    let (m, t) = (k * r, -(k * r * centre));
    let row = |i: usize| [m.row(i).x, m.row(i).y, m.row(i).z, t[i]];
    ProjectiveH {
        rows: [row(0), row(1), row(2)],
    }
}

/// A vertex with its position (from the mesh, `f32` widened) and actual texture coordinate.
type Lit = (usize, DVec3, DVec2);

/// Vertices facing the projector whose coordinate falls on the slide.
fn lit_vertices(vase: &Lathe, projector: &ProjectiveH) -> Vec<Lit> {
    let m = &vase.mesh;
    (0..m.vertex_count())
        .filter_map(|i| {
            let p = m.positions[i].as_dvec3();
            let facing = m.normals[i].as_dvec3().dot(PROJECTOR - p) > 0.0;
            let uv = projector.uv(p)?;
            let on_slide =
                uv.x >= 0.0 && uv.x <= TEXTURE_CM.0 && uv.y >= 0.0 && uv.y <= TEXTURE_CM.1;
            (facing && on_slide).then_some((i, p, uv))
        })
        .collect()
}

/// Fifteen feature points: 5 heights × 3 directions over the lit side, nearest lit vertices.
fn pick_features(lit: &[Lit]) -> Vec<FeaturePoint> {
    let heights = [6.0, 13.0, 20.0, 27.0, 34.0];
    let angles = [-0.5f64, 0.15, 0.8];
    let mut out = Vec::new();
    for &h in &heights {
        for &a in &angles {
            let want = DVec3::new(a.sin(), 0.0, a.cos());
            let best = lit.iter().min_by(|x, y| {
                let score = |l: &Lit| {
                    (l.1.y - h).abs()
                        - 5.0 * DVec3::new(l.1.x, 0.0, l.1.z).normalize_or_zero().dot(want)
                };
                score(x).total_cmp(&score(y))
            });
            if let Some(&(_, position, uv)) = best {
                out.push(FeaturePoint { position, uv });
            }
        }
    }
    out
}

fn max_deviation(h: &ProjectiveH, lit: &[Lit]) -> f64 {
    lit.iter()
        .map(|(_, p, uv)| {
            h.uv(*p)
                .map_or(f64::INFINITY, |c| (c - *uv).abs().max_element())
        })
        .fold(0.0, f64::max)
}

fn print_table(features: &[FeaturePoint], h: &ProjectiveH, projector: &ProjectiveH) {
    println!("\nTABLE I. Texture coordinates of the scene model (cm)");
    println!(
        "{:>4}  {:>12} {:>12}  {:>12} {:>12}  {:>9}",
        "code", "calc X", "calc Y", "actual X", "actual Y", "|dev|"
    );
    for (k, f) in features.iter().enumerate() {
        let calc = h.uv(f.position).unwrap_or(DVec2::NAN);
        let actual = projector.uv(f.position).unwrap_or(DVec2::NAN);
        let dev = (calc - actual).abs().max_element();
        println!(
            "{:>4}  {:>12.6} {:>12.6}  {:>12.6} {:>12.6}  {:>9.1e}",
            k + 1,
            calc.x,
            calc.y,
            actual.x,
            actual.y,
            dev
        );
    }
}

/// Eq. 7 from three feature points, and eq. 8–9 from one, each against its construction.
fn reduced_forms(vase: &Lathe) -> Result<(), Box<dyn std::error::Error>> {
    // A projector on the z axis, 120 cm away, principal point at the slide's origin: exactly the
    // reduced form u = (h1 x + h4) / (h3 z + 1), v = (h2 y + h5) / (h3 z + 1).
    let truth = ReducedH {
        h: [0.5, -0.5, -1.0 / 120.0, 16.0, 22.0],
        plane: Plane::XY,
    };
    let front: Vec<(DVec3, DVec2)> = vase
        .mesh
        .positions
        .iter()
        .zip(&vase.mesh.normals)
        .filter(|(_, n)| n.z > 0.2)
        .filter_map(|(p, _)| truth.uv(p.as_dvec3()).map(|uv| (p.as_dvec3(), uv)))
        .collect();
    let pick = |y: f64, x: f64| {
        front
            .iter()
            .min_by(|a, b| {
                ((a.0.y - y).abs() + (a.0.x - x).abs())
                    .total_cmp(&((b.0.y - y).abs() + (b.0.x - x).abs()))
            })
            .map(|&(position, uv)| FeaturePoint { position, uv })
    };
    let three: Vec<FeaturePoint> = [(8.0, -6.0), (20.0, 8.0), (32.0, 0.0)]
        .iter()
        .filter_map(|&(y, x)| pick(y, x))
        .collect();
    let fit = fit_reduced(&three, Plane::XY)?;
    let dev = front
        .iter()
        .map(|(p, uv)| {
            fit.h
                .uv(*p)
                .map_or(f64::INFINITY, |c| (c - *uv).abs().max_element())
        })
        .fold(0.0, f64::max);
    println!("\nReduced form, eq. 7 (projector on the z axis), fitted from 3 feature points:");
    println!(
        "  h1..h5 = [{:.6}, {:.6}, {:.6}, {:.6}, {:.6}] (truth [0.5, -0.5, {:.6}, 16, 22]); max dev over {} front vertices {dev:.2e} cm",
        fit.h.h[0],
        fit.h.h[1],
        fit.h.h[2],
        fit.h.h[3],
        fit.h.h[4],
        -1.0 / 120.0,
        front.len()
    );
    // A 200 × 150 cm wall (z = 0) with a 32 × 24 cm tile laid from the point (10, 5): the
    // actual coordinate of (x, y) is ((x - 10) / 32, (y - 5) / 24), in tiles.
    let wall: Vec<DVec3> = (0..=20)
        .flat_map(|i| (0..=15).map(move |j| DVec3::new(i as f64 * 10.0, j as f64 * 10.0, 0.0)))
        .collect();
    let actual = |p: DVec3| DVec2::new((p.x - 10.0) / TEXTURE_CM.0, (p.y - 5.0) / TEXTURE_CM.1);
    let one = FeaturePoint {
        position: wall[37],
        uv: actual(wall[37]),
    };
    let h = from_single_feature(&one, DVec2::new(TEXTURE_CM.0, TEXTURE_CM.1), Plane::XY)?;
    let dev = wall
        .iter()
        .map(|p| {
            h.uv(*p)
                .map_or(f64::INFINITY, |c| (c - actual(*p)).abs().max_element())
        })
        .fold(0.0, f64::max);
    println!(
        "Eq. 8-9 (texture 32 x 24 cm, one feature point) on a 2 x 1.5 m wall: max dev over {} vertices {dev:.2e} tiles",
        wall.len()
    );
    Ok(())
}

/// Median over seeded trials of the max deviation after adding N(0, σ²) to the features.
fn noisy_max_deviation(features: &[FeaturePoint], lit: &[Lit], sigma: f64) -> f64 {
    let mut rng = Gaussian::new(0x5eed ^ sigma.to_bits());
    let mut devs: Vec<f64> = (0..TRIALS)
        .map(|_| {
            let noisy: Vec<FeaturePoint> = features
                .iter()
                .map(|f| FeaturePoint {
                    position: f.position + DVec3::new(rng.next(), rng.next(), rng.next()) * sigma,
                    uv: f.uv + DVec2::new(rng.next(), rng.next()) * sigma,
                })
                .collect();
            fit_general(&noisy).map_or(f64::INFINITY, |fit| max_deviation(&fit.h, lit))
        })
        .collect();
    devs.sort_by(f64::total_cmp);
    devs[TRIALS / 2]
}

/// Standard normal numbers by Box–Muller over SplitMix64.
struct Gaussian(u64);

impl Gaussian {
    fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn next(&mut self) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Rows needed by adaptive and uniform placement at the same chord error, for a few contours.
fn vertex_savings() -> Result<(), Box<dyn std::error::Error>> {
    let deg = |d: &[f32]| -> Vec<Vec2> {
        d.iter()
            .map(|a| Vec2::new(a.to_radians().cos().max(0.0), a.to_radians().sin()))
            .collect()
    };
    let even: Vec<f32> = (0..=10).map(|i| -90.0 + 18.0 * i as f32).collect();
    let drawn = [
        -90.0, -80.0, -65.0, -40.0, -10.0, 15.0, 30.0, 40.0, 55.0, 75.0, 90.0,
    ];
    let scaled = |pts: &[(f32, f32)], s: f32| -> Vec<Vec2> {
        pts.iter().map(|&(x, y)| Vec2::new(x * s, y * s)).collect()
    };
    let goblet = [
        (0.0, 0.0),
        (4.0, 0.2),
        (4.2, 0.6),
        (1.0, 1.5),
        (0.6, 6.0),
        (1.0, 8.0),
        (4.5, 10.0),
        (5.0, 14.0),
    ];
    let bottle = [
        (0.0, 0.0),
        (3.5, 0.0),
        (3.6, 0.5),
        (3.6, 15.0),
        (3.0, 18.0),
        (1.2, 21.0),
        (1.2, 25.0),
        (1.4, 25.5),
    ];
    let cases: Vec<(&str, BSpline<Vec2>, f32)> = vec![
        (
            "sphere, evenly drawn (r 1)",
            BSpline::interpolate(&deg(&even), Some((Vec2::X, -Vec2::X)))?,
            1.0,
        ),
        (
            "sphere, unevenly drawn (r 1)",
            BSpline::interpolate(&deg(&drawn), Some((Vec2::X, -Vec2::X)))?,
            1.0,
        ),
        (
            "vase (40 cm)",
            BSpline::interpolate(
                &scaled(&VASE_CONTOUR, 1.0),
                Some((Vec2::X, Vec2::new(1.0, 1.0))),
            )?,
            40.0,
        ),
        (
            "goblet (14 cm)",
            BSpline::interpolate(&scaled(&goblet, 1.0), None)?,
            14.0,
        ),
        (
            "bottle (25.5 cm)",
            BSpline::interpolate(&scaled(&bottle, 1.0), None)?,
            25.5,
        ),
    ];
    let segments = 32;
    println!(
        "\nVertex savings of adaptive rows (eq. 4) over uniform rows at equal max chord error"
    );
    println!(
        "({segments} segments, so vertices = rows x {}; uniform = fewest even rows meeting the error)",
        segments + 1
    );
    println!(
        "{:<30} {:>11}  {:>9} {:>9}  {:>9} {:>9}  {:>7}",
        "contour", "max error", "adapt rows", "unif rows", "adapt vtx", "unif vtx", "saved"
    );
    for (name, spline, size) in &cases {
        for rel in [1e-2f32, 1e-3, 1e-4] {
            let tol = rel * size;
            let a = adaptive_rows(spline, tol)?.len();
            let u = uniform_rows_for(spline, tol)? as usize + 1;
            let (av, uv) = (a * (segments + 1), u * (segments + 1));
            let saved = 100.0 * (1.0 - av as f64 / uv as f64);
            println!("{name:<30} {tol:>11.4}  {a:>10} {u:>9}  {av:>9} {uv:>9}  {saved:>6.1}%");
        }
    }
    Ok(())
}
