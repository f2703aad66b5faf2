//! Generated, tileable textures for the walkthrough's scene pieces (paper IV, Fig. 5).
//!
//! Each texture is a small `image::RgbaImage` drawn from seeded value noise (a lattice hash,
//! smooth interpolation, fractal sums), so the demo ships no binaries and every image depends
//! only on its size and seed. The noise lattice wraps with the image, so textures tile.
//!
//! Colour textures (bark, grass, leaves, sand, stone, sky) are sRGB; the water normal map is
//! linear, tangent space, OpenGL/glTF convention (green points to the image's top), which is
//! what Bevy's `StandardMaterial::normal_map_texture` expects.
//!
//! [`mip_chain`] halves a texture down to 1 × 1 for mipmapping (renderers do not make mips
//! for images built at runtime): colour is averaged in linear light, normal maps as unit
//! vectors.

use core::f32::consts::TAU;

use glam::{Vec2, Vec3};
use image::{Rgba, RgbaImage};

use thiserror::Error;

/// Why a texture could not be made.
/// ```
/// use bevy_walkthrough::texturing::textures::{bark, TextureError};
/// assert_eq!(bark(100, 0).unwrap_err(), TextureError::Size(100));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TextureError {
    /// The size is not a power of two in [`SIZES`].
    #[error("texture size {0} must be a power of two in 8..=2048")]
    Size(u32),
    /// A mip chain needs a square power-of-two image.
    #[error("a mip chain needs a square power-of-two image, not {0} x {1}")]
    NotSquare(u32, u32),
}

/// A deterministic hash of a lattice point to `[0, 1)`.
fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Lattice periods (x, y) of tileable noise.
pub(super) type Period = Option<(i32, i32)>;

/// Smooth value noise in `[0, 1)`; with `period`, the lattice wraps so images tile.
pub(super) fn value_noise(p: Vec2, period: Period, seed: u32) -> f32 {
    let (i, f) = (p.floor(), p - p.floor());
    let wrap =
        |v: i32, axis: usize| period.map_or(v, |n| v.rem_euclid(if axis == 0 { n.0 } else { n.1 }));
    let (x0, y0) = (i.x as i32, i.y as i32);
    let at = |dx: i32, dy: i32| hash(wrap(x0 + dx, 0), wrap(y0 + dy, 1), seed);
    let s = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let top = at(0, 0) + (at(1, 0) - at(0, 0)) * s.x;
    let bottom = at(0, 1) + (at(1, 1) - at(0, 1)) * s.x;
    top + (bottom - top) * s.y
}

/// Fractal sum of `octaves` noise layers, roughly in `[0, 1)`; tiles over `period` cells.
pub(super) fn fbm(p: Vec2, octaves: u32, period: Period, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut freq) = (0.0, 1.0, 0.0, 1.0);
    for o in 0..octaves {
        let per = period.map(|(x, y)| (x * freq as i32, y * freq as i32));
        sum += amp * value_noise(p * freq, per, seed.wrapping_add(o * 7919));
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    sum / norm
}

/// Smallest and largest allowed texture size.
pub const SIZES: (u32, u32) = (8, 2048);

fn check(size: u32) -> Result<(), TextureError> {
    if size.is_power_of_two() && (SIZES.0..=SIZES.1).contains(&size) {
        Ok(())
    } else {
        Err(TextureError::Size(size))
    }
}

fn draw(size: u32, f: impl Fn(Vec2) -> Vec3) -> RgbaImage {
    RgbaImage::from_fn(size, size, |x, y| {
        let uv = (Vec2::new(x as f32, y as f32) + 0.5) / size as f32;
        let c = f(uv).clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
        Rgba([c.x as u8, c.y as u8, c.z as u8, 255])
    })
}

/// Brown bark with vertical fissures (sRGB); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::bark(64, 1).unwrap();
/// assert_eq!(img.dimensions(), (64, 64));
/// ```
pub fn bark(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    Ok(draw(size, |uv| {
        let streak = fbm(Vec2::new(uv.x * 12.0, uv.y * 2.0), 4, Some((12, 2)), seed);
        let grain = fbm(uv * 32.0, 2, Some((32, 32)), seed ^ 0x55);
        let fissure = ((streak - 0.5).abs() * 6.0).min(1.0);
        let base = Vec3::new(0.33, 0.22, 0.13).lerp(Vec3::new(0.47, 0.34, 0.22), grain);
        base * (0.35 + 0.65 * fissure)
    }))
}

/// Meadow grass: mottled greens with short blade strokes (sRGB); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::grass(32, 1).unwrap();
/// assert_eq!(img.dimensions(), (32, 32));
/// ```
pub fn grass(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    Ok(draw(size, |uv| {
        let patches = fbm(uv * 4.0, 4, Some((4, 4)), seed);
        let blades = fbm(
            Vec2::new(uv.x * 64.0, uv.y * 12.0),
            2,
            Some((64, 12)),
            seed ^ 0x77,
        );
        let dry = Vec3::new(0.42, 0.46, 0.16);
        let lush = Vec3::new(0.13, 0.36, 0.08);
        lush.lerp(dry, (patches - 0.35).max(0.0) * 1.6) * (0.7 + 0.5 * blades)
    }))
}

/// Foliage: clumps of light and dark leaves (sRGB); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::leaves(32, 1).unwrap();
/// assert_eq!(img.dimensions(), (32, 32));
/// ```
pub fn leaves(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    Ok(draw(size, |uv| {
        let clumps = fbm(uv * 8.0, 3, Some((8, 8)), seed);
        let leaf = value_noise(uv * 48.0, Some((48, 48)), seed ^ 0x99);
        let lit = if leaf > 0.55 { 1.0 } else { 0.6 };
        Vec3::new(0.10, 0.30, 0.07).lerp(Vec3::new(0.28, 0.52, 0.14), clumps) * lit
    }))
}

/// Sand and pebbles for the pond bed (sRGB); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::sand(32, 1).unwrap();
/// assert_eq!(img.dimensions(), (32, 32));
/// ```
pub fn sand(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    Ok(draw(size, |uv| {
        let grain = fbm(uv * 64.0, 2, Some((64, 64)), seed);
        let pebble = value_noise(uv * 16.0, Some((16, 16)), seed ^ 0x31);
        let sand = Vec3::new(0.62, 0.55, 0.40) * (0.85 + 0.3 * grain);
        if pebble > 0.8 {
            Vec3::new(0.45, 0.43, 0.40) * (0.8 + grain * 0.4)
        } else {
            sand
        }
    }))
}

/// Light stone with soft veins for vases and pillars (sRGB); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::stone(32, 1).unwrap();
/// assert_eq!(img.dimensions(), (32, 32));
/// ```
pub fn stone(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    Ok(draw(size, |uv| {
        let warp = fbm(uv * 4.0, 4, Some((4, 4)), seed);
        let vein = ((uv.x + uv.y + 2.0 * warp) * TAU * 2.0)
            .sin()
            .abs()
            .powf(0.25);
        Vec3::new(0.78, 0.76, 0.72) * (0.75 + 0.25 * vein)
    }))
}

/// Tangent-space normal map of small ripples (linear, not sRGB; +y green); tiles.
/// ```
/// let img = bevy_walkthrough::texturing::textures::water_normals(32, 3).unwrap();
/// // Mostly facing straight out: blue dominates.
/// assert!(img.pixels().all(|p| p[2] > 200));
/// ```
pub fn water_normals(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    let height = |uv: Vec2| {
        let waves = [
            (3.0, 1.0, 0.0),
            (-2.0, 3.0, 1.3),
            (5.0, -4.0, 2.1),
            (1.0, 7.0, 0.7),
        ];
        let w: f32 = waves
            .iter()
            .map(|(a, b, ph)| ((uv.x * a + uv.y * b) * TAU + ph).sin())
            .sum();
        0.02 * w + 0.05 * fbm(uv * 8.0, 3, Some((8, 8)), seed)
    };
    let h = 1.0 / size as f32;
    Ok(RgbaImage::from_fn(size, size, |x, y| {
        let uv = (Vec2::new(x as f32, y as f32) + 0.5) * h;
        let dx = (height(uv + Vec2::X * h) - height(uv - Vec2::X * h)) / (2.0 * h);
        let drow = (height(uv + Vec2::Y * h) - height(uv - Vec2::Y * h)) / (2.0 * h);
        // Image rows grow downward; tangent-space +y is up the image.
        let n = Vec3::new(-dx * 0.25, drow * 0.25, 1.0).normalize();
        let c = (n * 0.5 + 0.5) * 255.0;
        Rgba([c.x.round() as u8, c.y.round() as u8, c.z.round() as u8, 255])
    }))
}

/// The direction towards the sun of [`sky_cubemap`] (unit, y up), for aligning a light with
/// the sky.
/// ```
/// let sun = bevy_walkthrough::texturing::textures::sun_direction();
/// assert!((sun.length() - 1.0).abs() < 1e-6 && sun.y > 0.3);
/// ```
pub fn sun_direction() -> Vec3 {
    Vec3::new(0.35, 0.7, 0.94).normalize()
}

/// A sky cubemap: six `size × size` faces stacked vertically in the order +X, −X, +Y, −Y,
/// +Z, −Z (sRGB), with a horizon-to-zenith gradient, a sun (at [`sun_direction`]) and soft
/// clouds.
///
/// Faces follow the usual cube-sampling layout (face +X shows `(1, -t, -s)` at texel
/// `(s, t)`, …) with the z axis flipped, the convention of renderers that sample a cubemap
/// at `(x, y, -z)` for the world direction `(x, y, z)` (Bevy's skybox and environment maps
/// do): the texel a world direction samples shows the sky in that direction.
/// ```
/// let sky = bevy_walkthrough::texturing::textures::sky_cubemap(16, 0).unwrap();
/// assert_eq!(sky.dimensions(), (16, 96));
/// // The +Y face (zenith) is bluer than it is red.
/// let p = sky.get_pixel(8, 2 * 16 + 8);
/// assert!(p[2] > p[0]);
/// ```
pub fn sky_cubemap(size: u32, seed: u32) -> Result<RgbaImage, TextureError> {
    check(size)?;
    let sun = sun_direction();
    Ok(RgbaImage::from_fn(size, size * 6, |x, y| {
        let (face, row) = (y / size, y % size);
        let d = cube_direction(
            face,
            (x as f32 + 0.5) / size as f32,
            (row as f32 + 0.5) / size as f32,
        );
        let world = Vec3::new(d.x, d.y, -d.z);
        let c = sky_colour(world, sun, seed).clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
        Rgba([c.x as u8, c.y as u8, c.z as u8, 255])
    }))
}

/// The unit cube-sampling direction of face `face` (+X, −X, +Y, −Y, +Z, −Z) at texture
/// position `(u, v)` in `[0, 1]²`.
fn cube_direction(face: u32, u: f32, v: f32) -> Vec3 {
    let (s, t) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    match face {
        0 => Vec3::new(1.0, -t, -s),
        1 => Vec3::new(-1.0, -t, s),
        2 => Vec3::new(s, 1.0, t),
        3 => Vec3::new(s, -1.0, -t),
        4 => Vec3::new(s, -t, 1.0),
        _ => Vec3::new(-s, -t, -1.0),
    }
    .normalize()
}

fn sky_colour(d: Vec3, sun: Vec3, seed: u32) -> Vec3 {
    let horizon = Vec3::new(0.78, 0.85, 0.92);
    let zenith = Vec3::new(0.25, 0.48, 0.85);
    if d.y < 0.0 {
        return horizon.lerp(Vec3::new(0.35, 0.38, 0.33), (-d.y * 4.0).min(1.0));
    }
    let mut c = horizon.lerp(zenith, d.y.powf(0.6));
    let p = Vec2::new(d.x, d.z) / (d.y + 0.15) * 1.5;
    let cloud = (fbm(p, 5, None, seed) - 0.45).max(0.0) * 2.5 * d.y.min(0.4) / 0.4;
    c = c.lerp(Vec3::splat(0.97), cloud.min(1.0));
    let glow = d.dot(sun).max(0.0);
    c + Vec3::new(1.0, 0.9, 0.7) * (glow.powf(400.0) * 2.0 + glow.powf(12.0) * 0.15)
}

/// What a texture's texels mean, which decides how [`mip_chain`] averages them.
/// ```
/// use bevy_walkthrough::texturing::textures::TexelEncoding;
/// assert_ne!(TexelEncoding::Srgb, TexelEncoding::NormalMap);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TexelEncoding {
    /// sRGB colour (alpha linear): averaged in linear light.
    Srgb,
    /// Linear data: averaged as stored.
    Linear,
    /// Tangent-space normals in `rgb * 2 - 1`: averaged as vectors and renormalised.
    NormalMap,
}

/// The mip levels of a square power-of-two image: `img` itself, then each level a 2 × 2 box
/// average of the one before, down to 1 × 1.
/// ```
/// use bevy_walkthrough::texturing::textures::{grass, mip_chain, TexelEncoding};
/// let chain = mip_chain(&grass(16, 1).unwrap(), TexelEncoding::Srgb).unwrap();
/// let sizes: Vec<u32> = chain.iter().map(|m| m.width()).collect();
/// assert_eq!(sizes, [16, 8, 4, 2, 1]);
/// ```
pub fn mip_chain(img: &RgbaImage, encoding: TexelEncoding) -> Result<Vec<RgbaImage>, TextureError> {
    let (w, h) = img.dimensions();
    if w != h || !w.is_power_of_two() {
        return Err(TextureError::NotSquare(w, h));
    }
    let mut chain = vec![img.clone()];
    while let Some(last) = chain.last().filter(|m| m.width() > 1) {
        let next = halve(last, encoding);
        chain.push(next);
    }
    Ok(chain)
}

fn halve(img: &RgbaImage, encoding: TexelEncoding) -> RgbaImage {
    let decode = |c: u8| {
        let v = c as f32 / 255.0;
        match encoding {
            TexelEncoding::Srgb => srgb_to_linear(v),
            TexelEncoding::Linear | TexelEncoding::NormalMap => v,
        }
    };
    RgbaImage::from_fn(img.width() / 2, img.height() / 2, |x, y| {
        let mut sum = [0.0f32; 4];
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let p = img.get_pixel(2 * x + dx, 2 * y + dy);
            for k in 0..3 {
                sum[k] += decode(p[k]) / 4.0;
            }
            sum[3] += p[3] as f32 / 255.0 / 4.0;
        }
        let rgb = match encoding {
            TexelEncoding::Srgb => Vec3::from_slice(&sum[..3]).map(linear_to_srgb),
            TexelEncoding::Linear => Vec3::from_slice(&sum[..3]),
            TexelEncoding::NormalMap => {
                let n = (Vec3::from_slice(&sum[..3]) * 2.0 - 1.0).normalize_or(Vec3::Z);
                n * 0.5 + 0.5
            }
        };
        let c = (rgb.extend(sum[3]).clamp(glam::Vec4::ZERO, glam::Vec4::ONE) * 255.0).round();
        Rgba([c.x as u8, c.y as u8, c.z as u8, c.w as u8])
    })
}

fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(img: &RgbaImage, x: u32, y: u32) -> Vec3 {
        let p = img.get_pixel(x, y);
        Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
    }

    /// Mean colour jump across the wrap-around seam vs across all interior neighbours.
    fn seam_ratio(img: &RgbaImage) -> f32 {
        let n = img.width();
        let jump =
            |x0: u32, y0: u32, x1: u32, y1: u32| (pixel(img, x0, y0) - pixel(img, x1, y1)).length();
        let (mut seam, mut inner) = (0.0, 0.0);
        for k in 0..n {
            seam += jump(n - 1, k, 0, k) + jump(k, n - 1, k, 0);
            for j in 0..n - 1 {
                inner += jump(j, k, j + 1, k) + jump(k, j, k, j + 1);
            }
        }
        seam / (inner / (n - 1) as f32).max(1.0)
    }

    #[test]
    fn textures_are_deterministic_tileable_and_checked() {
        type Maker = fn(u32, u32) -> Result<RgbaImage, TextureError>;
        let makers: [(&str, Maker); 6] = [
            ("bark", bark),
            ("grass", grass),
            ("leaves", leaves),
            ("sand", sand),
            ("stone", stone),
            ("water", water_normals),
        ];
        for (name, make) in makers {
            let a = make(64, 5).unwrap();
            assert_eq!(a, make(64, 5).unwrap(), "{name} is deterministic");
            assert_ne!(a, make(64, 6).unwrap(), "{name} depends on the seed");
            // Crossing the seam is no rougher than crossing the middle: the image tiles.
            assert!(seam_ratio(&a) < 1.6, "{name} seam ratio {}", seam_ratio(&a));
            assert!(make(100, 1).is_err() && make(4, 1).is_err());
        }
    }

    #[test]
    fn water_normals_decode_to_unit_upward_normals() {
        let img = water_normals(64, 2).unwrap();
        let mut mean = Vec3::ZERO;
        for p in img.pixels() {
            let n = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 127.5 - 1.0;
            assert!((n.length() - 1.0).abs() < 0.02 && n.z > 0.7);
            mean += n;
        }
        mean /= (64 * 64) as f32;
        assert!(
            mean.truncate().length() < 0.05,
            "ripples average out: {mean}"
        );
        assert!(mean.z < 0.999, "but they do tilt");
    }

    #[test]
    fn sky_faces_are_in_cubemap_order() {
        let s = 16;
        let sky = sky_cubemap(s, 0).unwrap();
        let centre = |face: u32| pixel(&sky, s / 2, face * s + s / 2);
        let (up, down) = (centre(2), centre(3));
        assert!(up.z > up.x && down.z < up.z, "zenith blue, ground dark");
        // Side faces show the horizon in the middle row: sky above, ground below.
        for face in [0, 1, 4, 5] {
            let (top, bottom) = (
                pixel(&sky, s / 2, face * s + 1),
                pixel(&sky, s / 2, face * s + s - 2),
            );
            assert!(top.z > bottom.z + 30.0, "face {face}");
        }
    }

    #[test]
    fn mip_chain_averages_in_linear_light_and_keeps_normals_unit() {
        // Black and white texels average to linear grey 0.5, which is sRGB 188, not 128.
        let checker = RgbaImage::from_fn(2, 2, |x, y| {
            let v = if (x + y) % 2 == 0 { 255 } else { 0 };
            Rgba([v, v, v, 255])
        });
        let srgb = mip_chain(&checker, TexelEncoding::Srgb).unwrap();
        assert_eq!(srgb.len(), 2);
        assert!((srgb[1].get_pixel(0, 0)[0] as i32 - 188).abs() <= 1);
        let linear = mip_chain(&checker, TexelEncoding::Linear).unwrap();
        assert!((linear[1].get_pixel(0, 0)[0] as i32 - 128).abs() <= 1);
        for level in mip_chain(&water_normals(32, 1).unwrap(), TexelEncoding::NormalMap).unwrap() {
            for p in level.pixels() {
                let n = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 127.5 - 1.0;
                assert!((n.length() - 1.0).abs() < 0.02, "{n}");
            }
        }
        assert_eq!(
            mip_chain(&RgbaImage::new(4, 2), TexelEncoding::Linear),
            Err(TextureError::NotSquare(4, 2))
        );
    }

    #[test]
    fn the_sun_is_where_sun_direction_says_after_the_z_flip() {
        let s = 32;
        let sky = sky_cubemap(s, 0).unwrap();
        let (mut best, mut at) = (0.0, Vec3::ZERO);
        for face in 0..6 {
            for y in 0..s {
                for x in 0..s {
                    let lum = pixel(&sky, x, face * s + y).element_sum();
                    if lum > best {
                        let d = cube_direction(
                            face,
                            (x as f32 + 0.5) / s as f32,
                            (y as f32 + 0.5) / s as f32,
                        );
                        (best, at) = (lum, Vec3::new(d.x, d.y, -d.z));
                    }
                }
            }
        }
        assert!(
            at.dot(sun_direction()) > 0.99,
            "brightest texel looks at {at}"
        );
    }
}
