//! Scene geometry → walkable [`Grid`] (paper III.G: the scene model "regarded as a complete
//! map" of free and obstacle nodes). Pure: world-space triangles in, cells out; the Bevy
//! adapter extracts triangles from meshes (.3ds, glTF or procedural) and their transforms.
//!
//! Stages ([`NavGrid::build`], and [`NavGrid::rebuild`] for a rectangle):
//! 1. **Ground.** Each cell centre takes the highest walkable triangle under it (Y up,
//!    barycentric height). A cell with no ground under it is blocked.
//! 2. **Obstacles.** Each obstacle triangle is clipped to every closed cell square it
//!    overlaps (Sutherland–Hodgman in XZ; geometry exactly on a cell border counts for both
//!    cells, erring on the blocked side); it blocks the cell if the clipped part's height range meets
//!    the band `[ground + step_height, ground + agent_height]` — low kerbs and high ceilings
//!    do not block, walls and furniture do.
//! 3. **Ledges.** A cell whose ground differs from an orthogonal neighbour's by more than
//!    `step_height` is blocked (the grid blocks cells, not moves).
//! 4. **Inflation.** Every cell whose centre lies within `agent_radius` of a blocked cell's
//!    square is blocked too, so an agent centred on a free cell never overlaps an obstacle.
//!
//! When an obstacle moves, [`NavGrid::dirty_rect`] gives the cells that may change (old and
//! new footprints, grown by the inflation reach) and [`NavGrid::rebuild`] recomputes just
//! those, returning the [`CellChange`]s to feed `Hierarchy::apply`.

use glam::{UVec2, Vec2, Vec3};

use super::grid::{CellChange, CellRect, Grid};

/// A world-space triangle.
pub type Triangle = [Vec3; 3];

/// Largest grid [`NavGrid::build`] accepts (cells).
pub const MAX_CELLS: usize = 1 << 24;

/// Grid layout and agent size, in world units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavGridSettings {
    /// Side of a cell.
    pub cell_size: f32,
    /// XZ corner of cell (0, 0): smallest X, smallest Z.
    pub min: Vec2,
    /// Opposite XZ corner.
    pub max: Vec2,
    /// Agent radius (obstacles are inflated by it).
    pub agent_radius: f32,
    /// Agent height: obstacles above `ground + agent_height` do not block.
    pub agent_height: f32,
    /// Largest step: obstacles below `ground + step_height` do not block.
    pub step_height: f32,
}

/// Why a nav grid could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavGridError {
    /// A size or bound is zero, negative or not finite.
    #[error("invalid nav grid settings: {0}")]
    InvalidSettings(&'static str),
    /// The bounds and cell size ask for too many cells.
    #[error("{width}x{height} cells is more than the {MAX_CELLS} allowed")]
    TooLarge {
        /// Cells across X.
        width: u64,
        /// Cells across Z.
        height: u64,
    },
}

/// A rasterised walkable grid with its world mapping.
#[derive(Debug, Clone, PartialEq)]
pub struct NavGrid {
    settings: NavGridSettings,
    ground: Vec<f32>,
    grid: Grid,
}

fn validate(s: &NavGridSettings) -> Result<(u32, u32), NavGridError> {
    let bad = |why| Err(NavGridError::InvalidSettings(why));
    let finite = [s.cell_size, s.agent_radius, s.agent_height, s.step_height]
        .iter()
        .all(|v| v.is_finite());
    if !finite || !s.min.is_finite() || !s.max.is_finite() {
        return bad("every value must be finite");
    }
    if s.cell_size <= 0.0
        || s.agent_radius < 0.0
        || s.step_height < 0.0
        || s.agent_height <= s.step_height
    {
        return bad("need cell_size > 0, radius >= 0, 0 <= step_height < agent_height");
    }
    if s.max.cmple(s.min).any() {
        return bad("max must exceed min on X and Z");
    }
    let cells = ((s.max - s.min) / s.cell_size).ceil();
    let (w, h) = (cells.x as u64, cells.y as u64);
    if w.saturating_mul(h) > MAX_CELLS as u64 {
        return Err(NavGridError::TooLarge {
            width: w,
            height: h,
        });
    }
    Ok((w as u32, h as u32))
}

impl NavGrid {
    /// Rasterises `ground` and `obstacles` (see the module docs).
    ///
    /// ```
    /// use bevy_walkthrough::roam::navgrid::{NavGrid, NavGridSettings};
    /// use glam::{Vec2, Vec3};
    /// let floor = [[Vec3::new(0., 0., 0.), Vec3::new(10., 0., 0.), Vec3::new(0., 0., 10.)],
    ///              [Vec3::new(10., 0., 0.), Vec3::new(10., 0., 10.), Vec3::new(0., 0., 10.)]];
    /// // A vertical wall at x = 5 from z = 0 to z = 6, 2 high.
    /// let wall = [[Vec3::new(5., 0., 0.), Vec3::new(5., 2., 0.), Vec3::new(5., 0., 6.)],
    ///             [Vec3::new(5., 2., 0.), Vec3::new(5., 2., 6.), Vec3::new(5., 0., 6.)]];
    /// let settings = NavGridSettings { cell_size: 0.5, min: Vec2::ZERO, max: Vec2::splat(10.),
    ///     agent_radius: 0.3, agent_height: 1.8, step_height: 0.3 };
    /// let nav = NavGrid::build(settings, &floor, &wall).unwrap();
    /// let near_wall = nav.world_to_cell(Vec3::new(5.1, 0., 3.)).unwrap();
    /// assert!(nav.grid().is_blocked(near_wall));
    /// assert!(nav.grid().is_free(nav.world_to_cell(Vec3::new(5.1, 0., 8.)).unwrap()));
    /// ```
    pub fn build(
        settings: NavGridSettings,
        ground: &[Triangle],
        obstacles: &[Triangle],
    ) -> Result<Self, NavGridError> {
        let (w, h) = validate(&settings)?;
        let mut nav = Self {
            settings,
            ground: vec![f32::NAN; w as usize * h as usize],
            grid: Grid::from_blocked(w, h, vec![true; w as usize * h as usize]),
        };
        nav.rebuild(nav.grid.bounds(), ground, obstacles);
        Ok(nav)
    }

    /// The walkable grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &NavGridSettings {
        &self.settings
    }

    /// Ground height at a cell's centre (`None` where there is no ground).
    pub fn ground_height(&self, cell: UVec2) -> Option<f32> {
        let y = *self
            .ground
            .get(self.grid.contains(cell).then(|| self.grid.index(cell))?)?;
        y.is_finite().then_some(y)
    }

    /// The cell under a world position (its Y is ignored), if inside the bounds.
    pub fn world_to_cell(&self, p: Vec3) -> Option<UVec2> {
        let c = (Vec2::new(p.x, p.z) - self.settings.min) / self.settings.cell_size;
        if c.x < 0.0 || c.y < 0.0 || !c.is_finite() {
            return None;
        }
        let cell = c.floor().as_uvec2();
        self.grid.contains(cell).then_some(cell)
    }

    /// A cell's centre in world space, at its ground height (0 where there is none).
    pub fn cell_to_world(&self, cell: UVec2) -> Vec3 {
        let xz = self.settings.min + (cell.as_vec2() + 0.5) * self.settings.cell_size;
        Vec3::new(xz.x, self.ground_height(cell).unwrap_or(0.0), xz.y)
    }

    /// A world position in grid units (cell `(x, y)` covers `[x, x + 1) × [y, y + 1)`; Y is
    /// ignored), for `follow` and `smoothing::segment_clear`.
    ///
    /// ```
    /// use bevy_walkthrough::roam::navgrid::{NavGrid, NavGridSettings};
    /// use glam::{Vec2, Vec3};
    /// let s = NavGridSettings { cell_size: 0.5, min: Vec2::new(-2.0, 0.0), max: Vec2::splat(2.0),
    ///     agent_radius: 0.0, agent_height: 1.8, step_height: 0.3 };
    /// let nav = NavGrid::build(s, &[], &[]).unwrap();
    /// assert_eq!(nav.to_grid(Vec3::new(-1.0, 7.0, 0.25)), Vec2::new(2.0, 0.5));
    /// assert_eq!(nav.to_world(Vec2::new(2.0, 0.5)), Vec3::new(-1.0, 0.0, 0.25));
    /// ```
    pub fn to_grid(&self, p: Vec3) -> Vec2 {
        (Vec2::new(p.x, p.z) - self.settings.min) / self.settings.cell_size
    }

    /// A point in grid units back in world space, on the ground ([`NavGrid::ground_at`],
    /// 0 where there is none).
    pub fn to_world(&self, g: Vec2) -> Vec3 {
        let xz = self.settings.min + g * self.settings.cell_size;
        Vec3::new(xz.x, self.ground_at(g).unwrap_or(0.0), xz.y)
    }

    /// Ground height at a point in grid units: bilinear between the four nearest cell
    /// centres that have ground, the containing cell's own height where none of them do.
    ///
    /// ```
    /// use bevy_walkthrough::roam::navgrid::{NavGrid, NavGridSettings};
    /// use glam::{Vec2, Vec3};
    /// // A ramp rising 0.1 per unit along X.
    /// let ramp = [[Vec3::new(0., 0., 0.), Vec3::new(4., 0.4, 0.), Vec3::new(0., 0., 4.)],
    ///             [Vec3::new(4., 0.4, 0.), Vec3::new(4., 0.4, 4.), Vec3::new(0., 0., 4.)]];
    /// let s = NavGridSettings { cell_size: 1.0, min: Vec2::ZERO, max: Vec2::splat(4.0),
    ///     agent_radius: 0.0, agent_height: 1.8, step_height: 0.3 };
    /// let nav = NavGrid::build(s, &ramp, &[]).unwrap();
    /// assert!((nav.ground_at(Vec2::new(2.0, 2.0)).unwrap() - 0.2).abs() < 1e-5);
    /// ```
    pub fn ground_at(&self, g: Vec2) -> Option<f32> {
        let own = self.ground_height(g.floor().max(Vec2::ZERO).as_uvec2());
        let base = (g - 0.5).floor();
        let f = g - 0.5 - base;
        let mut sum = (0.0, 0.0);
        for (dx, dy, w) in [
            (0, 0, (1.0 - f.x) * (1.0 - f.y)),
            (1, 0, f.x * (1.0 - f.y)),
            (0, 1, (1.0 - f.x) * f.y),
            (1, 1, f.x * f.y),
        ] {
            let c = base + Vec2::new(dx as f32, dy as f32);
            let h = (c.cmpge(Vec2::ZERO).all())
                .then(|| self.ground_height(c.as_uvec2()))
                .flatten();
            if let Some(h) = h.filter(|_| w > 0.0) {
                sum = (sum.0 + w * h, sum.1 + w);
            }
        }
        if sum.1 > 1e-6 {
            Some(sum.0 / sum.1)
        } else {
            own
        }
    }

    /// The XZ corners (min, max) of a rectangle of cells, in world units.
    pub fn rect_to_world(&self, rect: CellRect) -> (Vec2, Vec2) {
        let s = &self.settings;
        (
            s.min + rect.min.as_vec2() * s.cell_size,
            s.min + rect.max.as_vec2() * s.cell_size,
        )
    }

    /// Cells within the inflation reach of a cell (in cells, rounded up).
    fn reach(&self) -> u32 {
        (self.settings.agent_radius / self.settings.cell_size).ceil() as u32 + 1
    }

    /// The cells whose state may change when an obstacle's triangles go from `old` to `new`:
    /// both footprints, grown by the inflation reach. `None` if neither touches the grid.
    ///
    /// ```
    /// use bevy_walkthrough::roam::navgrid::{NavGrid, NavGridSettings, Triangle};
    /// use glam::{Vec2, Vec3};
    /// let floor: Vec<Triangle> = vec![
    ///     [Vec3::ZERO, Vec3::new(8., 0., 0.), Vec3::new(0., 0., 8.)],
    ///     [Vec3::new(8., 0., 0.), Vec3::new(8., 0., 8.), Vec3::new(0., 0., 8.)],
    /// ];
    /// // A thin upright post (two crossed triangles), first at x = 2.5, then at x = 5.5.
    /// let post = |x: f32| -> Vec<Triangle> { vec![
    ///     [Vec3::new(x - 0.2, 0., 2.5), Vec3::new(x + 0.2, 0., 2.5), Vec3::new(x, 1., 2.5)],
    ///     [Vec3::new(x, 0., 2.3), Vec3::new(x, 0., 2.7), Vec3::new(x, 1., 2.5)],
    /// ] };
    /// let s = NavGridSettings { cell_size: 1., min: Vec2::ZERO, max: Vec2::splat(8.),
    ///     agent_radius: 0.0, agent_height: 1.8, step_height: 0.3 };
    /// let mut nav = NavGrid::build(s, &floor, &post(2.5)).unwrap();
    /// let dirty = nav.dirty_rect(&post(2.5), &post(5.5)).unwrap();
    /// let changes = nav.rebuild(dirty, &floor, &post(5.5));
    /// assert_eq!(changes.len(), 2); // (2, 2) freed, (5, 2) blocked
    /// assert_eq!(nav.world_to_cell(Vec3::new(5.5, 0., 2.5)), Some(glam::UVec2::new(5, 2)));
    /// assert!(nav.grid().is_blocked(glam::UVec2::new(5, 2)));
    /// ```
    pub fn dirty_rect(&self, old: &[Triangle], new: &[Triangle]) -> Option<CellRect> {
        let rect = old
            .iter()
            .chain(new)
            .filter_map(|t| self.footprint(t))
            .reduce(|a, b| a.union(&b))?;
        Some(rect.grown(self.reach(), self.grid.width(), self.grid.height()))
    }

    /// Cells whose squares a triangle's XZ bounding box overlaps.
    fn footprint(&self, t: &Triangle) -> Option<CellRect> {
        let s = &self.settings;
        let lo = (Vec2::new(
            t[0].x.min(t[1].x).min(t[2].x),
            t[0].z.min(t[1].z).min(t[2].z),
        ) - s.min)
            / s.cell_size;
        let hi = (Vec2::new(
            t[0].x.max(t[1].x).max(t[2].x),
            t[0].z.max(t[1].z).max(t[2].z),
        ) - s.min)
            / s.cell_size;
        let size = Vec2::new(self.grid.width() as f32, self.grid.height() as f32);
        if !lo.is_finite() || !hi.is_finite() || hi.cmplt(Vec2::ZERO).any() || lo.cmpge(size).any()
        {
            return None;
        }
        let lo = lo.max(Vec2::ZERO).floor().as_uvec2();
        let hi = (hi.floor() + 1.0).min(size).as_uvec2();
        Some(CellRect::new(lo, hi))
    }

    /// Recomputes the cells of `rect` from the full current geometry and returns what
    /// changed. Ground and obstacles are re-rasterised over `rect` grown by the inflation
    /// reach, so inflation near the rectangle's edge is right.
    pub fn rebuild(
        &mut self,
        rect: CellRect,
        ground: &[Triangle],
        obstacles: &[Triangle],
    ) -> Vec<CellChange> {
        let (w, h) = (self.grid.width(), self.grid.height());
        let outer = rect.grown(self.reach() + 1, w, h);
        let heights = self.rasterise_ground(outer, ground);
        for (i, &y) in heights.iter().enumerate() {
            let c = outer.at(i);
            let at = self.grid.index(c);
            self.ground[at] = y;
        }
        let raw = self.raw_blocked(outer, obstacles);
        let stencil = self.stencil();
        let mut changes = Vec::new();
        for y in rect.min.y..rect.max.y {
            for x in rect.min.x..rect.max.x {
                let c = UVec2::new(x, y);
                let blocked = stencil.iter().any(|&(dx, dy)| {
                    let n = UVec2::new(x.wrapping_add_signed(dx), y.wrapping_add_signed(dy));
                    outer.contains(n) && raw[outer.local(n)]
                });
                changes.extend(self.grid.set_blocked(c, blocked));
            }
        }
        changes
    }

    /// Highest ground under each cell centre of `rect` (`NaN` where none).
    fn rasterise_ground(&self, rect: CellRect, ground: &[Triangle]) -> Vec<f32> {
        let mut heights = vec![f32::NAN; rect.area()];
        for t in ground {
            let Some(fp) = self.footprint(t) else {
                continue;
            };
            for y in fp.min.y.max(rect.min.y)..fp.max.y.min(rect.max.y) {
                for x in fp.min.x.max(rect.min.x)..fp.max.x.min(rect.max.x) {
                    let c = UVec2::new(x, y);
                    let centre = self.cell_to_world_xz(c);
                    if let Some(h) = height_at(t, centre) {
                        let slot = &mut heights[rect.local(c)];
                        if slot.is_nan() || h > *slot {
                            *slot = h;
                        }
                    }
                }
            }
        }
        heights
    }

    fn cell_to_world_xz(&self, c: UVec2) -> Vec2 {
        self.settings.min + (c.as_vec2() + 0.5) * self.settings.cell_size
    }

    /// Blocked before inflation: no ground, a ledge, or an obstacle in the height band.
    fn raw_blocked(&self, rect: CellRect, obstacles: &[Triangle]) -> Vec<bool> {
        let s = self.settings;
        let ground = |c: UVec2| self.ground[self.grid.index(c)];
        let mut raw: Vec<bool> = (0..rect.area())
            .map(|i| {
                let c = rect.at(i);
                let g = ground(c);
                let ledge = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                    self.grid
                        .offset(c, dx, dy)
                        .is_some_and(|n| (ground(n) - g).abs() > s.step_height)
                });
                !g.is_finite() || ledge
            })
            .collect();
        for t in obstacles {
            let Some(fp) = self.footprint(t) else {
                continue;
            };
            for y in fp.min.y.max(rect.min.y)..fp.max.y.min(rect.max.y) {
                for x in fp.min.x.max(rect.min.x)..fp.max.x.min(rect.max.x) {
                    let c = UVec2::new(x, y);
                    let (lo, hi) = (self.settings.min + c.as_vec2() * s.cell_size, s.cell_size);
                    let g = ground(c);
                    let blocks = clipped_height_range(t, lo, lo + hi).is_some_and(|(y0, y1)| {
                        y1 >= g + s.step_height && y0 <= g + s.agent_height
                    });
                    raw[rect.local(c)] |= blocks;
                }
            }
        }
        raw
    }

    /// Offsets of blocked cells that block a cell: their square within `agent_radius` of
    /// its centre.
    fn stencil(&self) -> Vec<(i32, i32)> {
        let (r, cs) = (self.settings.agent_radius, self.settings.cell_size);
        let n = self.reach() as i32;
        let near = |d: i32| ((d.abs() as f32 - 0.5) * cs).max(0.0);
        (-n..=n)
            .flat_map(|dy| (-n..=n).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| (dx, dy) == (0, 0) || near(dx).hypot(near(dy)) < r)
            .collect()
    }
}

/// Height of the triangle above XZ point `p`, if `p` lies in its XZ projection.
fn height_at(t: &Triangle, p: Vec2) -> Option<f32> {
    let [a, b, c] = t.map(|v| Vec2::new(v.x, v.z));
    let area = (b - a).perp_dot(c - a);
    if area.abs() < 1e-12 {
        return None;
    }
    let u = (c - b).perp_dot(p - b) / area;
    let v = (a - c).perp_dot(p - c) / area;
    let w = 1.0 - u - v;
    let eps = -1e-5;
    (u >= eps && v >= eps && w >= eps).then(|| u * t[0].y + v * t[1].y + w * t[2].y)
}

/// Clips a triangle to the XZ box `[lo, hi]` and returns the Y range of what is left.
fn clipped_height_range(t: &Triangle, lo: Vec2, hi: Vec2) -> Option<(f32, f32)> {
    let mut poly: Vec<Vec3> = t.to_vec();
    // Each plane: (axis 0 = X, 2 = Z, bound, keep the side where value >= bound if `lower`).
    for (axis, bound, lower) in [
        (0, lo.x, true),
        (0, hi.x, false),
        (2, lo.y, true),
        (2, hi.y, false),
    ] {
        let inside = |v: &Vec3| {
            if lower {
                v[axis] >= bound
            } else {
                v[axis] <= bound
            }
        };
        let mut out = Vec::with_capacity(poly.len() + 2);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            if inside(&p) {
                out.push(p);
            }
            if inside(&p) != inside(&q) {
                let k = (bound - p[axis]) / (q[axis] - p[axis]);
                out.push(p.lerp(q, k));
            }
        }
        poly = out;
        if poly.is_empty() {
            return None;
        }
    }
    let y0 = poly.iter().map(|v| v.y).fold(f32::INFINITY, f32::min);
    let y1 = poly.iter().map(|v| v.y).fold(f32::NEG_INFINITY, f32::max);
    Some((y0, y1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(x0: f32, z0: f32, x1: f32, z1: f32, y: f32) -> [Triangle; 2] {
        let (a, b, c, d) = (
            Vec3::new(x0, y, z0),
            Vec3::new(x1, y, z0),
            Vec3::new(x1, y, z1),
            Vec3::new(x0, y, z1),
        );
        [[a, b, c], [a, c, d]]
    }

    /// An axis-aligned box as 12 triangles.
    fn cuboid(min: Vec3, max: Vec3) -> Vec<Triangle> {
        let v = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let faces = [
            [
                v(false, false, false),
                v(true, false, false),
                v(true, true, false),
                v(false, true, false),
            ],
            [
                v(false, false, true),
                v(true, false, true),
                v(true, true, true),
                v(false, true, true),
            ],
            [
                v(false, false, false),
                v(false, false, true),
                v(false, true, true),
                v(false, true, false),
            ],
            [
                v(true, false, false),
                v(true, false, true),
                v(true, true, true),
                v(true, true, false),
            ],
            [
                v(false, true, false),
                v(true, true, false),
                v(true, true, true),
                v(false, true, true),
            ],
            [
                v(false, false, false),
                v(true, false, false),
                v(true, false, true),
                v(false, false, true),
            ],
        ];
        faces
            .iter()
            .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
            .collect()
    }

    fn settings(radius: f32) -> NavGridSettings {
        NavGridSettings {
            cell_size: 1.0,
            min: Vec2::ZERO,
            max: Vec2::splat(10.0),
            agent_radius: radius,
            agent_height: 2.0,
            step_height: 0.25,
        }
    }

    #[test]
    fn boxes_block_by_height_band() {
        let floor = quad(0.0, 0.0, 10.0, 10.0, 0.0);
        let mut obstacles = cuboid(Vec3::new(2.2, 0.0, 2.2), Vec3::new(3.8, 1.0, 3.8));
        obstacles.extend(cuboid(Vec3::new(6.2, 0.0, 6.2), Vec3::new(7.8, 0.1, 7.8))); // a kerb
        obstacles.extend(cuboid(Vec3::new(6.2, 3.0, 1.2), Vec3::new(7.8, 4.0, 2.8))); // a balcony
        let nav = NavGrid::build(settings(0.0), &floor, &obstacles).unwrap();
        let g = nav.grid();
        assert!(g.is_blocked(UVec2::new(2, 2)) && g.is_blocked(UVec2::new(3, 3)));
        assert!(g.is_free(UVec2::new(1, 1)) && g.is_free(UVec2::new(5, 3)));
        assert!(
            g.is_free(UVec2::new(6, 6)),
            "a kerb lower than a step does not block"
        );
        assert!(
            g.is_free(UVec2::new(7, 2)),
            "a balcony above the agent does not block"
        );
    }

    #[test]
    fn inflation_blocks_cells_within_the_radius() {
        let floor = quad(0.0, 0.0, 10.0, 10.0, 0.0);
        let post = cuboid(Vec3::new(5.2, 0.0, 5.2), Vec3::new(5.8, 1.0, 5.8));
        let thin = NavGrid::build(settings(0.4), &floor, &post).unwrap();
        let fat = NavGrid::build(settings(1.55), &floor, &post).unwrap();
        let blocked = |n: &NavGrid| n.grid().blocked_flags().iter().filter(|b| **b).count();
        // Radius 0.4: the post's neighbours stay free (the nearest centres are 0.5 from its cell).
        assert_eq!(blocked(&thin), 1);
        // Radius 1.55: the 3x3 block (corner centres are 0.71 away) and the 4 cells two steps
        // away orthogonally (1.5); the (2, 1) knight cells are 1.58 away.
        assert_eq!(blocked(&fat), 9 + 4);
        assert!(fat.grid().is_free(UVec2::new(7, 7)));
    }

    #[test]
    fn no_ground_and_ledges_block() {
        let mut floor = quad(0.0, 0.0, 6.0, 10.0, 0.0).to_vec();
        floor.extend(quad(6.0, 0.0, 8.0, 10.0, 1.0)); // a 1-unit terrace, no ground past x = 8
        let nav = NavGrid::build(settings(0.0), &floor, &[]).unwrap();
        let g = nav.grid();
        assert!(g.is_free(UVec2::new(2, 2)));
        assert!(
            g.is_blocked(UVec2::new(5, 2)) && g.is_blocked(UVec2::new(6, 2)),
            "ledge"
        );
        assert!(g.is_free(UVec2::new(7, 2)));
        assert!(g.is_blocked(UVec2::new(9, 2)), "no ground");
        assert_eq!(nav.ground_height(UVec2::new(7, 2)), Some(1.0));
        assert_eq!(nav.ground_height(UVec2::new(9, 2)), None);
    }

    #[test]
    fn moving_an_obstacle_rebuilds_only_its_dirty_rect_and_matches_a_fresh_build() {
        let floor = quad(0.0, 0.0, 10.0, 10.0, 0.0);
        let before = cuboid(Vec3::new(1.2, 0.0, 1.2), Vec3::new(1.8, 1.0, 1.8));
        let after = cuboid(Vec3::new(6.2, 0.0, 6.2), Vec3::new(6.8, 1.0, 6.8));
        let mut nav = NavGrid::build(settings(0.6), &floor, &before).unwrap();
        let dirty = nav.dirty_rect(&before, &after).unwrap();
        let changes = nav.rebuild(dirty, &floor, &after);
        let fresh = NavGrid::build(settings(0.6), &floor, &after).unwrap();
        assert_eq!(nav.grid(), fresh.grid());
        assert!(changes.iter().all(|c| dirty.contains(c.cell)));
        // Radius 0.6 blocks the post's cell and its 4 orthogonal neighbours (0.5 away), not
        // the diagonal ones (0.71): 5 cells freed, 5 blocked.
        assert_eq!(changes.len(), 2 * 5);
    }

    #[test]
    fn world_cell_round_trip_and_bad_settings() {
        let nav = NavGrid::build(settings(0.0), &quad(0.0, 0.0, 10.0, 10.0, 0.5), &[]).unwrap();
        let c = UVec2::new(3, 7);
        assert_eq!(nav.world_to_cell(nav.cell_to_world(c)), Some(c));
        assert_eq!(nav.cell_to_world(c), Vec3::new(3.5, 0.5, 7.5));
        assert_eq!(nav.world_to_cell(Vec3::new(-0.1, 0.0, 1.0)), None);
        assert_eq!(nav.world_to_cell(Vec3::new(10.0, 0.0, 1.0)), None);
        let mut s = settings(0.0);
        s.cell_size = 0.0;
        assert!(NavGrid::build(s, &[], &[]).is_err());
        s.cell_size = 1e-6;
        assert!(matches!(
            NavGrid::build(s, &[], &[]),
            Err(NavGridError::TooLarge { .. })
        ));
        s.cell_size = f32::NAN;
        assert!(NavGrid::build(s, &[], &[]).is_err());
    }

    #[test]
    fn clipping_keeps_the_height_inside_the_cell() {
        // A ramp from y = 0 at x = 0 to y = 10 at x = 10: within x in [2, 3] it spans y 2..3.
        let ramp = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(0.0, 0.0, 10.0),
        ];
        let (y0, y1) =
            clipped_height_range(&ramp, Vec2::new(2.0, 0.0), Vec2::new(3.0, 1.0)).unwrap();
        assert!((y0 - 2.0).abs() < 1e-5 && (y1 - 3.0).abs() < 1e-5);
        assert!(clipped_height_range(&ramp, Vec2::new(20.0, 0.0), Vec2::new(21.0, 1.0)).is_none());
    }
}
