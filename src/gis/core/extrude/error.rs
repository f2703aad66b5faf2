//! Why a footprint could not be pulled up.

/// Why [`extrude`](super::extrude) refused a footprint or shape. Rings are numbered 0 for the
/// outer ring and `k` for the `k`-th hole.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExtrudeError {
    /// A ring has fewer than 3 points.
    #[error("ring {ring} has {points} points; a ring needs at least 3")]
    TooFewPoints {
        /// The ring.
        ring: usize,
        /// Its number of points.
        points: usize,
    },
    /// A point is NaN or infinite.
    #[error("ring {ring} point {index} is not finite")]
    NonFinitePoint {
        /// The ring.
        ring: usize,
        /// The point's index in the ring.
        index: usize,
    },
    /// The anchor is NaN or infinite.
    #[error("the anchor is not finite")]
    NonFiniteAnchor,
    /// The footprint has more points than one mesh with 32-bit indices can hold.
    #[error("the footprint has {0} points, more than one building mesh can hold")]
    TooManyPoints(usize),
    /// A ring has no area once repeated and collinear points are removed.
    #[error("ring {ring} has zero area")]
    ZeroArea {
        /// The ring.
        ring: usize,
    },
    /// The holes take up the whole outer ring.
    #[error("the holes cover the outer ring: net area {area} m²")]
    NoNetArea {
        /// Outer area minus the holes' areas, m².
        area: f64,
    },
    /// The heights are not finite, or the top is not above the base.
    #[error("the top {top} is not above the base {base} (or one is not finite)")]
    BadHeights {
        /// The base height.
        base: f64,
        /// The eave height.
        top: f64,
    },
    /// The storey height is not a positive finite number.
    #[error("storey height {0} is not a positive number")]
    BadStoreyHeight(f64),
    /// A roof pitch is outside `(0, 90)` degrees.
    #[error("roof pitch {0}° is outside (0°, 90°)")]
    BadPitch(f64),
    /// Two ring edges cross or overlap.
    #[error("ring {first} crosses ring {second} (the same number: it crosses itself)")]
    RingsCross {
        /// The lower ring number.
        first: usize,
        /// The higher ring number.
        second: usize,
    },
    /// Two rings (or two stretches of one ring) touch at a point, which would make the wall
    /// corner there non-manifold.
    #[error("ring {first} touches ring {second} (the same number: it touches itself)")]
    RingsTouch {
        /// The lower ring number.
        first: usize,
        /// The higher ring number.
        second: usize,
    },
    /// Earcut gave up on the rings.
    #[error("triangulation failed: {0}")]
    Triangulation(String),
    /// The triangles do not cover the footprint: the rings cross themselves or each other, or
    /// a hole lies outside the outer ring.
    #[error(
        "the triangulation covers {covered} m² of a {expected} m² footprint: rings cross or overlap"
    )]
    Coverage {
        /// Area of the triangles, m².
        covered: f64,
        /// Net area of the rings, m².
        expected: f64,
    },
    /// A batch mesh would pass what 32-bit indices can address.
    #[error("the batch would hold {0} vertices, more than 32-bit indices can address")]
    TooManyVertices(usize),
}
