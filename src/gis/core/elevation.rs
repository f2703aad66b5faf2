//! "Select the elevation" (paper III.B): the ground height under a footprint, from a digital
//! elevation model given as a regular grid of heights ([`DemGrid`], e.g. read from a 16-bit
//! image or an array) or from any height function. A building stands at the lowest ground
//! point under its outer rings, so no corner floats.

use glam::DVec2;

use super::Polygon;

/// Why a DEM grid was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// The height count is not width × height.
    #[error("a {width}×{height} DEM needs {expected} heights, got {got}")]
    Size {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// width × height.
        expected: usize,
        /// Heights given.
        got: usize,
    },
    /// Fewer than 2×2 samples, or a cell size that is not a positive finite number.
    #[error("a DEM needs at least 2×2 samples and a positive cell size")]
    Degenerate,
}

/// Heights sampled on a regular grid in the local east-north frame (metres): sample `(i, j)`
/// lies at `origin + (i, j) × cell`, row `j` northward; heights are metres up.
#[derive(Debug, Clone, PartialEq)]
pub struct DemGrid {
    origin: DVec2,
    cell: f64,
    width: usize,
    height: usize,
    heights: Vec<f32>,
}

impl DemGrid {
    /// A grid of `width × height` samples, row by row from the south-west corner `origin`.
    ///
    /// ```
    /// use bevy_walkthrough::gis::elevation::DemGrid;
    /// use glam::DVec2;
    /// // A slope rising 1 m per metre eastward.
    /// let dem = DemGrid::new(DVec2::ZERO, 10.0, 3, 2, vec![0.0, 10.0, 20.0, 0.0, 10.0, 20.0]).unwrap();
    /// assert_eq!(dem.sample(DVec2::new(15.0, 5.0)), Some(15.0));
    /// assert_eq!(dem.sample(DVec2::new(25.0, 5.0)), None, "outside the grid");
    /// assert!(DemGrid::new(DVec2::ZERO, 1.0, 3, 2, vec![0.0; 5]).is_err());
    /// ```
    pub fn new(
        origin: DVec2,
        cell: f64,
        width: usize,
        height: usize,
        heights: Vec<f32>,
    ) -> Result<DemGrid, DemError> {
        if width < 2 || height < 2 || !(cell.is_finite() && cell > 0.0) || !origin.is_finite() {
            return Err(DemError::Degenerate);
        }
        let expected = width.checked_mul(height).ok_or(DemError::Degenerate)?;
        if heights.len() != expected {
            return Err(DemError::Size {
                width,
                height,
                expected,
                got: heights.len(),
            });
        }
        Ok(DemGrid {
            origin,
            cell,
            width,
            height,
            heights,
        })
    }

    /// The bilinearly interpolated height at `p`, `None` outside the grid or where a
    /// neighbouring sample is not finite (a no-data value).
    pub fn sample(&self, p: DVec2) -> Option<f64> {
        let g = (p - self.origin) / self.cell;
        let max = DVec2::new((self.width - 1) as f64, (self.height - 1) as f64);
        if !(g.x >= 0.0 && g.y >= 0.0 && g.x <= max.x && g.y <= max.y) {
            return None;
        }
        let (i, j) = (
            (g.x.floor() as usize).min(self.width - 2),
            (g.y.floor() as usize).min(self.height - 2),
        );
        let (fx, fy) = (g.x - i as f64, g.y - j as f64);
        let at = |di: usize, dj: usize| f64::from(self.heights[(j + dj) * self.width + i + di]);
        let bottom = at(0, 0) * (1.0 - fx) + at(1, 0) * fx;
        let top = at(0, 1) * (1.0 - fx) + at(1, 1) * fx;
        Some(bottom * (1.0 - fy) + top * fy).filter(|h| h.is_finite())
    }
}

/// The ground height a building on `polygons` stands at: the lowest of `ground` over every
/// outer-ring vertex, `None` when `ground` knows none of them.
///
/// ```
/// use bevy_walkthrough::gis::{Polygon, elevation::ground_under};
/// use glam::DVec2;
/// let square = Polygon { outer: vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y], holes: vec![] };
/// let slope = |p: DVec2| Some(2.0 + p.x);
/// assert_eq!(ground_under(&[square], slope), Some(2.0));
/// ```
pub fn ground_under(polygons: &[Polygon], ground: impl Fn(DVec2) -> Option<f64>) -> Option<f64> {
    polygons
        .iter()
        .flat_map(|p| p.outer.iter())
        .filter_map(|&v| ground(v))
        .reduce(f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_reproduces_a_plane_and_skips_no_data() {
        // h = 1 + 0.5 x - 0.25 y on a 4×3 grid of 2 m cells from (100, 50).
        let origin = DVec2::new(100.0, 50.0);
        let plane = |p: DVec2| 1.0 + 0.5 * (p.x - origin.x) - 0.25 * (p.y - origin.y);
        let mut heights = Vec::new();
        for j in 0..3 {
            for i in 0..4 {
                heights.push(plane(origin + DVec2::new(i as f64, j as f64) * 2.0) as f32);
            }
        }
        let mut dem = DemGrid::new(origin, 2.0, 4, 3, heights).unwrap();
        for p in [DVec2::new(101.3, 51.1), DVec2::new(106.0, 54.0), origin] {
            assert!((dem.sample(p).unwrap() - plane(p)).abs() < 1e-5, "{p}");
        }
        dem.heights[0] = f32::NAN;
        assert_eq!(dem.sample(origin + DVec2::splat(0.5)), None);
        assert!(dem.sample(DVec2::new(105.0, 53.0)).is_some());
    }

    #[test]
    fn degenerate_grids_are_errors() {
        assert_eq!(
            DemGrid::new(DVec2::ZERO, 0.0, 2, 2, vec![0.0; 4]),
            Err(DemError::Degenerate)
        );
        assert_eq!(
            DemGrid::new(DVec2::ZERO, 1.0, 1, 5, vec![0.0; 5]),
            Err(DemError::Degenerate)
        );
        assert!(matches!(
            DemGrid::new(DVec2::ZERO, 1.0, usize::MAX, 2, vec![]),
            Err(DemError::Degenerate)
        ));
    }
}
