//! Character rigs, the motion library and mouse pose editing (paper III.D–E).
//!
//! Paper III.D builds characters from prototypes (virtual skeleton, skin, controllers) that
//! the user adapts by height and proportions while keeping the prototype's action library;
//! III.E stores motion-capture clips in a motion library, reposes a character by dragging it
//! with the mouse (eq. 10) and checks new actions with a Newton–Euler model.
//!
//! Pure kernels (std + glam, no Bevy):
//! * [`skeleton`]: joints, poses, forward kinematics, skin, controllers.
//! * [`bvh`]: a tolerant BVH parser, an exact writer, conversion to skeleton poses and back.
//! * [`prototype`] (with [`tube`]): the procedural humanoid and its skinned mesh.
//! * [`humanoid`]: any humanoid skeleton read by its shape (hips, spine, head, limbs), names
//!   confirming ([`humanoid::analyse`]); [`gltf_skin`] reads a glTF skin without Bevy.
//! * [`retarget`]: joint maps and rotation/root-motion retargeting; [`retarget_quality`]:
//!   foot sliding and end-effector error of a retargeted clip.
//! * [`pose_edit`] (with [`euler`]): eq. (10), Euler orders, joint limits, undo/redo, keys.
//! * [`plausibility`] (with [`limits`]): range of motion, speeds, Newton–Euler torques,
//!   balance over the support polygon, ground contact.
//!
//! Bevy adapters:
//! * [`loader`]: the `.bvh` `AssetLoader` ([`BvhMotion`], labels [`BvhAssetLabel`]).
//! * [`character`]: the [`Rig`] component binding a skeleton to joint entities.
//! * [`spawn`]: [`PrototypeCharacter`] and [`GltfRig`] build rigs in the world.
//! * [`clip`]: pose clips ⇄ `AnimationClip`s.
//! * [`library`]: the [`MotionLibrary`] resource.
//! * [`playback`]: library clips retargeted onto each character, [`PlayMotion`], [`BlendMotions`].
//! * [`report`]: [`BoneMapReport`] (how the library maps onto a character), [`BoneMapReported`]
//!   and [`MotionUnplayable`] messages.
//! * [`picking`], [`pointer`](mod@pointer) and [`editor`]: bone proxies, hover / press / drag / release
//!   with the pointer, [`PoseEditor`], [`PoseCommand`], [`PoseEdited`].
//! * [`check`]: the per-frame [`PoseReport`], highlighted offending joints, balance gizmos.
//! * [`RigPlugin`] registers them all.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_walkthrough::prelude::*;
//!
//! fn setup(mut commands: Commands, assets: Res<AssetServer>, mut library: ResMut<MotionLibrary>) {
//!     library.load("jump", assets.load("mocap/01_01.bvh"));
//!     let character = commands.spawn(PrototypeCharacter::default()).id();
//!     commands.insert_resource(Hero(character));
//! }
//!
//! #[derive(Resource)]
//! struct Hero(Entity);
//!
//! fn play(hero: Res<Hero>, library: Res<MotionLibrary>, mut play: MessageWriter<PlayMotion>) {
//!     if library.is_changed() && library.get("jump").is_some() {
//!         play.write(PlayMotion { character: hero.0, clip: "jump".into(), transition: default(), repeat: true });
//!     }
//! }
//! ```

pub(crate) mod core;

pub use self::core::{
    bvh, euler, gltf_skin, humanoid, limits, plausibility, pose_edit, prototype, retarget,
    retarget_quality, skeleton, tube,
};

pub mod character;
pub mod check;
pub mod clip;
pub mod editor;
pub mod label;
pub mod library;
pub mod loader;
pub mod picking;
pub mod playback;
mod plugin;
pub mod pointer;
pub mod report;
pub mod spawn;

pub use character::{BoneMapSpec, Rig, RigJoint, name_path_targets};
pub use check::{PlausibilityConfig, PoseReport};
pub use editor::{DragMapping, PoseCommand, PoseEdited, PoseEditing, PoseEditor, SelectedJoint};
pub use label::BvhAssetLabel;
pub use library::{MotionClip, MotionError, MotionLibrary};
pub use loader::{BvhLoadError, BvhLoader, BvhLoaderSettings, BvhMotion, BvhSource, RigSkeleton};
pub use picking::{BoneProxy, ProxyMaterials};
pub use playback::{AutoplayMotion, BlendMotions, CharacterMotion, CharacterMotions, PlayMotion};
pub use plugin::{RigPlugin, RigSystems};
pub use pointer::{BoneHit, BoneRayCast};
pub use report::{
    BoneMapReport, BoneMapReported, ClipMapping, JointMatch, JointPair, MotionUnplayable,
};
pub use spawn::{GltfRig, PrototypeCharacter, PrototypeParts};
