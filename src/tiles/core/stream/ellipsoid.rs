//! The WGS 84 ellipsoid in f64, computed the way CesiumJS computes it (`Ellipsoid`,
//! `scaleToGeodeticSurface`), so that region volumes and camera heights match Cesium's to the
//! last few bits: positions from longitude / latitude / height, surface normals, the east-
//! north-up frame and the geodetic position of a point.

use glam::{DMat3, DVec3};

/// WGS 84 radii (x, y, z), metres.
pub const RADII: DVec3 = DVec3::new(6_378_137.0, 6_378_137.0, 6_356_752.314_245_179);

fn radii_squared() -> DVec3 {
    RADII * RADII
}

fn one_over_radii_squared() -> DVec3 {
    DVec3::ONE / radii_squared()
}

/// A geodetic position in radians and metres (Cesium's `Cartographic`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cartographic {
    /// Longitude, radians east.
    pub lon: f64,
    /// Latitude, radians north.
    pub lat: f64,
    /// Height above the ellipsoid, metres.
    pub height: f64,
}

impl Cartographic {
    /// A position from radians and metres.
    pub const fn new(lon: f64, lat: f64, height: f64) -> Self {
        Self { lon, lat, height }
    }
}

/// The unit normal of the ellipsoid at a longitude / latitude.
pub fn surface_normal_cartographic(lon: f64, lat: f64) -> DVec3 {
    let cos_lat = lat.cos();
    DVec3::new(cos_lat * lon.cos(), cos_lat * lon.sin(), lat.sin()).normalize()
}

/// The unit normal of the ellipsoid at a point on (or near) it.
pub fn surface_normal(p: DVec3) -> DVec3 {
    (p * one_over_radii_squared()).normalize()
}

/// ECEF position of a geodetic position.
///
/// ```
/// use bevy_walkthrough::tiles::stream::ellipsoid::{from_cartographic, to_cartographic, Cartographic};
/// let c = Cartographic::new(-1.3196, 0.6989, 88.0);
/// let back = to_cartographic(from_cartographic(c)).unwrap();
/// assert!((back.lon - c.lon).abs() < 1e-12 && (back.lat - c.lat).abs() < 1e-12);
/// assert!((back.height - c.height).abs() < 1e-6);
/// ```
pub fn from_cartographic(c: Cartographic) -> DVec3 {
    let n = surface_normal_cartographic(c.lon, c.lat);
    let k = radii_squared() * n;
    let gamma = n.dot(k).sqrt();
    k / gamma + n * c.height
}

/// The point on the ellipsoid below `p` along the surface normal (`None` at the centre).
pub fn scale_to_surface(p: DVec3) -> Option<DVec3> {
    let inv = DVec3::ONE / RADII;
    let inv2 = one_over_radii_squared();
    let q = p * inv;
    let (x2, y2, z2) = (q.x * q.x, q.y * q.y, q.z * q.z);
    let squared_norm = x2 + y2 + z2;
    let ratio = (1.0 / squared_norm).sqrt();
    let intersection = p * ratio;
    if squared_norm < 0.1 {
        return ratio.is_finite().then_some(intersection);
    }
    let gradient = intersection * inv2 * 2.0;
    let mut lambda = (1.0 - ratio) * p.length() / (0.5 * gradient.length());
    let mut correction = 0.0;
    let mut m;
    for _ in 0..64 {
        lambda -= correction;
        m = DVec3::ONE / (DVec3::ONE + inv2 * lambda);
        let m2 = m * m;
        let m3 = m2 * m;
        let func = x2 * m2.x + y2 * m2.y + z2 * m2.z - 1.0;
        let denominator = x2 * m3.x * inv2.x + y2 * m3.y * inv2.y + z2 * m3.z * inv2.z;
        correction = func / (-2.0 * denominator);
        if func.abs() <= 1e-12 {
            return Some(p * m);
        }
    }
    None
}

/// The geodetic position of an ECEF point (`None` at the Earth's centre).
pub fn to_cartographic(p: DVec3) -> Option<Cartographic> {
    let s = scale_to_surface(p)?;
    let n = surface_normal(s);
    let h = p - s;
    let height = h.dot(p).signum() * h.length();
    Some(Cartographic::new(n.y.atan2(n.x), n.z.asin(), height))
}

/// The east, north and up unit vectors at a point on the ellipsoid (Cesium's
/// `eastNorthUpToFixedFrame` axes), as the columns of a matrix.
pub fn east_north_up(p: DVec3) -> DMat3 {
    let up = surface_normal(p);
    let east = if p.x.abs() < 1e-14 && p.y.abs() < 1e-14 {
        DVec3::Y
    } else {
        DVec3::new(-p.y, p.x, 0.0).normalize()
    };
    let north = up.cross(east);
    DMat3::from_cols(east, north, up)
}
