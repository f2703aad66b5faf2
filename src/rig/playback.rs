//! Playing library clips on characters through `AnimationPlayer` and `AnimationGraph`.
//!
//! Each [`Rig`] gets a [`CharacterMotions`] component on its player entity: an
//! `AnimationGraph` with one clip node per library clip, each clip retargeted onto the rig
//! ([`Retargeter`], by the rig's [`BoneMapSpec`]) and converted to an `AnimationClip` for the
//! rig's targets. [`sync_character_motions`] keeps them up to date with the library's
//! revisions (an edited clip is rebuilt in place, under the same handle and graph node).
//!
//! [`PlayMotion`] plays one clip with a cross-fade (`AnimationTransitions`);
//! [`BlendMotions`] plays several at once with fixed weights.

use std::time::Duration;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use super::character::{BoneMapSpec, Rig};
use super::clip::{ClipTargets, animation_clip};
use super::humanoid::{CORE, analyse};
use super::library::{MotionClip, MotionLibrary};
use super::report::{BoneMapReport, BoneMapReported, MotionUnplayable, clip_mapping};
use super::retarget::{BoneMap, RetargetOptions, Retargeter};
use super::skeleton::{PoseClip, Skeleton};

/// One library clip as prepared for one character.
#[derive(Debug, Clone, Reflect)]
#[reflect(Debug, Clone)]
pub struct CharacterMotion {
    /// Library name.
    pub name: String,
    /// Node in the character's graph.
    pub node: AnimationNodeIndex,
    /// The retargeted clip.
    pub clip: Handle<AnimationClip>,
    /// Library revision it was built from.
    pub revision: u64,
    /// Seconds per frame.
    pub frame_time: f32,
    /// Frames.
    pub frames: usize,
    /// Target joints driven by the clip.
    pub mapped_joints: usize,
}

/// The library clips prepared for one character, on the rig's player entity.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct CharacterMotions {
    /// The rig entity.
    pub rig: Entity,
    /// The graph the player uses.
    pub graph: Handle<AnimationGraph>,
    /// One entry per playable library clip, in library order.
    pub motions: Vec<CharacterMotion>,
}

impl CharacterMotions {
    /// The motion prepared from library clip `name`.
    pub fn get(&self, name: &str) -> Option<&CharacterMotion> {
        self.motions.iter().find(|m| m.name == name)
    }

    /// The library clip behind graph node `node`.
    pub fn by_node(&self, node: AnimationNodeIndex) -> Option<&CharacterMotion> {
        self.motions.iter().find(|m| m.node == node)
    }
}

/// Plays library clip `clip` on a character (the entity with the [`Rig`]), cross-fading from
/// what it played over `transition`.
#[derive(Message, Debug, Clone)]
pub struct PlayMotion {
    /// The character.
    pub character: Entity,
    /// Library clip name.
    pub clip: String,
    /// Cross-fade time.
    pub transition: Duration,
    /// Loop the clip.
    pub repeat: bool,
}

/// Plays several library clips at once on a character, each with a weight.
#[derive(Message, Debug, Clone)]
pub struct BlendMotions {
    /// The character.
    pub character: Entity,
    /// `(clip, weight)` pairs.
    pub clips: Vec<(String, f32)>,
}

/// The bone map of a rig for a clip skeleton.
pub fn bone_map(spec: &BoneMapSpec, source: &Skeleton, target: &Skeleton) -> BoneMap {
    match spec {
        BoneMapSpec::Auto => BoneMap::auto(source, target),
        BoneMapSpec::Pairs(pairs) => {
            let pairs: Vec<(&str, &str)> = pairs
                .iter()
                .map(|(a, b)| (a.as_str(), b.as_str()))
                .collect();
            BoneMap::from_names(source, target, &pairs)
        }
    }
}

/// A library clip retargeted onto `rig`; `None` when no joint maps.
pub fn retarget_onto(rig: &Rig, clip: &MotionClip) -> Option<(PoseClip, usize)> {
    let map = bone_map(&rig.bone_map, &clip.skeleton, &rig.skeleton);
    retarget_with(rig, clip, map)
}

fn retarget_with(rig: &Rig, clip: &MotionClip, map: BoneMap) -> Option<(PoseClip, usize)> {
    let mapped = map.mapped();
    if mapped == 0 {
        return None;
    }
    let retargeter = Retargeter::new(
        &clip.skeleton,
        &rig.skeleton,
        map,
        RetargetOptions::default(),
    );
    Some((retargeter.clip(&clip.poses), mapped))
}

/// What [`sync_character_motions`] tells the world.
#[derive(SystemParam)]
pub struct MotionNews<'w> {
    reported: MessageWriter<'w, BoneMapReported>,
    unplayable: MessageWriter<'w, MotionUnplayable>,
}

/// Creates and refreshes every rig's [`CharacterMotions`] and [`BoneMapReport`] from the
/// library; a clip that cannot play is reported once per revision ([`MotionUnplayable`] and
/// a warning).
pub fn sync_character_motions(
    mut commands: Commands,
    library: Res<MotionLibrary>,
    mut rigs: Query<(Entity, Ref<Rig>, Option<&mut BoneMapReport>)>,
    mut motions: Query<&mut CharacterMotions>,
    mut graphs: ResMut<Assets<AnimationGraph>>,
    mut clips: ResMut<Assets<AnimationClip>>,
    mut news: MotionNews,
) {
    for (entity, rig, report) in &mut rigs {
        let existing = motions.get_mut(rig.player).ok();
        if !library.is_changed() && !rig.is_changed() && existing.is_some() && report.is_some() {
            continue;
        }
        let rebuild_all = rig.is_changed();
        let mut state = existing.map_or_else(
            || CharacterMotions {
                rig: entity,
                graph: graphs.add(AnimationGraph::new()),
                motions: Vec::new(),
            },
            |m| m.clone(),
        );
        let reading = analyse(&rig.skeleton);
        let mut replaced = None;
        let report = match report {
            Some(r) if !rebuild_all => r.into_inner(),
            _ => replaced.insert(BoneMapReport::of_rig(&rig, &reading)),
        };
        for (name, clip) in library.iter() {
            let known = state.motions.iter().position(|m| m.name == name);
            let current = |revision: u64| revision == clip.revision && !rebuild_all;
            let reported = report.clip(name).is_some_and(|c| current(c.revision));
            if reported && known.is_none_or(|i| current(state.motions[i].revision)) {
                continue;
            }
            let map = bone_map(&rig.bone_map, &clip.skeleton, &rig.skeleton);
            let mapping = clip_mapping(name, clip.revision, &clip.skeleton, &rig, &reading, &map);
            if let Some(reason) = &mapping.error {
                warn!("motion {name:?} cannot play on {entity}: {reason}");
                news.unplayable.write(MotionUnplayable {
                    character: entity,
                    clip: name.to_owned(),
                    reason: reason.clone(),
                });
            } else if !mapping.core_unmapped.is_empty() {
                info!(
                    "motion {name:?} on {entity}: {} of {} core joints driven; not {:?}",
                    mapping.core_mapped,
                    CORE.len(),
                    mapping.core_unmapped
                );
            }
            report.set_clip(mapping);
            news.reported.write(BoneMapReported {
                character: entity,
                clip: name.to_owned(),
            });
            let Some((poses, mapped)) = retarget_with(&rig, clip, map) else {
                continue;
            };
            let asset = animation_clip(&ClipTargets::of(&rig), &poses);
            let motion = match known {
                Some(i) => {
                    let m = &mut state.motions[i];
                    let _ = clips.insert(&m.clip, asset);
                    m
                }
                None => {
                    let handle = clips.add(asset);
                    let Some(mut graph) = graphs.get_mut(&state.graph) else {
                        continue;
                    };
                    let root = graph.root;
                    let node = graph.add_clip(handle.clone(), 1.0, root);
                    state.motions.push(CharacterMotion {
                        name: name.to_owned(),
                        node,
                        clip: handle,
                        revision: 0,
                        frame_time: 0.0,
                        frames: 0,
                        mapped_joints: 0,
                    });
                    state.motions.last_mut().expect("just pushed")
                }
            };
            motion.revision = clip.revision;
            motion.frame_time = poses.frame_time;
            motion.frames = poses.poses.len();
            motion.mapped_joints = mapped;
        }
        if let Some(report) = replaced {
            commands.entity(entity).insert(report);
        }
        commands
            .entity(rig.player)
            .insert((AnimationGraphHandle(state.graph.clone()), state));
    }
}

/// Plays library clip `clip` on this character (the entity with the [`Rig`]) as soon as it
/// can: library clips load and retarget asynchronously, so a character spawned with this
/// component starts its clip the frame its [`CharacterMotions`] include it, then the
/// component removes itself. Put a new one on to play another clip.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
/// use bevy_walkthrough::rig::AutoplayMotion;
///
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>, mut library: ResMut<MotionLibrary>) {
///     library.load("jumps", assets.load("mocap/cmu_01_01_jumps.bvh"));
///     commands.spawn((PrototypeCharacter::default(), AutoplayMotion::looped("jumps")));
/// }
/// ```
#[derive(Component, Debug, Clone, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct AutoplayMotion {
    /// Library clip name.
    pub clip: String,
    /// Loop the clip.
    pub repeat: bool,
}

impl AutoplayMotion {
    /// Plays `clip` in a loop once it is ready.
    pub fn looped(clip: impl Into<String>) -> Self {
        Self {
            clip: clip.into(),
            repeat: true,
        }
    }
}

/// Sends the [`PlayMotion`] of each [`AutoplayMotion`] whose clip is ready on its character.
pub fn autoplay_motions(
    mut commands: Commands,
    waiting: Query<(Entity, &Rig, &AutoplayMotion)>,
    motions: Query<&CharacterMotions>,
    mut play: MessageWriter<PlayMotion>,
) {
    for (character, rig, autoplay) in &waiting {
        if motions
            .get(rig.player)
            .is_ok_and(|m| m.get(&autoplay.clip).is_some())
        {
            play.write(PlayMotion {
                character,
                clip: autoplay.clip.clone(),
                transition: Duration::ZERO,
                repeat: autoplay.repeat,
            });
            commands.entity(character).remove::<AutoplayMotion>();
        }
    }
}

/// Handles [`PlayMotion`] and [`BlendMotions`].
pub fn play_motions(
    mut play: MessageReader<PlayMotion>,
    mut blend: MessageReader<BlendMotions>,
    rigs: Query<&Rig>,
    mut players: Query<(
        &CharacterMotions,
        &mut AnimationPlayer,
        &mut AnimationTransitions,
    )>,
    mut resume: MessageWriter<super::editor::PoseCommand>,
) {
    for request in play.read() {
        let Some((motions, mut player, mut transitions)) = rigs
            .get(request.character)
            .ok()
            .and_then(|rig| players.get_mut(rig.player).ok())
        else {
            warn!("PlayMotion: {} has no prepared motions", request.character);
            continue;
        };
        let Some(motion) = motions.get(&request.clip) else {
            warn!("PlayMotion: no clip {:?} for this character", request.clip);
            continue;
        };
        resume.write(super::editor::PoseCommand::StopEditing {
            character: request.character,
        });
        player.resume_all();
        let active = transitions.play(&mut player, motion.node, request.transition);
        if request.repeat {
            active.repeat();
        }
    }
    for request in blend.read() {
        let Some((motions, mut player, mut transitions)) = rigs
            .get(request.character)
            .ok()
            .and_then(|rig| players.get_mut(rig.player).ok())
        else {
            continue;
        };
        resume.write(super::editor::PoseCommand::StopEditing {
            character: request.character,
        });
        *transitions = AnimationTransitions::new();
        player.stop_all();
        for (name, weight) in &request.clips {
            if let Some(motion) = motions.get(name) {
                player.play(motion.node).set_weight(*weight).repeat();
            }
        }
    }
}
