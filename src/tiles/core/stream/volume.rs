//! Bounding volumes in ECEF f64 with CesiumJS' definitions (`TileOrientedBoundingBox`,
//! `TileBoundingSphere`, `TileBoundingRegion`): the distance from the camera (0 inside) and the
//! test against the frustum's planes. Matching these definitions is what makes the traversal
//! pick the same tiles as Cesium; a region's distance is Cesium's approximation, not the exact
//! one.

use glam::{DMat3, DMat4, DVec3};

use super::ellipsoid::{self, Cartographic};

/// Where a volume lies relative to a plane or a frustum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intersect {
    /// Entirely on the outer side.
    Outside,
    /// Crosses it.
    Intersecting,
    /// Entirely inside.
    Inside,
}

/// A plane `normal · x + d = 0`, inside where positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal, pointing inside.
    pub normal: DVec3,
    /// Offset.
    pub d: f64,
}

impl Plane {
    /// The plane through `point` with `normal`.
    pub fn from_point_normal(point: DVec3, normal: DVec3) -> Self {
        Self {
            normal,
            d: -normal.dot(point),
        }
    }

    /// Signed distance of a point.
    pub fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p) + self.d
    }
}

/// An oriented box: centre and half axes (the columns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre, ECEF.
    pub center: DVec3,
    /// Half axes as columns.
    pub half_axes: DMat3,
}

impl Obb {
    /// A 3D Tiles `box` (12 numbers) under `transform`.
    pub fn from_box(b: &[f64; 12], transform: &DMat4) -> Self {
        let center = transform.transform_point3(DVec3::new(b[0], b[1], b[2]));
        let axes = DMat3::from_cols_slice(&b[3..12]);
        let rs = DMat3::from_mat4(*transform);
        Self {
            center,
            half_axes: rs * axes,
        }
    }

    /// Squared distance from a point (0 inside), as Cesium computes it (degenerate axes
    /// replaced by perpendicular ones).
    pub fn distance_squared(&self, p: DVec3) -> f64 {
        let offset = p - self.center;
        let cols = [
            self.half_axes.x_axis,
            self.half_axes.y_axis,
            self.half_axes.z_axis,
        ];
        let half = cols.map(|c| c.length());
        let mut unit = [DVec3::ZERO; 3];
        let mut valid = [false; 3];
        for i in 0..3 {
            if half[i] > 0.0 {
                unit[i] = cols[i] / half[i];
                valid[i] = true;
            }
        }
        match valid.iter().filter(|v| !**v).count() {
            1 => {
                let bad = valid.iter().position(|v| !v).unwrap_or(0);
                let (a, b) = ((bad + 1) % 3, (bad + 2) % 3);
                unit[bad] = unit[a].cross(unit[b]);
            }
            2 => {
                let good = valid.iter().position(|v| *v).unwrap_or(0);
                let axis = unit[good];
                let cross = if (axis - DVec3::Y).abs().max_element() <= 1e-3 {
                    DVec3::X
                } else {
                    DVec3::Y
                };
                let second = axis.cross(cross).normalize();
                let third = axis.cross(second).normalize();
                unit[(good + 1) % 3] = second;
                unit[(good + 2) % 3] = third;
            }
            3 => unit = [DVec3::X, DVec3::Y, DVec3::Z],
            _ => {}
        }
        (0..3)
            .map(|i| {
                let q = offset.dot(unit[i]);
                let excess = (q.abs() - half[i]).max(0.0);
                excess * excess
            })
            .sum()
    }

    /// Which side of `plane` the box is on.
    pub fn intersect_plane(&self, plane: &Plane) -> Intersect {
        let n = plane.normal;
        let h = &self.half_axes;
        let radius = n.dot(h.x_axis).abs() + n.dot(h.y_axis).abs() + n.dot(h.z_axis).abs();
        classify(plane.distance(self.center), radius)
    }

    /// The sphere around the box.
    pub fn bounding_sphere(&self) -> Sphere {
        let h = &self.half_axes;
        Sphere {
            center: self.center,
            radius: (h.x_axis + h.y_axis + h.z_axis).length(),
        }
    }
}

fn classify(distance: f64, radius: f64) -> Intersect {
    if distance <= -radius {
        Intersect::Outside
    } else if distance >= radius {
        Intersect::Inside
    } else {
        Intersect::Intersecting
    }
}

/// A sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre, ECEF.
    pub center: DVec3,
    /// Radius, metres.
    pub radius: f64,
}

impl Sphere {
    /// A 3D Tiles `sphere` (4 numbers) under `transform` (radius scaled by the largest axis
    /// scale).
    pub fn from_sphere(s: &[f64; 4], transform: &DMat4) -> Self {
        Self {
            center: transform.transform_point3(DVec3::new(s[0], s[1], s[2])),
            radius: s[3] * max_scale(transform),
        }
    }

    /// Which side of `plane` the sphere is on.
    pub fn intersect_plane(&self, plane: &Plane) -> Intersect {
        let distance = plane.distance(self.center);
        if distance < -self.radius {
            Intersect::Outside
        } else if distance < self.radius {
            Intersect::Intersecting
        } else {
            Intersect::Inside
        }
    }
}

/// The largest axis scale of a transform (Cesium scales geometric errors and spheres by it).
pub fn max_scale(m: &DMat4) -> f64 {
    let s = DVec3::new(
        m.x_axis.truncate().length(),
        m.y_axis.truncate().length(),
        m.z_axis.truncate().length(),
    );
    s.max_element()
}

/// A 3D Tiles `region`: west, south, east, north (radians), min and max height (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// West, south, east, north in radians.
    pub rect: [f64; 4],
    /// Lowest ellipsoidal height.
    pub min_height: f64,
    /// Highest ellipsoidal height.
    pub max_height: f64,
    sw: DVec3,
    ne: DVec3,
    west_normal: DVec3,
    east_normal: DVec3,
    south_normal: DVec3,
    north_normal: DVec3,
    /// Cesium's box around the region (`OrientedBoundingBox.fromRectangle`).
    pub obb: Obb,
}

impl Region {
    /// A region from its six numbers.
    pub fn new(r: &[f64; 6]) -> Self {
        let rect = [r[0], r[1], r[2], r[3]];
        let (min_height, max_height) = (r[4], r[5]);
        let mut region = Region {
            rect,
            min_height,
            max_height,
            sw: DVec3::ZERO,
            ne: DVec3::ZERO,
            west_normal: DVec3::ZERO,
            east_normal: DVec3::ZERO,
            south_normal: DVec3::ZERO,
            north_normal: DVec3::ZERO,
            obb: obb_from_rectangle(rect, min_height, max_height),
        };
        region.compute_planes();
        region
    }

    fn compute_planes(&mut self) {
        let [west, south, east, north] = self.rect;
        let at = |lon, lat| ellipsoid::from_cartographic(Cartographic::new(lon, lat, 0.0));
        self.sw = at(west, south);
        self.ne = at(east, north);
        let mid_lat = (south + north) * 0.5;
        let western = at(west, mid_lat);
        self.west_normal = western.cross(DVec3::Z).normalize();
        let eastern = at(east, mid_lat);
        self.east_normal = DVec3::Z.cross(eastern).normalize();
        let mut west_vector = western - eastern;
        if west_vector.length() == 0.0 {
            west_vector = self.west_normal;
        }
        let east_west = west_vector.normalize();
        let south_surface = if south > 0.0 {
            let centre = at((west + east) * 0.5, south);
            let plane = Plane::from_point_normal(self.sw, self.west_normal);
            if let Some(hit) = ray_plane(centre, east_west, &plane) {
                self.sw = hit;
            }
            ellipsoid::surface_normal(centre)
        } else {
            ellipsoid::surface_normal_cartographic(east, south)
        };
        self.south_normal = south_surface.cross(west_vector).normalize();
        let north_surface = if north < 0.0 {
            let centre = at((west + east) * 0.5, north);
            let plane = Plane::from_point_normal(self.ne, self.east_normal);
            if let Some(hit) = ray_plane(centre, -east_west, &plane) {
                self.ne = hit;
            }
            ellipsoid::surface_normal(centre)
        } else {
            ellipsoid::surface_normal_cartographic(west, north)
        };
        self.north_normal = west_vector.cross(north_surface).normalize();
    }

    /// Cesium's distance from a camera at `p` (ECEF) with geodetic position `c`: the larger of
    /// its plane approximation and the distance to [`Region::obb`].
    pub fn distance(&self, p: DVec3, c: &Cartographic) -> f64 {
        let mut result = 0.0;
        if !rect_contains(self.rect, c.lon, c.lat) {
            let from_sw = p - self.sw;
            let from_ne = p - self.ne;
            let (w, s) = (
                from_sw.dot(self.west_normal),
                from_sw.dot(self.south_normal),
            );
            let (e, n) = (
                from_ne.dot(self.east_normal),
                from_ne.dot(self.north_normal),
            );
            if w > 0.0 {
                result += w * w;
            } else if e > 0.0 {
                result += e * e;
            }
            if s > 0.0 {
                result += s * s;
            } else if n > 0.0 {
                result += n * n;
            }
        }
        if c.height > self.max_height {
            result += (c.height - self.max_height).powi(2);
        } else if c.height < self.min_height {
            result += (self.min_height - c.height).powi(2);
        }
        result.sqrt().max(self.obb.distance_squared(p).sqrt())
    }
}

fn ray_plane(origin: DVec3, direction: DVec3, plane: &Plane) -> Option<DVec3> {
    let denominator = plane.normal.dot(direction);
    if denominator.abs() < 1e-15 {
        return None;
    }
    let t = (-plane.d - plane.normal.dot(origin)) / denominator;
    (t >= 0.0).then(|| origin + direction * t)
}

fn rect_width(r: [f64; 4]) -> f64 {
    let [west, _, mut east, _] = r;
    if east < west {
        east += std::f64::consts::TAU;
    }
    east - west
}

fn rect_center(r: [f64; 4]) -> (f64, f64) {
    let [west, south, mut east, north] = r;
    if east < west {
        east += std::f64::consts::TAU;
    }
    (
        negative_pi_to_pi((west + east) * 0.5),
        (south + north) * 0.5,
    )
}

fn negative_pi_to_pi(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..=PI).contains(&a) {
        return a;
    }
    let x = (a + PI).rem_euclid(TAU);
    if x == 0.0 && a + PI > 0.0 { PI } else { x - PI }
}

fn rect_contains(r: [f64; 4], lon: f64, lat: f64) -> bool {
    let [west, south, mut east, north] = r;
    let mut lon = lon;
    if east < west {
        east += std::f64::consts::TAU;
        if lon < 0.0 {
            lon += std::f64::consts::TAU;
        }
    }
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1.0);
    (lon > west || near(lon, west))
        && (lon < east || near(lon, east))
        && lat >= south
        && lat <= north
}

/// Cesium's `OrientedBoundingBox.fromRectangle` on WGS 84.
fn obb_from_rectangle(r: [f64; 4], min_h: f64, max_h: f64) -> Obb {
    let [west, south, east, north] = r;
    let at = |lon, lat, h| ellipsoid::from_cartographic(Cartographic::new(lon, lat, h));
    if rect_width(r) <= std::f64::consts::PI {
        let (lon_c, lat_c) = rect_center(r);
        let tangent = at(lon_c, lat_c, 0.0);
        let origin = ellipsoid::scale_to_surface(tangent).unwrap_or(tangent);
        let enu = ellipsoid::east_north_up(origin);
        let (x_axis, y_axis, z_axis) = (enu.x_axis, enu.y_axis, enu.z_axis);
        let plane = Plane::from_point_normal(origin, z_axis);
        let lat_mid = if south < 0.0 && north > 0.0 {
            0.0
        } else {
            lat_c
        };
        let project = |p: DVec3| {
            let q = p - z_axis * plane.distance(p) - origin;
            (q.dot(x_axis), q.dot(y_axis))
        };
        let nc = project(at(lon_c, north, max_h));
        let nw = project(at(west, north, max_h));
        let cw = project(at(west, lat_mid, max_h));
        let sw = project(at(west, south, max_h));
        let sc = project(at(lon_c, south, max_h));
        let min_x = nw.0.min(cw.0).min(sw.0);
        let max_x = -min_x;
        let max_y = nw.1.max(nc.1);
        let min_y = sw.1.min(sc.1);
        let min_z = plane
            .distance(at(west, north, min_h))
            .min(plane.distance(at(west, south, min_h)));
        let extents = [min_x, max_x, min_y, max_y, min_z, max_h];
        return from_plane_extents(origin, [x_axis, y_axis, z_axis], extents);
    }
    let nearest_equator = if south > 0.0 {
        south
    } else if north < 0.0 {
        north
    } else {
        0.0
    };
    let (lon_c, _) = rect_center(r);
    let mut origin = at(lon_c, nearest_equator, max_h);
    origin.z = 0.0;
    let pole = origin.x.abs() < 1e-10 && origin.y.abs() < 1e-10;
    let normal = if pole { DVec3::X } else { origin.normalize() };
    let y_axis = DVec3::Z;
    let x_axis = normal.cross(y_axis);
    let plane = Plane::from_point_normal(origin, normal);
    let horizon = at(lon_c + std::f64::consts::FRAC_PI_2, nearest_equator, max_h);
    let max_x = (horizon - normal * plane.distance(horizon)).dot(x_axis);
    let max_y = at(0.0, north, if north < 0.0 { min_h } else { max_h }).z;
    let min_y = at(0.0, south, if south > 0.0 { min_h } else { max_h }).z;
    let min_z = plane.distance(at(east, nearest_equator, max_h));
    from_plane_extents(
        origin,
        [x_axis, y_axis, normal],
        [-max_x, max_x, min_y, max_y, min_z, 0.0],
    )
}

fn from_plane_extents(origin: DVec3, axes: [DVec3; 3], e: [f64; 6]) -> Obb {
    let m = DMat3::from_cols(axes[0], axes[1], axes[2]);
    let offset = DVec3::new(
        (e[0] + e[1]) / 2.0,
        (e[2] + e[3]) / 2.0,
        (e[4] + e[5]) / 2.0,
    );
    let scale = DVec3::new(
        (e[1] - e[0]) / 2.0,
        (e[3] - e[2]) / 2.0,
        (e[5] - e[4]) / 2.0,
    );
    Obb {
        center: origin + m * offset,
        half_axes: DMat3::from_cols(axes[0] * scale.x, axes[1] * scale.y, axes[2] * scale.z),
    }
}

/// A tile's bounding volume in ECEF.
#[derive(Debug, Clone, PartialEq)]
pub enum Volume {
    /// `box`, transformed.
    Box(Obb),
    /// `sphere`, transformed.
    Sphere(Sphere),
    /// `region` (tile transforms do not apply).
    Region(Box<Region>),
}

impl Volume {
    /// Distance from the camera (0 inside).
    pub fn distance(&self, p: DVec3, c: &Cartographic) -> f64 {
        match self {
            Volume::Box(b) => b.distance_squared(p).sqrt(),
            Volume::Sphere(s) => ((s.center - p).length() - s.radius).max(0.0),
            Volume::Region(r) => r.distance(p, c),
        }
    }

    /// The centre Cesium uses for its `centerZDepth` (the box's or sphere's).
    pub fn center(&self) -> DVec3 {
        match self {
            Volume::Box(b) => b.center,
            Volume::Sphere(s) => s.center,
            Volume::Region(r) => r.obb.center,
        }
    }

    /// The bounding sphere.
    pub fn bounding_sphere(&self) -> Sphere {
        match self {
            Volume::Box(b) => b.bounding_sphere(),
            Volume::Sphere(s) => *s,
            Volume::Region(r) => r.obb.bounding_sphere(),
        }
    }

    /// Which side of `plane` the volume is on (boxes and regions as boxes).
    pub fn intersect_plane(&self, plane: &Plane) -> Intersect {
        match self {
            Volume::Box(b) => b.intersect_plane(plane),
            Volume::Sphere(s) => s.intersect_plane(plane),
            Volume::Region(r) => r.obb.intersect_plane(plane),
        }
    }

    /// The volume against a set of planes: outside if outside any.
    pub fn visibility(&self, planes: &[Plane]) -> Intersect {
        let mut crossing = false;
        for plane in planes {
            match self.intersect_plane(plane) {
                Intersect::Outside => return Intersect::Outside,
                Intersect::Intersecting => crossing = true,
                Intersect::Inside => {}
            }
        }
        if crossing {
            Intersect::Intersecting
        } else {
            Intersect::Inside
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ReplaceTileset's four children (regions) and a CesiumJS 1.140 camera, with the
    /// distances Cesium reported for them (`cesium-view --selected`).
    #[test]
    fn region_distances_are_cesiums() {
        let camera = DVec3::new(1215176.2396848123, -4736092.351619441, 4082224.366036306);
        let c = ellipsoid::to_cartographic(camera).unwrap();
        let cases = [
            (
                [
                    -1.3197209591796106,
                    0.6988424218,
                    -1.31968,
                    0.698874,
                    0.0,
                    20.0,
                ],
                671.5692221757189,
            ),
            (
                [
                    -1.31968,
                    0.6988424218,
                    -1.3196390408203893,
                    0.698874,
                    0.0,
                    20.0,
                ],
                636.9946014819312,
            ),
            (
                [
                    -1.3197209591796106,
                    0.698874,
                    -1.31968,
                    0.6989055782,
                    0.0,
                    20.0,
                ],
                506.10347140056354,
            ),
            (
                [
                    -1.31968,
                    0.698874,
                    -1.3196390408203893,
                    0.6989055782,
                    0.0,
                    20.0,
                ],
                459.23837145580416,
            ),
        ];
        for (region, cesium) in cases {
            let d = Region::new(&region).distance(camera, &c);
            assert!(
                (d - cesium).abs() < 1e-6 * cesium,
                "{d} vs Cesium's {cesium}"
            );
        }
    }

    #[test]
    fn boxes_measure_from_their_faces_and_cull_by_planes() {
        let b = Obb::from_box(
            &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            &DMat4::IDENTITY,
        );
        assert_eq!(b.distance_squared(DVec3::new(1.0, 0.5, 0.0)), 0.0);
        assert!((b.distance_squared(DVec3::new(5.0, 0.0, 0.0)) - 9.0).abs() < 1e-12);
        // A flat box (one zero axis) still measures along the missing axis.
        let flat = Obb::from_box(
            &[0.0; 3]
                .iter()
                .chain(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
                .copied()
                .collect::<Vec<_>>()
                .try_into()
                .unwrap(),
            &DMat4::IDENTITY,
        );
        assert!((flat.distance_squared(DVec3::new(0.0, 0.0, 3.0)) - 9.0).abs() < 1e-12);
        let x_positive = Plane {
            normal: DVec3::X,
            d: 0.0,
        };
        let shifted = |x: f64| {
            Volume::Box(Obb {
                center: DVec3::new(x, 0.0, 0.0),
                ..b
            })
        };
        assert_eq!(shifted(5.0).intersect_plane(&x_positive), Intersect::Inside);
        assert_eq!(
            shifted(-5.0).intersect_plane(&x_positive),
            Intersect::Outside
        );
        assert_eq!(
            shifted(0.5).intersect_plane(&x_positive),
            Intersect::Intersecting
        );
        assert_eq!(shifted(-5.0).visibility(&[x_positive]), Intersect::Outside);
    }

    #[test]
    fn spheres_scale_with_the_largest_axis() {
        let m = DMat4::from_scale(DVec3::new(1.0, 3.0, 2.0));
        let s = Sphere::from_sphere(&[1.0, 1.0, 1.0, 2.0], &m);
        assert_eq!((s.center, s.radius), (DVec3::new(1.0, 3.0, 2.0), 6.0));
        let v = Volume::Sphere(s);
        assert_eq!(
            v.distance(DVec3::new(1.0, 13.0, 2.0), &Cartographic::default()),
            4.0
        );
    }
}
