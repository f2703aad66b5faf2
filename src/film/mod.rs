//! Film output (paper Fig. 1, "3D film and television animation"): camera paths the
//! walkthrough can be shot along.
//!
//! Pure kernel ([`path`], std + glam): [`CameraPath`] (keys of position, look-at target or
//! rotation, and field of view; Kochanek–Bartels / Catmull-Rom interpolation; squad for
//! rotations; key timing or constant speed by arc length), saved and read as RON; [`stereo`]
//! (off-axis stereo pairs and their disparity).
//!
//! Bevy adapter ([`FilmPlugin`]): the `.campath.ron` asset loader ([`CameraPathAsset`]),
//! [`FollowPath`] (a camera driven along a path by virtual time) and [`PathRecorder`] (keys
//! recorded from a camera, a key to start and stop, saved as RON), [`StereoRig`] (live stereo
//! 3D: two off-axis eye cameras side by side, [`stereo`] the geometry; F3 switches it) and
//! [`MovieRecorder`] (frame-exact offscreen recording, mono or stereo, to PNG sequences and
//! `ffmpeg` video; [`frames`] lays out the stereo pictures).

pub(crate) mod core;
pub mod movie;
mod plugin;
pub mod stereo_rig;
mod writer;

pub use self::core::{frames, path, stereo};
pub use frames::{Picture, StereoLayout};
pub use movie::{
    FrameExact, MovieFinished, MoviePhase, MovieProgress, MovieRecorder, MovieStereo, MovieSummary,
};
pub use path::{Aim, CameraPath, CameraPose, PathError, PathKey, Tcb, Timing};
pub use plugin::{
    CameraPathAsset, CameraPathLoader, Chase, FilmPlugin, FilmSystems, FollowPath, PathRecorded,
    PathRecorder,
};
pub use stereo_rig::{StereoEye, StereoRig};
pub use writer::VideoFormat;
