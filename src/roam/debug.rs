//! Debug gizmos of the roam map (paper III.G, its region figure): the region tree coloured by
//! the rule E vs R chose, blocked cells, and every agent's path. [`RoamDebugSettings`]
//! switches them (the walkthrough panel flips `enabled`).

use bevy::prelude::*;

use super::Layer;
use super::agent::{Roam, RoamPath};
use super::hierarchy::Rule;
use super::map::RoamMap;

/// What the roam gizmos draw. Drawn only when the app has Bevy's gizmos.
///
/// ```
/// use bevy_walkthrough::roam::RoamDebugSettings;
/// let on = RoamDebugSettings { enabled: true, ..RoamDebugSettings::default() };
/// assert!(on.regions && on.paths && !on.blocked);
/// ```
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct RoamDebugSettings {
    /// Master switch (off by default).
    pub enabled: bool,
    /// Region outlines: green = straight (E = 0), blue = subdivided, orange = A*.
    pub regions: bool,
    /// A cross on every blocked cell (up to 20,000 of them).
    pub blocked: bool,
    /// Each agent's course (yellow) and waypoints, drawn on the nav grid's ground.
    pub paths: bool,
}

impl Default for RoamDebugSettings {
    fn default() -> Self {
        Self {
            enabled: false,
            regions: true,
            blocked: false,
            paths: true,
        }
    }
}

/// The gizmo colour of a rule.
pub fn rule_colour(rule: Rule) -> Color {
    match rule {
        Rule::Straight => Color::srgb(0.2, 0.8, 0.3),
        Rule::Subdivide => Color::srgb(0.3, 0.5, 1.0),
        Rule::AStar => Color::srgb(1.0, 0.5, 0.1),
    }
}

pub(super) fn gizmos_enabled(settings: Res<RoamDebugSettings>) -> bool {
    settings.enabled
}

/// Draws the first layer's regions and blocked cells, and every path.
pub(super) fn draw_gizmos(
    settings: Res<RoamDebugSettings>,
    map: Res<RoamMap>,
    paths: Query<(&RoamPath, Option<&Roam>)>,
    mut gizmos: Gizmos,
) {
    let lift = Vec3::Y * 0.03;
    if let Some(layer) = map.layers().first() {
        if settings.regions {
            draw_regions(layer, lift, &mut gizmos);
        }
        if settings.blocked {
            draw_blocked(layer, lift, &mut gizmos);
        }
    }
    if settings.paths {
        let yellow = Color::srgb(1.0, 0.9, 0.1);
        for (path, roam) in &paths {
            let rest = &path.points[path.next.saturating_sub(1).min(path.points.len())..];
            let layer = roam.map_or(map.layers().first(), |r| map.layer_for(r.radius));
            let on_ground = |p: Vec3| ground_point(layer, p) + lift;
            gizmos.linestrip(ground_polyline(layer, rest).map(|p| p + lift), yellow);
            for p in rest {
                gizmos.sphere(Isometry3d::from_translation(on_ground(*p)), 0.05, yellow);
            }
        }
    }
}

/// `p` dropped onto the ground of `layer` (kept where the grid has no ground there): agents
/// walk with a ground offset (a camera at eye height), their course is drawn on the ground.
fn ground_point(layer: Option<&Layer>, p: Vec3) -> Vec3 {
    let ground = layer.and_then(|l| l.nav().ground_at(l.nav().to_grid(p)));
    Vec3::new(p.x, ground.unwrap_or(p.y), p.z)
}

/// The course through `points` sampled about once a grid cell, each sample on the ground.
fn ground_polyline<'a>(
    layer: Option<&'a Layer>,
    points: &'a [Vec3],
) -> impl Iterator<Item = Vec3> + 'a {
    let step = layer.map_or(f32::INFINITY, |l| l.nav().settings().cell_size.max(1e-3));
    let segments = points.windows(2).flat_map(move |w| {
        let (a, b) = (w[0], w[1]);
        let n = ((a.xz().distance(b.xz()) / step).ceil() as usize).clamp(1, 512);
        (0..n).map(move |i| a.lerp(b, i as f32 / n as f32))
    });
    segments
        .chain(points.last().copied())
        .map(move |p| ground_point(layer, p))
}

fn draw_regions(layer: &Layer, lift: Vec3, gizmos: &mut Gizmos) {
    let nav = layer.nav();
    for region in layer.planner().regions() {
        let (lo, hi) = nav.rect_to_world(region.rect);
        let centre = (region.rect.min + region.rect.max).as_vec2() * 0.5;
        let y = nav.ground_at(centre).unwrap_or(0.0) + lift.y * (1.0 + region.depth as f32);
        let corners = [
            Vec3::new(lo.x, y, lo.y),
            Vec3::new(hi.x, y, lo.y),
            Vec3::new(hi.x, y, hi.y),
            Vec3::new(lo.x, y, hi.y),
            Vec3::new(lo.x, y, lo.y),
        ];
        gizmos.linestrip(corners, rule_colour(region.rule));
    }
}

fn draw_blocked(layer: &Layer, lift: Vec3, gizmos: &mut Gizmos) {
    let nav = layer.nav();
    let grid = nav.grid();
    let half = nav.settings().cell_size * 0.35;
    let red = Color::srgb(0.9, 0.1, 0.1);
    let blocked = (0..grid.len()).filter(|&i| grid.blocked_flags()[i]);
    for i in blocked.take(20_000) {
        let c = nav.to_world(grid.cell(i).as_vec2() + 0.5) + lift;
        gizmos.line(
            c - Vec3::new(half, 0.0, half),
            c + Vec3::new(half, 0.0, half),
            red,
        );
        gizmos.line(
            c - Vec3::new(half, 0.0, -half),
            c + Vec3::new(half, 0.0, -half),
            red,
        );
    }
}
