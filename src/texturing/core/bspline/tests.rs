use super::*;

fn wavy(end: EndCondition) -> BSpline<Vec2> {
    let pts = (0..9)
        .map(|i| {
            let x = i as f32 * 0.7;
            Vec2::new(x, (x * 1.3).sin() * 2.0 + 0.1 * x * x)
        })
        .collect();
    BSpline::new(pts, end).unwrap()
}

#[test]
fn basis_is_a_partition_of_unity_for_every_end_condition() {
    for end in [
        EndCondition::Open,
        EndCondition::Clamped,
        EndCondition::Closed,
    ] {
        let s = wavy(end);
        for k in 0..=200 {
            let u = k as f32 / 200.0 * s.pieces() as f32;
            let (span, u) = s.locate(u);
            let [n, d, dd] = basis_derivatives(&s.knots, span, u);
            assert!((n.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{end:?} u={u}");
            assert!(n.iter().all(|v| *v >= -1e-6));
            assert!(d.iter().sum::<f32>().abs() < 1e-4);
            assert!(dd.iter().sum::<f32>().abs() < 1e-3);
        }
    }
}

#[test]
fn open_knots_reduce_to_the_uniform_basis_of_eq_2() {
    let s = wavy(EndCondition::Open);
    for k in 0..=20 {
        let t = k as f32 / 20.0;
        let (span, u) = s.locate(2.0 + t.min(0.9999));
        let n = basis_derivatives(&s.knots, span, u)[0];
        let e = uniform_basis(t.min(0.9999));
        for j in 0..4 {
            assert!((n[j] - e[j]).abs() < 1e-5);
        }
    }
}

#[test]
fn derivatives_match_finite_differences() {
    for end in [
        EndCondition::Open,
        EndCondition::Clamped,
        EndCondition::Closed,
    ] {
        let s = wavy(end);
        let h = 1e-3;
        for k in 1..40 {
            // Stay off the knots, where the second derivative jumps.
            let u = k as f32 / 40.0 * s.pieces() as f32 + 0.013;
            if u + h > s.pieces() as f32 || (u - u.round()).abs() < 2.0 * h {
                continue;
            }
            let [_, d, dd] = s.derivatives(u);
            let fd = (s.position(u + h) - s.position(u - h)) / (2.0 * h);
            let fdd = (s.derivative(u + h) - s.derivative(u - h)) / (2.0 * h);
            assert!(
                (d - fd).length() <= 2e-3 * (1.0 + d.length()),
                "{end:?} {u} {d} {fd}"
            );
            assert!(
                (dd - fdd).length() <= 2e-2 * (1.0 + dd.length()),
                "{end:?} {u} {dd} {fdd}"
            );
        }
    }
}

#[test]
fn clamped_ends_hit_the_end_control_points_and_closed_curves_close() {
    let c = wavy(EndCondition::Clamped);
    let pts = c.control_points();
    assert!(c.position(0.0).distance(pts[0]) < 1e-5);
    assert!(c.position(c.pieces() as f32).distance(pts[pts.len() - 1]) < 1e-4);
    let tangent = c.derivative(0.0).normalize();
    assert!(tangent.distance((pts[1] - pts[0]).normalize()) < 1e-5);
    let z = wavy(EndCondition::Closed);
    let [p0, d0, dd0] = z.derivatives(0.0);
    let [p1, d1, dd1] = z.derivatives(z.pieces() as f32);
    assert!(p0.distance(p1) < 1e-4 && d0.distance(d1) < 1e-3 && dd0.distance(dd1) < 1e-2);
}

#[test]
fn arc_length_matches_a_fine_polyline_and_inverts() {
    let s = wavy(EndCondition::Clamped);
    let n = 20_000;
    let poly: f32 = (0..n)
        .map(|k| {
            let a = k as f32 / n as f32 * s.pieces() as f32;
            let b = (k + 1) as f32 / n as f32 * s.pieces() as f32;
            s.position(a).distance(s.position(b))
        })
        .sum();
    let len = s.arc_length();
    assert!((len - poly).abs() < 1e-3 * len, "{len} vs {poly}");
    for frac in [0.1, 0.37, 0.5, 0.93] {
        let u = s.parameter_at_length(frac * len);
        assert!((s.arc_length_between(0.0, u) - frac * len).abs() < 1e-4 * len);
    }
}

#[test]
fn curvature_of_a_3d_helix_like_curve_is_positive_and_of_a_line_zero() {
    let line: Vec<Vec3> = (0..5).map(|i| Vec3::splat(i as f32)).collect();
    let l = BSpline::new(line, EndCondition::Open).unwrap();
    assert!(l.curvature(0.7) < 1e-4);
    let helix: Vec<Vec3> = (0..24)
        .map(|i| {
            let a = i as f32 * 0.5;
            Vec3::new(a.cos(), a.sin(), 0.1 * a)
        })
        .collect();
    let h = BSpline::new(helix, EndCondition::Open).unwrap();
    // The control polygon of a helix with 0.5 rad steps yields a curve of radius ~0.92.
    let k = h.curvature(10.0);
    assert!(k > 0.9 && k < 1.2, "{k}");
}

#[test]
fn interpolation_passes_through_the_data_with_both_end_conditions() {
    let data: Vec<Vec2> = (0..7)
        .map(|i| {
            let a = i as f32 / 6.0 * std::f32::consts::PI - std::f32::consts::FRAC_PI_2;
            Vec2::new(a.cos(), a.sin())
        })
        .collect();
    let natural = BSpline::interpolate(&data, None).unwrap();
    let tangent = BSpline::interpolate(&data, Some((Vec2::X, -Vec2::X))).unwrap();
    for s in [&natural, &tangent] {
        for (i, d) in data.iter().enumerate() {
            assert!(s.position(i as f32).distance(*d) < 1e-5);
        }
    }
    assert!(natural.second_derivative(0.0).length() < 1e-4);
    assert!(tangent.derivative(0.0).normalize().distance(Vec2::X) < 1e-5);
    // With the right end tangents, the spline hugs the circle between the data points.
    let worst = (0..=600)
        .map(|k| (tangent.position(k as f32 / 100.0).length() - 1.0).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 2e-3, "{worst}");
}

#[test]
fn bad_input_gives_clear_errors() {
    let same = vec![Vec2::ONE; 5];
    let e = BSpline::new(same.clone(), EndCondition::Clamped).unwrap_err();
    assert_eq!(e, BSplineError::ZeroLength { count: 5 });
    assert!(e.to_string().contains("zero-length contour"));
    assert!(matches!(
        BSpline::interpolate(&same, None),
        Err(BSplineError::ZeroLength { .. })
    ));
    let few = vec![Vec2::ZERO, Vec2::X, Vec2::Y];
    assert!(matches!(
        BSpline::new(few, EndCondition::Open),
        Err(BSplineError::TooFewPoints {
            needed: 4,
            got: 3,
            ..
        })
    ));
    let nan = vec![Vec2::ZERO, Vec2::X, Vec2::new(f32::NAN, 0.0), Vec2::Y];
    assert_eq!(
        BSpline::new(nan, EndCondition::Open),
        Err(BSplineError::NonFinite { index: 2 })
    );
    assert!(BSpline::interpolate(&[Vec2::X], None).is_err());
    // Evaluation never panics, even off the domain or at NaN.
    let s = wavy(EndCondition::Open);
    for u in [-5.0, f32::NAN, 1e9, f32::INFINITY] {
        assert!(s.position(u).is_finite());
    }
}
