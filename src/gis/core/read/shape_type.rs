//! The ESRI shape type codes.

/// The shape type of a shapefile or of one record (the ESRI codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeType {
    /// Null shape (0): a record without geometry.
    Null,
    /// Point (1).
    Point,
    /// PolyLine (3).
    PolyLine,
    /// Polygon (5).
    Polygon,
    /// MultiPoint (8).
    MultiPoint,
    /// PointZ (11).
    PointZ,
    /// PolyLineZ (13).
    PolyLineZ,
    /// PolygonZ (15).
    PolygonZ,
    /// MultiPointZ (18).
    MultiPointZ,
    /// PointM (21).
    PointM,
    /// PolyLineM (23).
    PolyLineM,
    /// PolygonM (25).
    PolygonM,
    /// MultiPointM (28).
    MultiPointM,
    /// MultiPatch (31).
    MultiPatch,
}

const TYPES: [(i32, ShapeType, &str); 14] = [
    (0, ShapeType::Null, "NULL"),
    (1, ShapeType::Point, "POINT"),
    (3, ShapeType::PolyLine, "POLYLINE"),
    (5, ShapeType::Polygon, "POLYGON"),
    (8, ShapeType::MultiPoint, "MULTIPOINT"),
    (11, ShapeType::PointZ, "POINTZ"),
    (13, ShapeType::PolyLineZ, "POLYLINEZ"),
    (15, ShapeType::PolygonZ, "POLYGONZ"),
    (18, ShapeType::MultiPointZ, "MULTIPOINTZ"),
    (21, ShapeType::PointM, "POINTM"),
    (23, ShapeType::PolyLineM, "POLYLINEM"),
    (25, ShapeType::PolygonM, "POLYGONM"),
    (28, ShapeType::MultiPointM, "MULTIPOINTM"),
    (31, ShapeType::MultiPatch, "MULTIPATCH"),
];

impl ShapeType {
    /// The type with this ESRI code.
    ///
    /// ```
    /// use bevy_walkthrough::gis::read::ShapeType;
    /// assert_eq!(ShapeType::from_code(15), Some(ShapeType::PolygonZ));
    /// assert_eq!(ShapeType::from_code(2), None);
    /// assert_eq!(ShapeType::PolygonZ.name(), "POLYGONZ");
    /// ```
    pub fn from_code(code: i32) -> Option<Self> {
        TYPES.iter().find(|t| t.0 == code).map(|t| t.1)
    }

    /// The ESRI code.
    pub fn code(self) -> i32 {
        TYPES.iter().find(|t| t.1 == self).map_or(0, |t| t.0)
    }

    /// Upper-case name, as pyshp and the corpus oracles write it (`"POLYGON"`).
    pub fn name(self) -> &'static str {
        TYPES.iter().find(|t| t.1 == self).map_or("NULL", |t| t.2)
    }

    /// Whether the footprint reader reads this type (Polygon, PolygonZ, PolygonM, MultiPatch,
    /// and files of null shapes only).
    pub fn is_footprint(self) -> bool {
        matches!(
            self,
            Self::Null | Self::Polygon | Self::PolygonZ | Self::PolygonM | Self::MultiPatch
        )
    }
}
