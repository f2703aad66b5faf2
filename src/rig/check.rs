//! The plausibility check wired into the app: every rig's current pose is checked each frame
//! ([`check_poses`] → [`PoseReport`]), offending joints are highlighted (their bone proxies
//! turn red) and, with gizmos available, the centre of mass, the support polygon and the
//! offending joints are drawn ([`draw_rig_gizmos`]).

use bevy::prelude::*;

use super::character::Rig;
use super::editor::{PoseEditor, SelectedJoint};
use super::picking::{BoneProxy, ProxyMaterials};
use super::plausibility::{Issue, LimitTable, PlausibilitySettings, Report, check_pose_named};

/// The limit table and physical settings of the check.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct PlausibilityConfig {
    /// Per-joint limits (humanoid defaults; tunable).
    pub table: LimitTable,
    /// Body mass, gravity, ground, contact and balance settings (`meters_per_unit` is taken
    /// from each rig).
    pub settings: PlausibilitySettings,
    /// Check poses every frame.
    pub enabled: bool,
    /// Draw the centre of mass, the support polygon and offending joints with gizmos.
    pub gizmos: bool,
}

impl Default for PlausibilityConfig {
    fn default() -> Self {
        Self {
            table: LimitTable::humanoid(),
            settings: PlausibilitySettings::default(),
            enabled: true,
            gizmos: true,
        }
    }
}

/// The plausibility report of a rig's current pose.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct PoseReport(pub Report);

impl PoseReport {
    /// Joints with an issue.
    pub fn offending(&self) -> Vec<usize> {
        self.0.offending()
    }
}

/// A one-line description of an issue.
pub fn describe_issue(issue: &Issue) -> String {
    match issue {
        Issue::RangeOfMotion { excess_degrees: e } => {
            format!(
                "outside its range by ({:.0}°, {:.0}°, {:.0}°)",
                e.x, e.y, e.z
            )
        }
        Issue::Speed { value, limit } => format!("turns at {value:.1} rad/s > {limit:.1}"),
        Issue::Acceleration { value, limit } => {
            format!("accelerates at {value:.0} rad/s² > {limit:.0}")
        }
        Issue::Torque { value, limit } => format!("needs {value:.0} N·m > {limit:.0}"),
        Issue::BelowGround { depth } => format!("{:.0} mm below the ground", depth * 1000.0),
    }
}

/// Checks the current pose of every rig.
pub fn check_poses(
    mut commands: Commands,
    config: Res<PlausibilityConfig>,
    rigs: Query<(Entity, &Rig)>,
    transforms: Query<&Transform>,
) {
    if !config.enabled {
        return;
    }
    for (entity, rig) in &rigs {
        let pose = rig.read_pose(|e| transforms.get(e).ok().copied());
        let settings = PlausibilitySettings {
            meters_per_unit: rig.meters_per_unit,
            ..config.settings
        };
        let report = check_pose_named(
            &rig.skeleton,
            &rig.canonical,
            &pose,
            &config.table,
            &settings,
        );
        commands.entity(entity).insert(PoseReport(report));
    }
}

/// Gives each bone proxy the material of its state: red when its joint offends, yellow when
/// selected, light blue when under the pointer, invisible otherwise.
pub fn highlight_proxies(
    editor: Res<PoseEditor>,
    materials: Option<Res<ProxyMaterials>>,
    reports: Query<&PoseReport>,
    mut proxies: Query<(&BoneProxy, &mut MeshMaterial3d<StandardMaterial>)>,
) {
    let Some(materials) = materials else {
        return;
    };
    for (proxy, mut material) in &mut proxies {
        let offending = reports.get(proxy.rig).is_ok_and(|r| {
            r.0.joints
                .get(proxy.joint)
                .is_some_and(|j| !j.issues.is_empty())
        });
        let is = |joint: Option<SelectedJoint>| {
            joint.is_some_and(|s| s.character == proxy.rig && s.joint == proxy.joint)
        };
        let wanted = if offending {
            &materials.offending
        } else if is(editor.selected) {
            &materials.selected
        } else if is(editor.hovered) {
            &materials.hovered
        } else {
            &materials.hidden
        };
        if material.0 != *wanted {
            material.0 = wanted.clone();
        }
    }
}

/// Draws the centre of mass, its ground projection, the support polygon (green when balanced,
/// red when not) and a red sphere on every offending joint.
pub fn draw_rig_gizmos(
    mut gizmos: Gizmos,
    config: Res<PlausibilityConfig>,
    rigs: Query<(&Rig, &PoseReport)>,
    joints: Query<&GlobalTransform>,
    transforms: Query<&Transform>,
) {
    if !config.gizmos {
        return;
    }
    for (rig, report) in &rigs {
        let report = &report.0;
        let unit = 1.0 / rig.meters_per_unit.max(1e-9);
        let Some(root) = rig.root_global(&joints) else {
            continue;
        };
        let pose = rig.read_pose(|e| transforms.get(e).ok().copied());
        let to_world = rig.model_to_world(&pose, &root);
        // Gizmo radii are in world units: the rig's size (model units) times the length of
        // a model unit in the world (a scaled glTF rig's units are centimetres, say).
        let size = rig.size().max(1e-6) * to_world.transform_vector3(Vec3::X).length();
        let ground = config.settings.ground * unit;
        let world = |p: Vec3| to_world.transform_point3(p);
        let com = report.center_of_mass * unit;
        gizmos.sphere(
            Isometry3d::from_translation(world(com)),
            0.02 * size,
            Color::srgb(1.0, 0.85, 0.1),
        );
        let foot = Vec3::new(com.x, ground, com.z);
        gizmos.line(world(com), world(foot), Color::srgb(1.0, 0.85, 0.1));
        let color = if report.balanced {
            Color::srgb(0.2, 0.9, 0.3)
        } else {
            Color::srgb(1.0, 0.2, 0.2)
        };
        let polygon: Vec<Vec3> = report
            .support
            .iter()
            .map(|p| world(Vec3::new(p.x * unit, ground, p.y * unit)))
            .collect();
        if polygon.len() > 1 {
            gizmos.linestrip(
                polygon.iter().copied().chain(polygon.first().copied()),
                color,
            );
        }
        for j in report.offending() {
            if let Some(g) = rig.joints.get(j).and_then(|&e| joints.get(e).ok()) {
                gizmos.sphere(
                    Isometry3d::from_translation(g.translation()),
                    0.03 * size,
                    Color::srgb(1.0, 0.1, 0.1),
                );
            }
        }
    }
}
