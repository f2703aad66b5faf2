use super::svd::Svd;
use super::*;

/// A deterministic generator of numbers in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A projector: focal length, rotation about y then x, centre — as a 3×4 matrix.
fn projector() -> ProjectiveH {
    let (f, cx, cy) = (40.0, 16.0, 12.0);
    let (ya, xa): (f64, f64) = (0.3, -0.2);
    let r = glam::DMat3::from_rotation_x(xa) * glam::DMat3::from_rotation_y(ya);
    let centre = DVec3::new(3.0, 20.0, 80.0);
    let t = -(r * centre);
    let k = glam::DMat3::from_cols(
        DVec3::new(f, 0.0, 0.0),
        DVec3::new(0.0, -f, 0.0),
        DVec3::new(cx, cy, 1.0),
    );
    // The camera looks down -z: flip z so w > 0 in front.
    let flip = glam::DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
    let kr = k * flip * r;
    let kt = k * flip * t;
    let row = |i: usize| [kr.row(i).x, kr.row(i).y, kr.row(i).z, kt[i]];
    ProjectiveH {
        rows: [row(0), row(1), row(2)],
    }
}

/// Points on a bumpy surface (not coplanar) with their true texture coordinates.
fn surface_points(n: usize, truth: &ProjectiveH, seed: u64) -> Vec<FeaturePoint> {
    let mut rng = Lcg(seed);
    (0..n)
        .map(|_| {
            let (a, y) = (rng.next() * 1.2, 20.0 + 15.0 * rng.next());
            let r = 12.0 + 3.0 * (y * 0.2).sin();
            let position = DVec3::new(r * a.sin(), y, r * a.cos());
            FeaturePoint {
                position,
                uv: truth.uv(position).unwrap(),
            }
        })
        .collect()
}

#[test]
fn general_fit_from_exact_correspondences_reproduces_all_uvs() {
    let truth = projector();
    let features = surface_points(15, &truth, 7);
    let fit = fit_general(&features).unwrap();
    assert!(fit.max < 1e-9, "{}", fit.max);
    // Held-out points of the same surface, never seen by the fit.
    for check in surface_points(500, &truth, 99) {
        let uv = fit.h.uv(check.position).unwrap();
        assert!(
            (uv - check.uv).abs().max_element() < 1e-6,
            "{uv} vs {}",
            check.uv
        );
    }
    // Many points cost little: the rotations run on the 12 x 12 triangle of a QR.
    let many = fit_general(&surface_points(5000, &truth, 13)).unwrap();
    assert!(many.max < 1e-9);
    // The matrix itself equals the truth up to scale.
    let scale = fit.h.rows[2][3] / truth.rows[2][3];
    for r in 0..3 {
        for c in 0..4 {
            let want = truth.rows[r][c] * scale;
            assert!((fit.h.rows[r][c] - want).abs() < 1e-9 * (1.0 + want.abs()));
        }
    }
}

#[test]
fn noise_shows_up_in_the_residuals() {
    let truth = projector();
    let mut rng = Lcg(3);
    let noisy: Vec<FeaturePoint> = surface_points(15, &truth, 7)
        .into_iter()
        .map(|f| FeaturePoint {
            uv: f.uv + DVec2::new(rng.next(), rng.next()) * 0.05,
            ..f
        })
        .collect();
    let fit = fit_general(&noisy).unwrap();
    assert_eq!(fit.residuals.len(), 15);
    assert!(fit.max > 1e-3 && fit.max < 0.1 && fit.rms <= fit.max);
}

#[test]
fn reduced_fit_recovers_h1_to_h5_and_handles_flat_patches() {
    let truth = ReducedH {
        h: [0.031, -0.042, 0.004, 0.5, 0.25],
        plane: Plane::YZ,
    };
    let mut rng = Lcg(11);
    let pts: Vec<FeaturePoint> = (0..6)
        .map(|_| {
            let position = DVec3::new(2.0 * rng.next(), 10.0 * rng.next(), 10.0 * rng.next());
            FeaturePoint {
                position,
                uv: truth.uv(position).unwrap(),
            }
        })
        .collect();
    let fit = fit_reduced(&pts, Plane::YZ).unwrap();
    for k in 0..5 {
        assert!((fit.h.h[k] - truth.h[k]).abs() < 1e-9, "{:?}", fit.h.h);
    }
    // All at one depth: h3 cannot be fixed and is set to 0; the mapping is still exact.
    let flat_truth = ReducedH {
        h: [0.1, 0.2, 0.0, 0.3, 0.4],
        plane: Plane::XY,
    };
    let flat: Vec<FeaturePoint> = [(0.0, 0.0), (3.0, 1.0)]
        .iter()
        .map(|&(x, y)| {
            let position = DVec3::new(x, y, 5.0);
            FeaturePoint {
                position,
                uv: flat_truth.uv(position).unwrap(),
            }
        })
        .collect();
    let fit = fit_reduced(&flat, Plane::XY).unwrap();
    assert!(fit.max < 1e-12 && fit.h.h[2] == 0.0);
    assert!(
        (fit.h.uv(DVec3::new(7.0, -2.0, 5.0)).unwrap()
            - flat_truth.uv(DVec3::new(7.0, -2.0, 5.0)).unwrap())
        .length()
            < 1e-12
    );
}

#[test]
fn single_feature_places_a_texture_of_known_world_size() {
    let f = FeaturePoint {
        position: DVec3::new(1.0, 2.0, 3.0),
        uv: DVec2::new(0.2, 0.7),
    };
    let h = from_single_feature(&f, DVec2::new(0.5, 2.0), Plane::ZX).unwrap();
    assert!((h.uv(f.position).unwrap() - f.uv).length() < 1e-12);
    // One texture width along x (the ZX plane's first axis) is one repeat of u.
    let moved = h.uv(f.position + DVec3::new(0.5, 7.0, 2.0)).unwrap();
    assert!((moved - (f.uv + DVec2::new(1.0, 1.0))).length() < 1e-12);
    assert_eq!(
        from_single_feature(&f, DVec2::new(0.0, 1.0), Plane::XY),
        Err(ProjectiveError::BadTextureSize)
    );
}

#[test]
fn degenerate_feature_points_give_clear_errors() {
    let truth = projector();
    let on_line: Vec<FeaturePoint> = (0..8)
        .map(|i| {
            let position = DVec3::new(1.0, 2.0, 3.0) * i as f64 + DVec3::new(0.0, 20.0, 0.0);
            FeaturePoint {
                position,
                uv: truth.uv(position).unwrap(),
            }
        })
        .collect();
    let e = fit_general(&on_line).unwrap_err();
    assert_eq!(e, ProjectiveError::Collinear);
    assert!(e.to_string().contains("collinear"));
    let mut rng = Lcg(5);
    let on_plane: Vec<FeaturePoint> = (0..10)
        .map(|_| {
            let position = DVec3::new(10.0 * rng.next(), 20.0 + 10.0 * rng.next(), 4.0);
            FeaturePoint {
                position,
                uv: truth.uv(position).unwrap(),
            }
        })
        .collect();
    assert_eq!(
        fit_general(&on_plane).unwrap_err(),
        ProjectiveError::Coplanar
    );
    // The same flat points are fine for the reduced form, which is made for patches.
    assert!(fit_reduced(&on_plane, Plane::XY).is_ok());
    assert!(matches!(
        fit_general(&on_plane[..5]),
        Err(ProjectiveError::TooFewPoints {
            needed: 6,
            got: 5,
            ..
        })
    ));
    assert!(matches!(
        fit_reduced(&on_line[..1], Plane::XY),
        Err(ProjectiveError::TooFewPoints { .. })
    ));
    let mut nan = surface_points(8, &truth, 1);
    nan[4].uv.y = f64::NAN;
    assert_eq!(
        fit_general(&nan).unwrap_err(),
        ProjectiveError::NonFinite(4)
    );
    let mut same_uv = surface_points(8, &truth, 1);
    for (i, f) in same_uv.iter_mut().enumerate() {
        f.uv = DVec2::new(i as f64, 2.0 * i as f64);
    }
    assert!(matches!(
        fit_general(&same_uv),
        Err(ProjectiveError::Degenerate(_))
    ));
    // A row of points along one in-plane axis cannot fix the other axis' scale.
    let row: Vec<FeaturePoint> = (0..4)
        .map(|i| FeaturePoint {
            position: DVec3::new(i as f64, 1.0, i as f64 * 0.5),
            uv: DVec2::new(i as f64, 0.0),
        })
        .collect();
    assert!(matches!(
        fit_reduced(&row, Plane::XY),
        Err(ProjectiveError::Degenerate(_))
    ));
}

#[test]
fn points_on_the_focal_plane_are_reported() {
    let h = ProjectiveH {
        rows: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
    };
    assert_eq!(
        h.uvs(&[Vec3::new(1.0, 1.0, 2.0), Vec3::new(1.0, 1.0, 0.0)]),
        Err(ProjectiveError::AtInfinity(1))
    );
    assert_eq!(
        h.uvs(&[Vec3::new(2.0, 4.0, 2.0)]).unwrap(),
        vec![Vec2::new(1.0, 2.0)]
    );
}

#[test]
fn jacobi_svd_factors_a_matrix() {
    let mut rng = Lcg(42);
    let (m, n) = (7, 4);
    let a: Vec<f64> = (0..m * n).map(|_| rng.next()).collect();
    let direct = Svd::jacobi(&a, m, n);
    let svd = Svd::new(&a, m, n); // through QR
    assert!(svd.values.windows(2).all(|w| w[0] >= w[1]));
    for i in 0..n {
        assert!((svd.values[i] - direct.values[i]).abs() < 1e-12);
        // |A v_i| = σ_i on the original matrix, and V is orthonormal.
        let av: Vec<f64> = (0..m)
            .map(|r| (0..n).map(|c| a[r * n + c] * svd.v[c * n + i]).sum())
            .collect();
        assert!((av.iter().map(|x| x * x).sum::<f64>().sqrt() - svd.values[i]).abs() < 1e-12);
        for j in 0..n {
            let vv: f64 = (0..n).map(|r| svd.v[r * n + i] * svd.v[r * n + j]).sum();
            let uu: f64 = (0..m)
                .map(|r| direct.av[r * n + i] * direct.av[r * n + j])
                .sum();
            let eye = if i == j { 1.0 } else { 0.0 };
            assert!((vv - eye).abs() < 1e-12);
            assert!((uu - eye * direct.values[i].powi(2)).abs() < 1e-12);
        }
    }
    // A V Vᵀ = A for the direct factorisation.
    for r in 0..m {
        for c in 0..n {
            let back: f64 = (0..n)
                .map(|k| direct.av[r * n + k] * direct.v[c * n + k])
                .sum();
            assert!((back - a[r * n + c]).abs() < 1e-12);
        }
    }
    // Least squares through QR matches the normal equations' answer.
    let b: Vec<f64> = (0..m).map(|_| rng.next()).collect();
    let (_, x) = Svd::least_squares(&a, m, n, &b);
    for c in 0..n {
        // Aᵀ (A x - b) = 0.
        let g: f64 = (0..m)
            .map(|r| a[r * n + c] * ((0..n).map(|k| a[r * n + k] * x[k]).sum::<f64>() - b[r]))
            .sum();
        assert!(g.abs() < 1e-12, "{g}");
    }
    let diag = [3.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0];
    assert_eq!(Svd::new(&diag, 3, 3).values, vec![5.0, 3.0, 1.0]);
}
