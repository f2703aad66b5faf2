//! Coordinate systems of shapefiles and the local east-north-up frame (paper III.B: the base
//! map's coordinates placed on the Earth).
//!
//! A [`Crs`] is read from a `.prj` WKT ([`Crs::from_wkt`]: OGC WKT1, ESRI WKT1 or WKT2), or
//! given by the user when the `.prj` is missing ([`Crs::from_epsg`], [`Crs::from_proj`]);
//! nothing is guessed. WKT goes through `proj4wkt` to a PROJ string and every projection
//! through `proj4rs`; this module only normalises what those two crates read differently
//! (ESRI names, WKT2 units, prime meridians, datum shifts). A CRS that cannot be understood
//! is an error naming it, never a silently misplaced city.
//!
//! A [`LocalFrame`] is an east-north-up frame at an origin on WGS 84, by default the centre
//! of the data ([`LocalFrame::from_bbox`]). File coordinates go to ENU metres and back in
//! `f64` ([`LocalFrame::file_to_enu`], [`LocalFrame::enu_to_file`]); the same frame gives
//! the ENU → ECEF matrix 3D Tiles wants as its root `transform` ([`LocalFrame::enu_to_ecef`]).
//! Only at the very end do ENU metres become the engine's y-up `f32` axes, by one documented
//! convention: (x, y, z) = (east, up, −north) ([`enu_to_y_up`], [`y_up_to_enu`]).
//!
//! ```
//! use bevy_walkthrough::gis::crs::{Crs, LocalFrame};
//! use glam::DVec3;
//! let prj = r#"PROJCS["SWEREF99_TM",GEOGCS["GCS_SWEREF99",DATUM["D_SWEREF99",
//!     SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],
//!     UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],
//!     PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],
//!     PARAMETER["Central_Meridian",15.0],PARAMETER["Scale_Factor",0.9996],
//!     PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#;
//! let crs = Crs::from_wkt(prj).unwrap();
//! assert_eq!(crs.description(), "SWEREF99 TM (Transverse Mercator, metre)");
//! let frame = LocalFrame::from_bbox(&crs, [318051.0, 6399103.0, 318375.0, 6399383.0]).unwrap();
//! let corner = DVec3::new(318375.0, 6399383.0, 12.0);
//! let enu = frame.file_to_enu(&crs, corner).unwrap();
//! // 162 m east and 140 m north on the grid, turned by the grid's 2.6° convergence.
//! assert!((enu.truncate().length() - 214.1).abs() < 0.1 && (enu.z - 12.0).abs() < 0.01);
//! let back = frame.enu_to_file(&crs, enu).unwrap();
//! assert!((back - corner).length() < 1e-6);
//! ```

mod datums;
mod epsg;
mod frame;
mod methods;
mod proj;
mod tree;
mod wkt;

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_reference;

use std::fmt;

use glam::DVec3;
use proj4rs::Proj;
use proj4rs::transform::{Transform, TransformClosure, transform};

pub use self::frame::{Geodetic, LocalFrame, Y_UP_FROM_ENU, enu_to_y_up, y_up_to_enu};
use self::proj::ProjString;

/// Why a coordinate system is not understood, or a coordinate not transformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CrsError {
    /// The WKT or PROJ string could not be read, or names a system, projection or datum this
    /// crate does not support; the message names it.
    #[error("coordinate system not understood: {0}")]
    NotUnderstood(String),
    /// [`Crs::from_epsg`] does not know the code.
    #[error(
        "EPSG:{0} is not in the built-in table; give its .prj WKT (Crs::from_wkt) or a PROJ \
         string (Crs::from_proj)"
    )]
    UnknownEpsg(u32),
    /// A coordinate could not be transformed (out of the projection's domain, not finite).
    #[error("point {index} could not be transformed ({crs}): {reason}")]
    Transform {
        /// The point's index in the slice given (0 for single points).
        index: usize,
        /// The coordinate system's description.
        crs: String,
        /// What went wrong.
        reason: String,
    },
    /// A frame origin or bounding box that is not a place on the Earth.
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
}

/// Longitude and latitude as the file stores them (geographic CRSs only).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Angles {
    /// Radians per file unit.
    to_radian: f64,
    /// Prime meridian, radians east of Greenwich.
    prime_meridian: f64,
}

/// A coordinate reference system of a shapefile: turns file coordinates (x, y, z) into
/// WGS 84 geodetic or ECEF coordinates and back, through `proj4rs`.
///
/// File x is always east (easting or longitude) and y north, as shapefiles store them,
/// whatever axis order the WKT declares. z is in metres for a geographic CRS and in the
/// linear unit for a projected one (US survey feet for a state plane in feet), unless a
/// compound CRS's vertical part says otherwise or [`Crs::with_z_unit`] sets it.
#[derive(Clone)]
pub struct Crs {
    proj: Proj,
    wgs84: Proj,
    ecef: Proj,
    proj_string: String,
    description: String,
    epsg: Option<u32>,
    angles: Option<Angles>,
    z_to_metre: f64,
}

impl fmt::Debug for Crs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Crs")
            .field("description", &self.description)
            .field("proj", &self.proj_string)
            .field("z_to_metre", &self.z_to_metre)
            .finish()
    }
}

/// What a `.prj` WKT is understood as, e.g. `"EPSG:3006 SWEREF99 TM (Transverse Mercator,
/// metre)"` or `"WGS 84 geographic (degree)"` ([`Crs::description`]).
///
/// ```
/// use bevy_walkthrough::gis::crs::describe_wkt;
/// let prj = r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137,
///     298.257223563]],PRIMEM["Greenwich",0],UNIT["Degree",0.017453292519943295]]"#;
/// assert_eq!(describe_wkt(prj).unwrap(), "WGS 84 geographic (degree)");
/// assert!(describe_wkt("LOCAL_CS[\"site\"]").is_err());
/// ```
pub fn describe_wkt(wkt: &str) -> Result<String, CrsError> {
    Crs::from_wkt(wkt).map(|c| c.description)
}

/// The WKT projection names [`Crs::from_wkt`] reads (OGC WKT1 names; WKT2 and ESRI names of
/// the same methods are read too).
pub fn supported_projections() -> impl Iterator<Item = &'static str> {
    methods::SUPPORTED.iter().map(|m| m.wkt1)
}

/// The EPSG codes [`Crs::from_epsg`] knows, as inclusive ranges.
pub fn supported_epsg_codes() -> &'static [(u32, u32)] {
    &epsg::CODES
}

impl Crs {
    /// A CRS as a user writes it: `EPSG:n`, a PROJ string (starting with `+`) or WKT.
    ///
    /// ```
    /// use bevy_walkthrough::gis::crs::Crs;
    /// assert_eq!(Crs::parse("EPSG:4326").unwrap().epsg(), Some(4326));
    /// assert!(!Crs::parse("+proj=utm +zone=33 +datum=WGS84").unwrap().is_geographic());
    /// assert!(Crs::parse("nonsense").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Crs, CrsError> {
        let text = text.trim();
        if let Some(code) = text.strip_prefix("EPSG:").and_then(|c| c.parse().ok()) {
            Crs::from_epsg(code)
        } else if text.starts_with('+') {
            Crs::from_proj(text)
        } else {
            Crs::from_wkt(text)
        }
    }

    /// The CRS of a `.prj` file: OGC WKT1, ESRI WKT1 (`GCS_…`, `D_…`, ESRI projection
    /// names) or WKT2, geographic or projected (compound and bound CRSs are read for their
    /// horizontal part and datum shift).
    pub fn from_wkt(wkt: &str) -> Result<Crs, CrsError> {
        let u = wkt::understand(wkt)?;
        let angles = Angles {
            to_radian: u.angle_unit,
            prime_meridian: u.prime_meridian.to_radians(),
        };
        Crs::build(&u.proj, u.name, u.epsg, angles, u.z_to_metre)
    }

    /// A CRS from a PROJ string, e.g. `"+proj=utm +zone=33 +datum=WGS84"`. A geographic
    /// (`+proj=longlat`) CRS takes file coordinates in degrees.
    pub fn from_proj(proj: &str) -> Result<Crs, CrsError> {
        let mut p = ProjString::parse(proj).tidied();
        let pm = p.take_prime_meridian().map_err(|v| {
            CrsError::NotUnderstood(format!("{proj}: prime meridian \"{v}\" not known"))
        })?;
        let geographic = matches!(
            p.get("proj"),
            Some("longlat" | "latlong" | "lonlat" | "latlon")
        );
        if !geographic && !p.shift_longitude("lon_0", pm) {
            return Err(CrsError::NotUnderstood(format!(
                "{proj}: lon_0 must be a number of degrees with +pm"
            )));
        }
        let angles = Angles {
            to_radian: 1f64.to_radians(),
            prime_meridian: if geographic { pm.to_radians() } else { 0.0 },
        };
        Crs::build(&p.to_string(), proj.trim().to_owned(), None, angles, None)
    }

    /// A CRS from the built-in EPSG table ([`supported_epsg_codes`]): WGS 84 (4326), ETRS89,
    /// NAD83, SWEREF99, OSGB 1936 geographic; Web Mercator (3857), World Mercator, UTM on
    /// WGS 84 / ETRS89 / NAD83, SWEREF99 TM, British National Grid, Lambert-93, New York
    /// Long Island (ftUS), RD New, LAEA Europe, Conus Albers.
    ///
    /// ```
    /// use bevy_walkthrough::gis::crs::{Crs, CrsError};
    /// let crs = Crs::from_epsg(4326).unwrap();
    /// assert_eq!(crs.description(), "EPSG:4326 WGS 84 geographic (degree)");
    /// assert_eq!(Crs::from_epsg(1).unwrap_err(), CrsError::UnknownEpsg(1));
    /// ```
    pub fn from_epsg(code: u32) -> Result<Crs, CrsError> {
        let (name, proj) = epsg::lookup(code).ok_or(CrsError::UnknownEpsg(code))?;
        let angles = Angles {
            to_radian: 1f64.to_radians(),
            prime_meridian: 0.0,
        };
        Crs::build(&proj, name, Some(code), angles, None)
    }

    fn build(
        proj_string: &str,
        name: String,
        epsg: Option<u32>,
        angles: Angles,
        z_to_metre: Option<f64>,
    ) -> Result<Crs, CrsError> {
        let proj = Proj::from_proj_string(proj_string).map_err(|e| {
            CrsError::NotUnderstood(format!("{name}: proj4rs refuses \"{proj_string}\": {e}"))
        })?;
        let (wgs84, ecef) = frame::wgs84_projs()?;
        let geographic = proj.is_latlong();
        let tokens = ProjString::parse(proj_string);
        let code = epsg.map(|c| format!("EPSG:{c} ")).unwrap_or_default();
        let description = if geographic {
            let unit = proj::angle_unit_label(angles.to_radian);
            format!("{code}{name} geographic ({unit})")
        } else {
            let method = proj::method_label(proj.projname(), &tokens);
            let unit = proj::linear_unit_label(proj.to_meter());
            format!("{code}{name} ({method}, {unit})")
        };
        let z_to_metre = z_to_metre.unwrap_or(if geographic { 1.0 } else { proj.to_meter() });
        Ok(Crs {
            angles: geographic.then_some(angles),
            proj,
            wgs84,
            ecef,
            proj_string: proj_string.to_owned(),
            description,
            epsg,
            z_to_metre,
        })
    }

    /// The same CRS with z in units of `metres` metres (e.g. `0.3048` for feet).
    pub fn with_z_unit(mut self, metres: f64) -> Result<Crs, CrsError> {
        if !(metres.is_finite() && metres > 0.0) {
            return Err(CrsError::NotUnderstood(format!("z unit of {metres} m")));
        }
        self.z_to_metre = metres;
        Ok(self)
    }

    /// What the CRS was understood as: `[EPSG:code ]name (method, unit)` for a projected
    /// CRS, `[EPSG:code ]name geographic (unit)` for a geographic one.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The PROJ string `proj4rs` runs.
    pub fn proj_string(&self) -> &str {
        &self.proj_string
    }

    /// The EPSG code, when the WKT or [`Crs::from_epsg`] gave one.
    pub fn epsg(&self) -> Option<u32> {
        self.epsg
    }

    /// Whether file coordinates are longitude and latitude.
    pub fn is_geographic(&self) -> bool {
        self.angles.is_some()
    }

    /// Metres per file unit of x and y (projected CRSs; `None` for geographic ones).
    pub fn linear_unit(&self) -> Option<f64> {
        (!self.is_geographic()).then(|| self.proj.to_meter())
    }

    /// Metres per file unit of z.
    pub fn z_unit(&self) -> f64 {
        self.z_to_metre
    }

    /// File coordinates → `proj4rs` source coordinates (radians east of Greenwich for
    /// geographic CRSs, z in metres).
    fn source_of(&self, p: DVec3) -> DVec3 {
        let z = p.z * self.z_to_metre;
        match self.angles {
            Some(a) => DVec3::new(p.x * a.to_radian + a.prime_meridian, p.y * a.to_radian, z),
            None => DVec3::new(p.x, p.y, z),
        }
    }

    fn file_of(&self, p: DVec3) -> DVec3 {
        let z = p.z / self.z_to_metre;
        match self.angles {
            Some(a) => DVec3::new((p.x - a.prime_meridian) / a.to_radian, p.y / a.to_radian, z),
            None => DVec3::new(p.x, p.y, z),
        }
    }

    /// File coordinates → WGS 84 ECEF metres, in place.
    pub fn file_to_ecef_in_place(&self, points: &mut [DVec3]) -> Result<(), CrsError> {
        points.iter_mut().for_each(|p| *p = self.source_of(*p));
        self.run(&self.proj, &self.ecef, points)
    }

    /// WGS 84 ECEF metres → file coordinates, in place: the exact inverse of
    /// [`Crs::file_to_ecef_in_place`] to within nanometres. `proj4rs`' reverse pass alone misses
    /// by up to a millimetre (its Helmert inverse and some inverse series are approximate),
    /// so it is corrected once: the target moves by what the forward pass then misses.
    pub fn ecef_to_file_in_place(&self, points: &mut [DVec3]) -> Result<(), CrsError> {
        let mut missed = points.to_vec();
        self.ecef_to_file_once(&mut missed)?;
        self.file_to_ecef_in_place(&mut missed)?;
        for (p, m) in points.iter_mut().zip(&missed) {
            *p = *p * 2.0 - *m;
        }
        self.ecef_to_file_once(points)
    }

    fn ecef_to_file_once(&self, points: &mut [DVec3]) -> Result<(), CrsError> {
        self.run(&self.ecef, &self.proj, points)?;
        points.iter_mut().for_each(|p| *p = self.file_of(*p));
        Ok(())
    }

    /// One file coordinate → WGS 84 longitude, latitude (degrees) and ellipsoidal height.
    pub fn file_to_geodetic(&self, p: DVec3) -> Result<Geodetic, CrsError> {
        let mut q = [self.source_of(p)];
        self.run(&self.proj, &self.wgs84, &mut q)?;
        Ok(Geodetic::new(
            q[0].x.to_degrees(),
            q[0].y.to_degrees(),
            q[0].z,
        ))
    }

    /// WGS 84 longitude, latitude (degrees) and height → one file coordinate.
    pub fn geodetic_to_file(&self, g: Geodetic) -> Result<DVec3, CrsError> {
        let mut q = [DVec3::new(g.lon.to_radians(), g.lat.to_radians(), g.height)];
        self.run(&self.wgs84, &self.proj, &mut q)?;
        Ok(self.file_of(q[0]))
    }

    /// Runs `proj4rs` from `src` to `dst` over `points`; a failing or non-finite point is an
    /// error naming its index.
    fn run(&self, src: &Proj, dst: &Proj, points: &mut [DVec3]) -> Result<(), CrsError> {
        let error = |index: usize, reason: String| CrsError::Transform {
            index,
            crs: self.description.clone(),
            reason,
        };
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(error(i, "not a finite coordinate".into()));
        }
        let mut batch = Batch {
            points,
            failed: None,
        };
        transform(src, dst, &mut batch)
            .map_err(|e| error(batch.failed.unwrap_or(0), e.to_string()))?;
        match batch.points.iter().position(|p| !p.is_finite()) {
            Some(i) => Err(error(i, "outside the projection's domain".into())),
            None => Ok(()),
        }
    }
}

/// A slice of points for `proj4rs`, remembering which one failed.
struct Batch<'a> {
    points: &'a mut [DVec3],
    failed: Option<usize>,
}

impl Transform for Batch<'_> {
    fn transform_coordinates<F: TransformClosure>(
        &mut self,
        f: &mut F,
    ) -> proj4rs::errors::Result<()> {
        for (i, p) in self.points.iter_mut().enumerate() {
            match f(p.x, p.y, p.z) {
                Ok((x, y, z)) => *p = DVec3::new(x, y, z),
                Err(e) => {
                    self.failed = Some(i);
                    return Err(e);
                }
            }
        }
        Ok(())
    }
}
