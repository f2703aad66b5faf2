//! Labels of the sub-assets a `.bvh` file loads into, like `GltfAssetLabel` for glTF.

use bevy::asset::AssetPath;

/// Labels that select part of a loaded `.bvh` file.
///
/// ```
/// use bevy_walkthrough::rig::BvhAssetLabel;
/// assert_eq!(BvhAssetLabel::Animation.to_string(), "Animation0");
/// let path = BvhAssetLabel::Skeleton.from_asset("mocap/walk.bvh");
/// assert_eq!(path.to_string(), "mocap/walk.bvh#Skeleton");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BvhAssetLabel {
    /// `Animation0`: the motion as an `AnimationClip` on the file's own skeleton (targets named
    /// by the path of joint names from the root, as [`name_path_targets`](super::name_path_targets)).
    Animation,
    /// `AnimationGraph0`: a graph holding `Animation0`.
    AnimationGraph,
    /// `Skeleton`: the hierarchy as a [`RigSkeleton`](super::RigSkeleton).
    Skeleton,
    /// `Bvh`: the parsed file as a [`BvhSource`](super::BvhSource), for writing edits back.
    Bvh,
}

impl core::fmt::Display for BvhAssetLabel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Animation => "Animation0",
            Self::AnimationGraph => "AnimationGraph0",
            Self::Skeleton => "Skeleton",
            Self::Bvh => "Bvh",
        })
    }
}

impl BvhAssetLabel {
    /// This label added to an asset path.
    pub fn from_asset(&self, path: impl Into<AssetPath<'static>>) -> AssetPath<'static> {
        path.into().with_label(self.to_string())
    }
}
