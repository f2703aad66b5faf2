//! Wind over the Fig. 5 meadow (paper III.C, the "dynamic" scene elements): gusts that roll
//! across the field along x and sway the grass through the morph targets of
//! [`grass_sway`](super::content::grass_sway). The `Wind` component of the texturing adapter
//! feeds these weights to Bevy's morph weights each frame.

use super::content::SWAY_TARGETS;

/// How fast gusts roll across the meadow along x, metres per second.
pub const GUST_SPEED: f32 = 4.0;

/// The seconds a gust takes to roll to `x` metres along the meadow at [`GUST_SPEED`].
pub fn gust_delay(x: f32) -> f32 {
    x / GUST_SPEED
}

/// The morph weights of [`grass_sway`](super::content::grass_sway)'s targets at time `t`
/// seconds for a wind of `strength` (fraction of a full gust), sway `period` seconds and
/// arrival `delay` seconds: a steady lean along x plus a wave `0.6 sin φ`, and a slower wave
/// `0.5 cos(φ / 1.6)` along z (`φ` the phase at `t`), given as the two quadrature parts of
/// each wave so that every vertex can lag by where it stands.
///
/// ```
/// use bevy_walkthrough::texturing::wind::sway_weights;
/// assert_eq!(sway_weights(0.0, 2.8, 0.0, 12.5), [0.0; 5]);
/// let w = sway_weights(0.6, 2.8, 0.0, 0.7);
/// assert_eq!(w[0], 0.4 * 0.6, "the steady lean");
/// assert!((w[1] - 0.36).abs() < 1e-3, "a quarter period in: the x wave at its crest");
/// let later = sway_weights(0.6, 2.8, 1.0, 1.7);
/// assert!(later.iter().zip(&w).all(|(a, b)| (a - b).abs() < 1e-5), "a delay shifts the wave in time");
/// ```
pub fn sway_weights(strength: f32, period: f32, delay: f32, t: f32) -> [f32; SWAY_TARGETS] {
    let phase = std::f32::consts::TAU * (t - delay) / period.max(0.1);
    let slow = phase / 1.6;
    let (x, z) = (0.6 * strength, 0.5 * strength);
    [
        0.4 * strength,
        x * phase.sin(),
        x * phase.cos(),
        z * slow.cos(),
        z * slow.sin(),
    ]
}
