use super::*;

fn brute_nearest(p: Vec3, tris: &[[Vec3; 3]]) -> f32 {
    tris.iter()
        .map(|t| point_triangle_distance2(p, t))
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn bvh_agrees_with_brute_force() {
    let mut rng = Rng::new(3);
    let mut r = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
    let tris: Vec<[Vec3; 3]> = (0..300).map(|_| [r(), r(), r()]).collect();
    let bvh = Bvh::from_triangles(tris.clone());
    for _ in 0..200 {
        let p = r() * 1.5 - Vec3::splat(2.0);
        let (d, q) = bvh.nearest(p).unwrap();
        let want = brute_nearest(p, &tris);
        assert!((d - want).abs() <= 1e-4 * want.max(1.0), "{d} vs {want}");
        assert!((p.distance_squared(q) - d).abs() < 1e-3);
    }
}

#[test]
fn closest_point_regions() {
    let t = [
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
    ];
    assert_eq!(
        closest_on_triangle(Vec3::new(-1.0, -1.0, 3.0), &t),
        Vec3::ZERO
    );
    assert_eq!(closest_on_triangle(Vec3::new(1.0, -3.0, 0.0), &t), Vec3::X);
    let q = closest_on_triangle(Vec3::new(2.0, 2.0, 0.0), &t);
    assert!((q - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6, "{q}");
    let q = closest_on_triangle(Vec3::new(0.5, 0.5, -4.0), &t);
    assert!((q - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
    // Degenerate triangles: three points on a line, and one point three times.
    let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
    let q = closest_on_triangle(Vec3::new(1.5, 1.0, 0.0), &line);
    assert!((q - Vec3::new(1.5, 0.0, 0.0)).length() < 1e-6, "{q}");
    let dot = [Vec3::ONE; 3];
    assert_eq!(
        point_triangle_distance2(Vec3::new(1.0, 1.0, 3.0), &dot),
        4.0
    );
}

#[test]
fn identical_meshes_have_zero_distance_and_sampling_is_deterministic() {
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let idx = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let o = SampleOptions::default();
    let d = surface_distance((&p, &idx), (&p, &idx), &o);
    assert!(d.hausdorff < 1e-6, "{d:?}");
    assert_eq!(
        sample_surface(&p, &idx, 500, 1),
        sample_surface(&p, &idx, 500, 1)
    );
    let one = SampleOptions { threads: 1, ..o };
    let shifted: Vec<Vec3> = p.iter().map(|v| *v * 1.1).collect();
    let d1 = surface_distance((&p, &idx), (&shifted, &idx), &one);
    let d2 = surface_distance(
        (&p, &idx),
        (&shifted, &idx),
        &SampleOptions { threads: 3, ..o },
    );
    assert_eq!(d1, d2, "thread count must not change the result");
}

#[test]
fn sampling_is_area_weighted() {
    // A big and a small triangle: samples land in proportion to area.
    let p = [
        Vec3::ZERO,
        Vec3::new(10.0, 0.0, 0.0),
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::new(20.0, 0.0, 0.0),
        Vec3::new(21.0, 0.0, 0.0),
        Vec3::new(20.0, 1.0, 0.0),
    ];
    let s = sample_surface(&p, &[0, 1, 2, 3, 4, 5], 10_100, 9);
    let small = s[..10_100].iter().filter(|q| q.x >= 20.0).count();
    assert!((90..=110).contains(&small), "{small}");
}

#[test]
fn missing_border_is_infinitely_far() {
    let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let closed = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let open = [0, 2, 1];
    let o = SampleOptions::default();
    assert_eq!(boundary_hausdorff((&p, &closed), (&p, &closed), &o).0, 0.0);
    assert!(
        boundary_hausdorff((&p, &open), (&p, &closed), &o)
            .0
            .is_infinite()
    );
}
