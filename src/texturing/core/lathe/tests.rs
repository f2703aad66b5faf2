use core::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Affine3A, Vec3, Vec4};

use super::*;

/// An exact half circle of radius `r` from the south to the north pole.
struct HalfCircle {
    r: f32,
}

impl Profile for HalfCircle {
    fn domain(&self) -> (f32, f32) {
        (-FRAC_PI_2, FRAC_PI_2)
    }
    fn point(&self, u: f32) -> Vec2 {
        Vec2::new(u.cos(), u.sin()) * self.r
    }
    fn derivative(&self, u: f32) -> Vec2 {
        Vec2::new(-u.sin(), u.cos()) * self.r
    }
    fn curvature(&self, _: f32) -> f32 {
        1.0 / self.r
    }
}

struct Constant;

impl Profile for Constant {
    fn domain(&self) -> (f32, f32) {
        (0.0, 1.0)
    }
    fn point(&self, _: f32) -> Vec2 {
        Vec2::new(1.0, 2.0)
    }
    fn derivative(&self, _: f32) -> Vec2 {
        Vec2::ZERO
    }
    fn curvature(&self, _: f32) -> f32 {
        0.0
    }
}

/// A B-spline through unevenly spaced points of a unit half circle, as a user would draw it.
fn drawn_circle() -> BSpline<Vec2> {
    let degrees = [
        -90.0f32, -80.0, -65.0, -40.0, -10.0, 15.0, 30.0, 40.0, 55.0, 75.0, 90.0,
    ];
    let data: Vec<Vec2> = degrees
        .iter()
        .map(|d| Vec2::new(d.to_radians().cos().max(0.0), d.to_radians().sin()))
        .collect();
    BSpline::interpolate(&data, Some((Vec2::X, -Vec2::X))).unwrap()
}

fn vase() -> BSpline<Vec2> {
    let pts = [
        (0.0, 0.0),
        (0.35, 0.02),
        (0.5, 0.3),
        (0.3, 0.8),
        (0.22, 1.0),
        (0.32, 1.12),
    ];
    let data: Vec<Vec2> = pts.iter().map(|(x, y)| Vec2::new(*x, *y)).collect();
    BSpline::interpolate(&data, Some((Vec2::X, Vec2::new(1.0, 0.3)))).unwrap()
}

fn settings(max_deviation: f32, segments: u32) -> LatheSettings {
    LatheSettings {
        segments,
        rows: Rows::Adaptive { max_deviation },
        ..Default::default()
    }
}

/// Largest distance from the sphere of radius `r` over a fine barycentric sampling of the mesh.
fn sphere_deviation(mesh: &MeshData, r: f32) -> f32 {
    let mut worst = 0.0f32;
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
        for i in 0..=12 {
            for j in 0..=12 - i {
                let (x, y) = (i as f32 / 12.0, j as f32 / 12.0);
                let q = a + (b - a) * x + (c - a) * y;
                worst = worst.max((q.length() - r).abs());
            }
        }
    }
    worst
}

/// Checks winding, normals, tangents and handedness of every triangle against its UVs.
fn check_frames(mesh: &MeshData) {
    assert!(mesh.is_surface());
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
        let (e1, e2) = (
            mesh.positions[b] - mesh.positions[a],
            mesh.positions[c] - mesh.positions[a],
        );
        let face = e1.cross(e2);
        assert!(face.length() > 0.0, "degenerate triangle {t:?}");
        let (d1, d2) = (mesh.uvs[b] - mesh.uvs[a], mesh.uvs[c] - mesh.uvs[a]);
        let det = d1.perp_dot(d2);
        // dP/dv from the triangle's positions and UVs.
        let dp_dv = (e2 * d1.x - e1 * d2.x) / det;
        for v in [a, b, c] {
            let (n, tan) = (mesh.normals[v], mesh.tangents[v]);
            assert!(
                face.dot(n) > 0.0,
                "winding disagrees with the normal at {v}"
            );
            assert!(
                (n.length() - 1.0).abs() < 1e-4 && (tan.truncate().length() - 1.0).abs() < 1e-4
            );
            assert!(n.dot(tan.truncate()).abs() < 1e-4);
            if det.abs() > 1e-9 && dp_dv.length() > 1e-6 {
                let bitangent = n.cross(tan.truncate()) * tan.w;
                assert!(bitangent.dot(-dp_dv) > 0.0, "handedness at {v}");
            }
        }
    }
}

#[test]
fn lathe_of_a_circle_matches_the_sphere_within_the_tolerance() {
    let (r, tol) = (2.0, 2e-3);
    let segments = segments_for(r, TAU, tol);
    let out = lathe(&HalfCircle { r }, &settings(tol, segments)).unwrap();
    assert!(out.profile_error <= tol && out.around_error <= tol);
    for (p, n) in out.mesh.positions.iter().zip(&out.mesh.normals) {
        assert!((p.length() - r).abs() < 1e-5);
        assert!(n.distance(*p / r) < 1e-3);
    }
    let dev = sphere_deviation(&out.mesh, r);
    assert!(dev <= out.profile_error + out.around_error + 1e-5, "{dev}");
    assert!(dev > 0.5 * tol, "the bound should be nearly used: {dev}");
    check_frames(&out.mesh);
    // Two poles: each drops one triangle per segment.
    let quads = (out.rows.len() - 1) * segments as usize;
    assert_eq!(out.mesh.triangle_count(), 2 * quads - 2 * segments as usize);
}

#[test]
fn adaptive_rows_need_fewer_vertices_than_uniform_rows_for_the_same_error() {
    for (name, profile) in [("drawn circle", drawn_circle()), ("vase", vase())] {
        for tol in [1e-2, 1e-3] {
            let adaptive = adaptive_rows(&profile, tol).unwrap();
            let uniform = uniform_rows_for(&profile, tol).unwrap() as usize + 1;
            assert!(profile_error(&profile, &adaptive) <= tol);
            assert!(
                adaptive.len() < uniform,
                "{name} {tol}: {} vs {uniform}",
                adaptive.len()
            );
        }
    }
    // The drawn circle's mesh is still a sphere within tolerance plus the spline's own error.
    let profile = drawn_circle();
    let spline_error = (0..=4000)
        .map(|k| (profile.position(k as f32 / 4000.0 * 10.0).length() - 1.0).abs())
        .fold(0.0f32, f32::max);
    assert!(spline_error < 5e-3, "{spline_error}");
    let tol = 1e-3;
    let out = lathe(&profile, &settings(tol, segments_for(1.0, TAU, tol))).unwrap();
    let dev = sphere_deviation(&out.mesh, 1.0);
    assert!(dev <= tol + out.around_error + spline_error + 1e-5, "{dev}");
    check_frames(&out.mesh);
}

#[test]
fn rows_are_denser_where_the_contour_bends() {
    let profile = vase();
    let rows = adaptive_rows(&profile, 1e-3).unwrap();
    let steps: Vec<(f32, f32)> = rows
        .windows(2)
        .map(|w| {
            (
                profile.curvature(0.5 * (w[0] + w[1])),
                profile.arc_length_between(w[0], w[1]),
            )
        })
        .collect();
    let (bent, flat) = steps.iter().fold((f32::MAX, 0.0f32), |(b, f), (k, len)| {
        if *k > 5.0 {
            (b.min(*len), f)
        } else if *k < 1.0 {
            (b, f.max(*len))
        } else {
            (b, f)
        }
    });
    assert!(bent < flat, "steps in bends {bent} vs flat parts {flat}");
}

#[test]
fn open_cylinder_gets_outward_caps_and_a_closed_volume() {
    let line = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 2.0)], None).unwrap();
    let n = 24;
    let out = lathe(&line, &settings(1e-3, n)).unwrap();
    assert_eq!(out.rows.len(), 2);
    check_frames(&out.mesh);
    let volume: f32 = out
        .mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| out.mesh.positions[t[k] as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    let prism = 0.5 * n as f32 * (TAU / n as f32).sin() * 2.0;
    assert!((volume - prism).abs() < 1e-4, "{volume} vs {prism}");
    let caps = out.mesh.normals.iter().filter(|v| v.y.abs() > 0.99).count();
    assert_eq!(caps, 2 * (n as usize + 2));
    assert!(
        out.mesh.tangents.iter().all(|t| t.w == 1.0),
        "unmirrored everywhere"
    );
}

#[test]
fn partial_and_reversed_sweeps_keep_outward_faces() {
    for sweep in [PI, -PI, -TAU] {
        let s = LatheSettings {
            sweep,
            start_angle: 0.3,
            ..settings(1e-3, 16)
        };
        let out = lathe(&vase(), &s).unwrap();
        check_frames(&out.mesh);
    }
}

#[test]
fn uniform_rows_and_texture_scales() {
    let s = LatheSettings {
        rows: Rows::Uniform(10),
        u_repeats: 3.0,
        v_length: Some(0.25),
        caps: false,
        ..settings(1e-3, 8)
    };
    let line = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)], None).unwrap();
    let out = lathe(&line, &s).unwrap();
    assert_eq!(out.rows.len(), 11);
    let (umax, vmax) = out
        .mesh
        .uvs
        .iter()
        .fold((0.0f32, 0.0f32), |(u, v), t| (u.max(t.x), v.max(t.y)));
    assert!(
        (umax - 3.0).abs() < 1e-5 && (vmax - 4.0).abs() < 1e-4,
        "{umax} {vmax}"
    );
}

#[test]
fn bad_contours_and_settings_give_clear_errors() {
    let s = settings(1e-3, 16);
    let e = lathe(&Constant, &s).unwrap_err();
    assert_eq!(e, LatheError::ZeroLength);
    assert!(e.to_string().contains("zero-length contour"));
    let crossing =
        BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(-1.0, 1.0)], None).unwrap();
    assert!(matches!(
        lathe(&crossing, &s),
        Err(LatheError::CrossesAxis { .. })
    ));
    let on_axis = BSpline::interpolate(&[Vec2::ZERO, Vec2::Y], None).unwrap();
    assert!(matches!(
        lathe(&on_axis, &s),
        Err(LatheError::OnAxis { .. })
    ));
    let p = vase();
    for bad in [
        LatheSettings {
            segments: 2,
            ..s.clone()
        },
        LatheSettings {
            sweep: 0.0,
            ..s.clone()
        },
        LatheSettings {
            sweep: f32::NAN,
            ..s.clone()
        },
        LatheSettings {
            v_length: Some(0.0),
            ..s.clone()
        },
        settings(0.0, 16),
        settings(f32::NAN, 16),
        LatheSettings {
            rows: Rows::Uniform(0),
            ..s.clone()
        },
    ] {
        assert!(
            matches!(lathe(&p, &bad), Err(LatheError::Setting(_))),
            "{bad:?}"
        );
    }
    let huge = LatheSettings {
        rows: Rows::Uniform(60_000),
        segments: 16_000,
        ..s.clone()
    };
    assert!(matches!(lathe(&p, &huge), Err(LatheError::TooLarge { .. })));
    assert!(matches!(
        adaptive_rows(&p, 1e-8),
        Err(LatheError::Setting(_))
    ));
}

#[test]
fn transform_and_append_keep_meshes_consistent() {
    let mut a = lathe(&vase(), &settings(1e-2, 8)).unwrap().mesh;
    let mut b = a.clone();
    b.set_color(Vec4::new(1.0, 0.0, 0.0, 1.0));
    b.transform(Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
    check_frames(&b);
    a.append(&b);
    assert!(a.is_surface());
    assert_eq!(a.colors.len(), a.vertex_count());
    assert_eq!(a.colors[0], Vec4::ONE);
}
