//! [`RigPlugin`]: the BVH loader, the motion library, characters, playback, pose editing and
//! the plausibility check.

use bevy::app::AnimationSystems;
use bevy::gizmos::config::GizmoConfigStore;
use bevy::picking::mesh_picking::MeshPickingPlugin;
use bevy::picking::pointer::PointerInput;
use bevy::prelude::*;

use super::character::{Rig, RigJoint};
use super::check::{
    PlausibilityConfig, PoseReport, check_poses, draw_rig_gizmos, highlight_proxies,
};
use super::editor::{PoseCommand, PoseEditing, PoseEditor, apply_pose_commands};
use super::library::{MotionLibrary, import_loaded_motions};
use super::loader::{BvhLoader, BvhMotion, BvhSource, EXTENSIONS, RigSkeleton};
use super::picking::{BoneProxy, ProxyMaterials, spawn_bone_proxies};
use super::playback::{
    AutoplayMotion, BlendMotions, CharacterMotions, PlayMotion, autoplay_motions, play_motions,
    sync_character_motions,
};
use super::pointer::edit_with_pointer;
use super::report::{BoneMapReport, BoneMapReported, MotionUnplayable};
use super::spawn::{GltfRig, PrototypeCharacter, PrototypeParts, build_prototypes, rig_gltf_skins};

// Kernel types held by the rig's components and resources, reflected as opaque values
// (core/ stays free of Bevy).
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::skeleton)
    crate::rig::skeleton::Skeleton(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::skeleton)
    crate::rig::skeleton::PoseClip(Debug, Clone, PartialEq, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::bvh)
    crate::rig::bvh::Bvh(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::bvh)
    crate::rig::bvh::BvhRig(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::prototype)
    crate::rig::prototype::Proportions(Debug, Clone, PartialEq, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::limits)
    crate::rig::limits::LimitTable(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::plausibility)
    crate::rig::plausibility::PlausibilitySettings(Debug, Clone, PartialEq, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::plausibility)
    crate::rig::plausibility::Report(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::euler)
    crate::rig::euler::EulerOrder(Debug, Clone, PartialEq, Hash, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::pose_edit)
    crate::rig::pose_edit::Eq10Form(Debug, Clone, PartialEq, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::pose_edit)
    crate::rig::pose_edit::DragSession(Debug, Clone, PartialEq)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::rig::pose_edit)
    crate::rig::pose_edit::EditHistory(Debug, Clone, PartialEq, Default)
);

/// Character rigs, the motion library and mouse pose editing (paper III.D–E).
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>, mut library: ResMut<MotionLibrary>) {
///     library.load("jump", assets.load("mocap/01_01.bvh"));
///     commands.spawn(PrototypeCharacter::default());
/// }
///
/// App::new().add_plugins((DefaultPlugins, RigPlugin::default())).add_systems(Startup, spawn).run();
/// ```
#[derive(Debug, Clone, Copy)]
pub struct RigPlugin {
    /// Add Bevy's `MeshPickingPlugin` (not a default plugin), the picking backend that makes
    /// meshes hoverable and clickable for Bevy's pointer events. Bone editing does not need
    /// it (it casts its own rays where a press happens); turn it off in apps without
    /// `PickingPlugin` (headless tests).
    pub mesh_picking: bool,
}

impl Default for RigPlugin {
    fn default() -> Self {
        Self { mesh_picking: true }
    }
}

/// System sets of [`RigPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RigSystems {
    /// In [`Update`]: import loaded clips, build characters and proxies, retarget library
    /// clips onto them, handle play and editor requests.
    Prepare,
    /// In [`Update`], after [`RigSystems::Prepare`] and before roaming
    /// ([`RoamSystems::Map`](crate::roam::RoamSystems::Map)): hover, press, drag and release
    /// bones with the pointer ([`pointer`](super::pointer)).
    Pointer,
    /// In [`Update`], after [`RigSystems::Pointer`] and the walk camera
    /// ([`WalkSystems::Steer`](crate::walk::WalkSystems::Steer)): balance gizmos (only where
    /// the app has gizmos).
    Gizmos,
    /// In [`PostUpdate`], after animation and placement
    /// ([`SceneSystems::Place`](crate::scene::SceneSystems::Place)), before transform
    /// propagation: check poses and highlight offending joints.
    Check,
}

impl Plugin for RigPlugin {
    fn build(&self, app: &mut App) {
        add_assets_messages_and_types(app);
        app.configure_sets(
            Update,
            (
                RigSystems::Prepare,
                RigSystems::Pointer.before(crate::roam::RoamSystems::Map),
                RigSystems::Gizmos.after(crate::walk::WalkSystems::Steer),
            )
                .chain(),
        )
        .configure_sets(
            PostUpdate,
            RigSystems::Check
                .after(AnimationSystems)
                .after(crate::scene::SceneSystems::Place)
                .before(TransformSystems::Propagate),
        )
        .add_systems(
            Update,
            (
                import_loaded_motions,
                build_prototypes,
                spawn_bone_proxies,
                sync_character_motions,
                autoplay_motions,
                play_motions,
                apply_pose_commands,
            )
                .chain()
                .in_set(RigSystems::Prepare),
        )
        .add_systems(Update, edit_with_pointer.in_set(RigSystems::Pointer))
        .add_systems(
            Update,
            draw_rig_gizmos
                .run_if(resource_exists::<GizmoConfigStore>)
                .in_set(RigSystems::Gizmos),
        )
        .add_systems(
            PostUpdate,
            (check_poses, highlight_proxies)
                .chain()
                .in_set(RigSystems::Check),
        )
        .add_observer(rig_gltf_skins);
        if self.mesh_picking && !app.is_plugin_added::<MeshPickingPlugin>() {
            app.add_plugins(MeshPickingPlugin);
        }
    }

    fn finish(&self, app: &mut App) {
        app.init_asset_loader::<BvhLoader>();
        if app.world().contains_resource::<Assets<StandardMaterial>>() {
            app.init_resource::<ProxyMaterials>();
        }
    }
}

/// The assets, loader, resources, messages and reflected types of [`RigPlugin`].
fn add_assets_messages_and_types(app: &mut App) {
    app.init_asset::<BvhMotion>()
        .init_asset::<RigSkeleton>()
        .init_asset::<BvhSource>()
        .preregister_asset_loader::<BvhLoader>(EXTENSIONS)
        .init_resource::<MotionLibrary>()
        .init_resource::<PoseEditor>()
        .init_resource::<PlausibilityConfig>()
        .add_message::<PlayMotion>()
        .add_message::<BoneMapReported>()
        .add_message::<MotionUnplayable>()
        .add_message::<BlendMotions>()
        .add_message::<PoseCommand>()
        .add_message::<PointerInput>()
        .register_type::<RigJoint>()
        .register_type::<BoneProxy>()
        .register_type::<AutoplayMotion>()
        .register_type::<BoneMapReport>()
        .register_type::<Rig>()
        .register_type::<PrototypeCharacter>()
        .register_type::<PrototypeParts>()
        .register_type::<GltfRig>()
        .register_type::<CharacterMotions>()
        .register_type::<PoseEditing>()
        .register_type::<PoseReport>()
        .register_type::<MotionLibrary>()
        .register_type::<PoseEditor>()
        .register_type::<PlausibilityConfig>()
        .register_type::<ProxyMaterials>();
}
