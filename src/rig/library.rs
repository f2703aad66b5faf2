//! The motion library of paper III.E: named clips, each a skeleton with its poses and, when it
//! came from (or was written to) BVH, the BVH data that edits are saved into.
//!
//! Clips enter from `.bvh` assets ([`MotionLibrary::load`], imported once loaded by
//! [`import_loaded_motions`]), from any skeleton's poses ([`MotionLibrary::insert`]) or from a
//! Bevy `AnimationClip` sampled on a rig ([`MotionLibrary::insert_sampled`]). Each clip has a
//! revision that changes whenever it is edited, so the characters playing it rebuild their
//! retargeted copies (see [`playback`](super::playback)).

use bevy::prelude::*;

use super::bvh::{self, Bvh, BvhError, BvhRig};
use super::character::Rig;
use super::clip::sample_animation_clip;
use super::euler::EulerOrder;
use super::loader::{BvhMotion, BvhSource};
use super::pose_edit::{save_key, save_key_bvh};
use super::skeleton::{Pose, PoseClip, Skeleton, SkeletonError};

/// One clip of the library.
#[derive(Debug, Clone, Reflect)]
#[reflect(Debug, Clone)]
pub struct MotionClip {
    /// The skeleton the poses belong to.
    pub skeleton: Skeleton,
    /// The poses.
    pub poses: PoseClip,
    /// The BVH data behind the clip, if any: edits are saved into it and it is what
    /// [`MotionLibrary::write_bvh`] writes.
    pub bvh: Option<(Bvh, BvhRig)>,
    /// Where the clip came from (a path, or a short description).
    pub origin: String,
    /// Changes with every edit.
    pub revision: u64,
}

impl MotionClip {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.poses.poses.len()
    }

    /// Length in seconds.
    pub fn duration(&self) -> f32 {
        self.poses.duration()
    }
}

/// Why a library operation failed.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// No clip has this name.
    #[error("no clip named {0:?} in the motion library")]
    UnknownClip(String),
    /// The pose does not fit the clip.
    #[error(transparent)]
    Skeleton(#[from] SkeletonError),
    /// The BVH data could not take the edit or be written.
    #[error(transparent)]
    Bvh(#[from] BvhError),
    /// The file could not be written.
    #[error("could not write the file: {0}")]
    Io(#[from] std::io::Error),
}

/// Named motion clips, in insertion order.
#[derive(Resource, Debug, Default, Reflect)]
#[reflect(Resource, Default, Debug)]
pub struct MotionLibrary {
    clips: Vec<(String, MotionClip)>,
    pending: Vec<(String, Handle<BvhMotion>)>,
    next_revision: u64,
}

impl MotionLibrary {
    /// Adds (or replaces) a clip made of `skeleton`'s poses.
    pub fn insert(&mut self, name: impl Into<String>, skeleton: Skeleton, poses: PoseClip) {
        self.put(name.into(), skeleton, poses, None, "poses".into());
    }

    /// Adds (or replaces) a clip from parsed BVH data.
    pub fn insert_bvh(&mut self, name: impl Into<String>, source: &BvhSource, origin: String) {
        self.put(
            name.into(),
            source.rig.skeleton.clone(),
            source.poses(),
            Some((source.bvh.clone(), source.rig.clone())),
            origin,
        );
    }

    /// Adds (or replaces) a clip sampled from an `AnimationClip` that animates `rig`.
    pub fn insert_sampled(
        &mut self,
        name: impl Into<String>,
        rig: &Rig,
        clip: &AnimationClip,
        fps: f32,
    ) {
        let poses = sample_animation_clip(rig, clip, fps);
        self.put(
            name.into(),
            rig.skeleton.clone(),
            poses,
            None,
            "animation clip".into(),
        );
    }

    /// Adds the clip of a `.bvh` asset under `name` once it has loaded.
    pub fn load(&mut self, name: impl Into<String>, motion: Handle<BvhMotion>) {
        self.pending.push((name.into(), motion));
    }

    /// Clips still loading.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    fn put(
        &mut self,
        name: String,
        skeleton: Skeleton,
        poses: PoseClip,
        bvh: Option<(Bvh, BvhRig)>,
        origin: String,
    ) {
        self.next_revision += 1;
        let clip = MotionClip {
            skeleton,
            poses,
            bvh,
            origin,
            revision: self.next_revision,
        };
        match self.clips.iter_mut().find(|(n, _)| *n == name) {
            Some((_, slot)) => *slot = clip,
            None => self.clips.push((name, clip)),
        }
    }

    /// The clip called `name`.
    pub fn get(&self, name: &str) -> Option<&MotionClip> {
        self.clips.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// Every clip with its name, in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &MotionClip)> {
        self.clips.iter().map(|(n, c)| (n.as_str(), c))
    }

    /// Clip names, in insertion order.
    pub fn names(&self) -> Vec<String> {
        self.clips.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Number of clips.
    pub fn len(&self) -> usize {
        self.clips.len()
    }

    /// True when the library holds no clip.
    pub fn is_empty(&self) -> bool {
        self.clips.is_empty()
    }

    /// Removes a clip.
    pub fn remove(&mut self, name: &str) -> Option<MotionClip> {
        let i = self.clips.iter().position(|(n, _)| n == name)?;
        Some(self.clips.remove(i).1)
    }

    fn find_mut(&mut self, name: &str) -> Result<&mut MotionClip, MotionError> {
        self.clips
            .iter_mut()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c)
            .ok_or_else(|| MotionError::UnknownClip(name.into()))
    }

    /// Stores `pose` (of the clip's own skeleton) as frame `frame` of clip `name`, replacing
    /// it, or appending when `frame` is the clip's length; the BVH data is updated too.
    pub fn save_key(&mut self, name: &str, frame: usize, pose: &Pose) -> Result<(), MotionError> {
        let revision = self.next_revision + 1;
        let clip = self.find_mut(name)?;
        if let Some((bvh, rig)) = &mut clip.bvh {
            save_key_bvh(bvh, rig, frame, pose)?;
        }
        save_key(&mut clip.poses, frame, pose)?;
        clip.revision = revision;
        self.next_revision = revision;
        Ok(())
    }

    /// The clip as BVH text. A clip without BVH data gets some first (see
    /// [`bvh::export::from_poses`]), after which its skeleton is the BVH one.
    pub fn bvh_text(&mut self, name: &str) -> Result<String, MotionError> {
        let revision = self.next_revision + 1;
        let clip = self.find_mut(name)?;
        let converted = clip.bvh.is_none();
        if converted {
            let (file, rig) =
                bvh::export::from_poses(&clip.skeleton, &clip.poses, 1.0, EulerOrder::ZXY)?;
            clip.poses = rig.clip(&file);
            clip.skeleton = rig.skeleton.clone();
            clip.bvh = Some((file, rig));
            clip.revision = revision;
        }
        let text = match &clip.bvh {
            Some((file, _)) => bvh::write(file)?,
            None => unreachable!("set above"),
        };
        if converted {
            self.next_revision = revision;
        }
        Ok(text)
    }

    /// Writes clip `name` to a BVH file.
    pub fn write_bvh(
        &mut self,
        name: &str,
        path: impl AsRef<std::path::Path>,
    ) -> Result<(), MotionError> {
        let text = self.bvh_text(name)?;
        std::fs::write(path, text)?;
        Ok(())
    }
}

/// Moves loaded `.bvh` assets from [`MotionLibrary::load`] into the library.
pub fn import_loaded_motions(
    mut library: ResMut<MotionLibrary>,
    motions: Res<Assets<BvhMotion>>,
    sources: Res<Assets<BvhSource>>,
    asset_server: Res<AssetServer>,
) {
    if library.pending.is_empty() {
        return;
    }
    let pending = std::mem::take(&mut library.bypass_change_detection().pending);
    for (name, handle) in pending {
        let source = motions.get(&handle).and_then(|m| sources.get(&m.source));
        match source {
            Some(source) => {
                let origin = handle.path().map_or_else(String::new, ToString::to_string);
                library.insert_bvh(name, source, origin);
            }
            None if asset_server.load_state(&handle).is_failed() => {
                warn!("motion {name:?} failed to load; it is not added to the library");
            }
            None => library
                .bypass_change_detection()
                .pending
                .push((name, handle)),
        }
    }
}
