//! The local east-north-up frame: an origin on the WGS 84 ellipsoid, its ECEF position
//! (through `proj4rs`' `+proj=geocent`) and the ENU axes there (plain linear algebra), and
//! the engine's y-up axes.

use glam::{DMat3, DMat4, DVec3, Vec3};
use proj4rs::Proj;
use proj4rs::transform::transform;

use super::{Crs, CrsError};

/// WGS 84 longitude / latitude and geocentric (ECEF, metres) `proj4rs` systems.
pub(super) fn wgs84_projs() -> Result<(Proj, Proj), CrsError> {
    let make = |s: &str| {
        Proj::from_proj_string(s).map_err(|e| CrsError::NotUnderstood(format!("{s}: {e}")))
    };
    Ok((
        make("+proj=longlat +datum=WGS84")?,
        make("+proj=geocent +datum=WGS84 +units=m")?,
    ))
}

/// A place on the WGS 84 ellipsoid: longitude and latitude in degrees, ellipsoidal height in
/// metres.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Geodetic {
    /// Longitude, degrees east.
    pub lon: f64,
    /// Latitude, degrees north.
    pub lat: f64,
    /// Height above the ellipsoid, metres.
    pub height: f64,
}

impl Geodetic {
    /// A place from longitude, latitude (degrees) and height (metres).
    pub const fn new(lon: f64, lat: f64, height: f64) -> Geodetic {
        Geodetic { lon, lat, height }
    }

    /// Its WGS 84 ECEF position in metres.
    ///
    /// ```
    /// use bevy_walkthrough::gis::crs::Geodetic;
    /// let p = Geodetic::new(0.0, 0.0, 0.0).to_ecef().unwrap();
    /// assert!((p.x - 6_378_137.0).abs() < 1e-6 && p.y.abs() < 1e-6 && p.z.abs() < 1e-6);
    /// ```
    pub fn to_ecef(&self) -> Result<DVec3, CrsError> {
        check_place(self)?;
        let (wgs84, ecef) = wgs84_projs()?;
        let mut p = (self.lon.to_radians(), self.lat.to_radians(), self.height);
        transform(&wgs84, &ecef, &mut p).map_err(|e| frame_error(format!("{self:?}: {e}")))?;
        Ok(DVec3::new(p.0, p.1, p.2))
    }

    /// The place at a WGS 84 ECEF position in metres.
    pub fn from_ecef(p: DVec3) -> Result<Geodetic, CrsError> {
        if !p.is_finite() {
            return Err(frame_error(format!("ECEF {p} is not finite")));
        }
        let (wgs84, ecef) = wgs84_projs()?;
        let mut q = (p.x, p.y, p.z);
        transform(&ecef, &wgs84, &mut q).map_err(|e| frame_error(format!("ECEF {p}: {e}")))?;
        Ok(Geodetic::new(q.0.to_degrees(), q.1.to_degrees(), q.2))
    }
}

fn frame_error(message: String) -> CrsError {
    CrsError::InvalidFrame(message)
}

fn check_place(g: &Geodetic) -> Result<(), CrsError> {
    let ok = g.lon.is_finite()
        && g.height.is_finite()
        && (-90.0..=90.0).contains(&g.lat)
        && g.height.abs() < 1e7;
    match ok {
        true => Ok(()),
        false => Err(frame_error(format!("{g:?} is not a place on the Earth"))),
    }
}

/// A local east-north-up frame at an origin on WGS 84. ENU coordinates are metres: x east,
/// y north, z up along the ellipsoid normal at the origin.
///
/// ```
/// use bevy_walkthrough::gis::crs::{Geodetic, LocalFrame};
/// use glam::DVec3;
/// let frame = LocalFrame::new(Geodetic::new(11.9, 57.7, 0.0)).unwrap();
/// let m = frame.enu_to_ecef();
/// assert!((m.transform_point3(DVec3::ZERO) - frame.origin_ecef()).length() < 1e-9);
/// let p = DVec3::new(20_000.0, -5_000.0, 30.0);
/// assert!((frame.enu_from_ecef(frame.ecef_from_enu(p)) - p).length() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: DVec3,
    east: DVec3,
    north: DVec3,
    up: DVec3,
}

impl LocalFrame {
    /// The frame at `origin`.
    pub fn new(origin: Geodetic) -> Result<LocalFrame, CrsError> {
        let origin_ecef = origin.to_ecef()?;
        let (sl, cl) = origin.lon.to_radians().sin_cos();
        let (sp, cp) = origin.lat.to_radians().sin_cos();
        Ok(LocalFrame {
            origin,
            origin_ecef,
            east: DVec3::new(-sl, cl, 0.0),
            north: DVec3::new(-sp * cl, -sp * sl, cp),
            up: DVec3::new(cp * cl, cp * sl, sp),
        })
    }

    /// The frame at the centre of a bounding box `[min x, min y, max x, max y]` in file
    /// coordinates of `crs`, on the ellipsoid (the default origin: the data's centre).
    pub fn from_bbox(crs: &Crs, bbox: [f64; 4]) -> Result<LocalFrame, CrsError> {
        let [x0, y0, x1, y1] = bbox;
        if !(bbox.iter().all(|v| v.is_finite()) && x0 <= x1 && y0 <= y1) {
            return Err(frame_error(format!(
                "bounding box {bbox:?} is empty or not finite"
            )));
        }
        let centre = DVec3::new((x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.0);
        let mut origin = crs.file_to_geodetic(centre)?;
        origin.height = 0.0;
        LocalFrame::new(origin)
    }

    /// The origin.
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// The origin's ECEF position, metres.
    pub fn origin_ecef(&self) -> DVec3 {
        self.origin_ecef
    }

    /// The unit east, north and up vectors in ECEF.
    pub fn axes(&self) -> [DVec3; 3] {
        [self.east, self.north, self.up]
    }

    /// The ENU → ECEF transform (column-major, as 3D Tiles' root `transform` wants:
    /// `enu_to_ecef().to_cols_array()`). Its columns are east, north, up and the origin.
    pub fn enu_to_ecef(&self) -> DMat4 {
        DMat4::from_cols(
            self.east.extend(0.0),
            self.north.extend(0.0),
            self.up.extend(0.0),
            self.origin_ecef.extend(1.0),
        )
    }

    /// The ECEF → ENU transform, the inverse of [`LocalFrame::enu_to_ecef`].
    pub fn ecef_to_enu(&self) -> DMat4 {
        let r = self.rotation().transpose();
        let t = -(r * self.origin_ecef);
        DMat4::from_cols(
            r.x_axis.extend(0.0),
            r.y_axis.extend(0.0),
            r.z_axis.extend(0.0),
            t.extend(1.0),
        )
    }

    /// ENU → ECEF rotation (columns east, north, up).
    fn rotation(&self) -> DMat3 {
        DMat3::from_cols(self.east, self.north, self.up)
    }

    /// One ECEF point → ENU metres.
    pub fn enu_from_ecef(&self, ecef: DVec3) -> DVec3 {
        let d = ecef - self.origin_ecef;
        DVec3::new(d.dot(self.east), d.dot(self.north), d.dot(self.up))
    }

    /// One ENU point → ECEF metres.
    pub fn ecef_from_enu(&self, enu: DVec3) -> DVec3 {
        self.origin_ecef + self.east * enu.x + self.north * enu.y + self.up * enu.z
    }

    /// One file coordinate of `crs` → ENU metres.
    pub fn file_to_enu(&self, crs: &Crs, p: DVec3) -> Result<DVec3, CrsError> {
        let mut q = [p];
        self.file_to_enu_in_place(crs, &mut q)?;
        Ok(q[0])
    }

    /// ENU metres → one file coordinate of `crs`.
    pub fn enu_to_file(&self, crs: &Crs, enu: DVec3) -> Result<DVec3, CrsError> {
        let mut q = [enu];
        self.enu_to_file_in_place(crs, &mut q)?;
        Ok(q[0])
    }

    /// File coordinates of `crs` → ENU metres, in place (one `proj4rs` pass for the slice).
    pub fn file_to_enu_in_place(&self, crs: &Crs, points: &mut [DVec3]) -> Result<(), CrsError> {
        crs.file_to_ecef_in_place(points)?;
        points.iter_mut().for_each(|p| *p = self.enu_from_ecef(*p));
        Ok(())
    }

    /// ENU metres → file coordinates of `crs`, in place.
    pub fn enu_to_file_in_place(&self, crs: &Crs, points: &mut [DVec3]) -> Result<(), CrsError> {
        points.iter_mut().for_each(|p| *p = self.ecef_from_enu(*p));
        crs.ecef_to_file_in_place(points)
    }
}

/// ENU → y-up axes, the convention of the engine (Bevy) and of glTF: (x, y, z) = (east, up,
/// −north). Right-handed both ways; a glTF y-up → z-up loader turns it back into ENU, so
/// [`LocalFrame::enu_to_ecef`] is also the root transform of content in these axes.
pub const Y_UP_FROM_ENU: DMat3 = DMat3::from_cols(
    DVec3::new(1.0, 0.0, 0.0),
    DVec3::new(0.0, 0.0, -1.0),
    DVec3::new(0.0, 1.0, 0.0),
);

/// ENU metres (`f64`) → the engine's y-up `f32` metres: (east, up, −north). The one place
/// coordinates become `f32`; keep the frame's origin near the data so they stay small.
///
/// ```
/// use bevy_walkthrough::gis::crs::{enu_to_y_up, y_up_to_enu};
/// use glam::{DVec3, Vec3};
/// let v = enu_to_y_up(DVec3::new(1.0, 2.0, 3.0));
/// assert_eq!(v, Vec3::new(1.0, 3.0, -2.0));
/// assert_eq!(y_up_to_enu(v), DVec3::new(1.0, 2.0, 3.0));
/// ```
pub fn enu_to_y_up(enu: DVec3) -> Vec3 {
    (Y_UP_FROM_ENU * enu).as_vec3()
}

/// The engine's y-up `f32` metres → ENU metres: (x, −z, y).
pub fn y_up_to_enu(v: Vec3) -> DVec3 {
    Y_UP_FROM_ENU.transpose() * v.as_dvec3()
}
