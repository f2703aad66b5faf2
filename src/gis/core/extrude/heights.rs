//! Step 3: the roof as a height function over the footprint, and which roof fits.
//!
//! A roof is `h(p) = eave + slope · min_k d_k(p)`, where `d_k(p)` is how far `p` lies inside
//! side `k` of the footprint's minimum-area bounding rectangle. No sides is a flat roof; the
//! two long sides a gable roof (the minimum switches at the ridge, the long centre line); all
//! four a hip roof (it also switches on the four corner bisectors, the hips). Each side is one
//! roof plane, every plane has the same slope, and `h` is continuous, so walls that follow it
//! meet the roof planes exactly. The footprint lies inside the rectangle, so `h >= eave`
//! everywhere and `h = eave` on the rectangle's sides.

use glam::DVec2;

use super::obb::{Rect, min_area_rect};
use super::rings::Rings;
use super::{BuildingShape, MIN_RECTANGULARITY, Roof, RoofFallback, RoofKind};

/// Points nearer than this to a crease (in metres of `d_i − d_j`) count as on it, so no cut
/// point lands within half a millimetre of another point, where the `f32` mesh would merge
/// them; the roof planes stay planar to `tan(pitch)` millimetres.
const CREASE_SNAP: f64 = 1e-3;

/// One side of the bounding rectangle: the line `p · normal = offset`, normal pointing out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Side {
    /// Outward unit normal.
    pub normal: DVec2,
    /// Distance of the line from the anchor along `normal`.
    pub offset: f64,
}

impl Side {
    /// How far `p` lies inside the side.
    pub fn inside(&self, p: DVec2) -> f64 {
        self.offset - p.dot(self.normal)
    }
}

/// A roof height function (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Heights {
    /// Height of the eaves.
    pub eave: f64,
    /// Rise per metre of every roof plane (`tan(pitch)`).
    pub slope: f64,
    /// The rectangle sides that make roof planes; empty for a flat roof.
    pub sides: Vec<Side>,
    /// Pairs of sides whose planes may meet: the lines `d_i = d_j` to cut the footprint along.
    pub creases: Vec<(usize, usize)>,
    /// Points nearer than this (metres) to a crease count as on it.
    pub tolerance: f64,
    /// Height of the ridge above the eaves.
    pub ridge: f64,
}

impl Heights {
    /// A flat roof at `top`.
    pub fn flat(top: f64) -> Self {
        Heights {
            eave: top,
            slope: 0.0,
            sides: Vec::new(),
            creases: Vec::new(),
            tolerance: 0.0,
            ridge: 0.0,
        }
    }

    /// A gable (`hip == false`) or hip roof over `rect` from `eave`, rising `slope` per metre.
    pub fn sloped(rect: &Rect, eave: f64, slope: f64, hip: bool) -> Self {
        let side = |normal: DVec2, half: f64| Side {
            normal,
            offset: rect.center.dot(normal) + half,
        };
        let (long, short) = (rect.long_axis, rect.short_axis());
        let mut sides = vec![side(short, rect.half_short), side(-short, rect.half_short)];
        let mut creases = vec![(0, 1)];
        if hip {
            sides.extend([side(long, rect.half_long), side(-long, rect.half_long)]);
            // The short sides' planes never meet each other (the long axis is the long one).
            creases.extend([(0, 2), (0, 3), (1, 2), (1, 3)]);
        }
        Heights {
            eave,
            slope,
            sides,
            creases,
            tolerance: CREASE_SNAP,
            ridge: slope * rect.half_short,
        }
    }

    /// The roof height over `p`.
    pub fn at(&self, p: DVec2) -> f64 {
        match self.sides.iter().map(|s| s.inside(p)).reduce(f64::min) {
            Some(d) => self.eave + self.slope * d,
            None => self.eave,
        }
    }

    /// The index of the roof plane over `p` (the side it is least inside); 0 when flat.
    pub fn plane_at(&self, p: DVec2) -> usize {
        let inside = self.sides.iter().map(|s| s.inside(p));
        inside
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(k, _)| k)
    }

    /// The side of plane `k`, `None` for a flat roof.
    pub fn plane_side(&self, k: usize) -> Option<&Side> {
        self.sides.get(k)
    }

    /// Where `p` lies against crease `c`: zero on it, positive where the crease's first side is
    /// the nearer one.
    pub fn crease(&self, c: usize, p: DVec2) -> f64 {
        let (i, j) = self.creases[c];
        self.sides[j].inside(p) - self.sides[i].inside(p)
    }

    /// The ridge's height above the eaves; 0 for a flat roof.
    pub fn ridge_height(&self) -> f64 {
        self.ridge
    }
}

/// The roof that was chosen for one footprint.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Choice {
    /// Its height function.
    pub heights: Heights,
    /// Its kind.
    pub kind: RoofKind,
    /// Why a sloped roof fell back to flat.
    pub fallback: Option<RoofFallback>,
}

/// The requested roof if it fits the footprint, else a flat one and the reason: gable and hip
/// roofs need a footprint without holes whose area is at least [`MIN_RECTANGULARITY`] of its
/// minimum-area bounding rectangle's.
pub(super) fn choose(rings: &Rings, shape: &BuildingShape) -> Choice {
    let flat = |fallback| Choice {
        heights: Heights::flat(shape.top),
        kind: RoofKind::Flat,
        fallback,
    };
    let (kind, pitch) = match shape.roof {
        Roof::Flat => return flat(None),
        Roof::Gable { pitch } => (RoofKind::Gable, pitch),
        Roof::Hip { pitch } => (RoofKind::Hip, pitch),
    };
    if rings.has_holes() {
        return flat(Some(RoofFallback::Holes));
    }
    let rect = min_area_rect(rings.outer());
    let rectangularity = rect.map_or(0.0, |r| rings.area / r.area());
    let (Some(rect), true) = (rect, rectangularity >= MIN_RECTANGULARITY) else {
        return flat(Some(RoofFallback::NotRectangular { rectangularity }));
    };
    let slope = pitch.to_radians().tan();
    Choice {
        heights: Heights::sloped(&rect, shape.top, slope, kind == RoofKind::Hip),
        kind,
        fallback: None,
    }
}
