//! Generated textures ([`super::textures`]) as Bevy `Image`s: repeating, mipmapped and
//! anisotropically filtered colour maps, a linear normal map, and the sky as a cubemap for a
//! `Skybox` and an environment light.

use ::image::RgbaImage;
use bevy::asset::RenderAssetUsages;
use bevy::image::{ImageAddressMode, ImageSampler, ImageSamplerDescriptor};
use bevy::prelude::*;
use bevy::render::render_resource::{
    Extent3d, TextureDimension, TextureFormat, TextureViewDescriptor, TextureViewDimension,
};

use super::mesh::TexturingError;
use super::textures::{self, TexelEncoding, TextureError, mip_chain};

/// A square power-of-two texture as a tiling `Image` with its full mip chain: sRGB for colour
/// ([`TexelEncoding::Srgb`]), linear otherwise (normal maps, data); repeat addressing, linear
/// filtering, 16× anisotropy.
/// ```
/// use bevy::render::render_resource::TextureFormat;
/// use bevy_walkthrough::texturing::textures::{water_normals, TexelEncoding};
/// use bevy_walkthrough::texturing::texture_image;
/// let img = texture_image(&water_normals(64, 1).unwrap(), TexelEncoding::NormalMap).unwrap();
/// assert_eq!(img.texture_descriptor.format, TextureFormat::Rgba8Unorm);
/// assert_eq!(img.texture_descriptor.mip_level_count, 7);
/// ```
pub fn texture_image(img: &RgbaImage, encoding: TexelEncoding) -> Result<Image, TextureError> {
    let chain = mip_chain(img, encoding)?;
    let format = match encoding {
        TexelEncoding::Srgb => TextureFormat::Rgba8UnormSrgb,
        TexelEncoding::Linear | TexelEncoding::NormalMap => TextureFormat::Rgba8Unorm,
    };
    let mut image = Image::new_uninit(
        Extent3d {
            width: img.width(),
            height: img.height(),
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        format,
        RenderAssetUsages::default(),
    );
    image.texture_descriptor.mip_level_count = chain.len() as u32;
    image.data = Some(
        chain
            .iter()
            .flat_map(|m| m.as_raw().iter().copied())
            .collect(),
    );
    let mut sampler = ImageSamplerDescriptor::linear();
    sampler.set_address_mode(ImageAddressMode::Repeat);
    sampler.anisotropy_clamp = 16;
    image.sampler = ImageSampler::Descriptor(sampler);
    Ok(image)
}

/// Six stacked `size × size` faces (+X, −X, +Y, −Y, +Z, −Z, as [`textures::sky_cubemap`]
/// makes them) as a cube `Image`, for `Skybox` and `GeneratedEnvironmentMapLight`.
/// ```
/// use bevy::render::render_resource::TextureViewDimension;
/// use bevy_walkthrough::texturing::{sky_cubemap_image, textures::sky_cubemap};
/// let sky = sky_cubemap_image(&sky_cubemap(16, 0).unwrap()).unwrap();
/// assert_eq!(sky.texture_descriptor.size.depth_or_array_layers, 6);
/// let view = sky.texture_view_descriptor.as_ref().unwrap();
/// assert_eq!(view.dimension, Some(TextureViewDimension::Cube));
/// ```
pub fn sky_cubemap_image(faces: &RgbaImage) -> Result<Image, TexturingError> {
    let (w, h) = faces.dimensions();
    if w == 0 || h != 6 * w {
        return Err(TexturingError::Texture(TextureError::NotSquare(w, h / 6)));
    }
    let mut image = Image::new(
        Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        faces.as_raw().clone(),
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::default(),
    );
    image
        .reinterpret_stacked_2d_as_array(6)
        .map_err(|_| TexturingError::Texture(TextureError::NotSquare(w, h / 6)))?;
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        dimension: Some(TextureViewDimension::Cube),
        ..default()
    });
    image.sampler = ImageSampler::linear();
    Ok(image)
}

/// Handles of every generated texture of the landscape.
#[derive(Debug, Clone, PartialEq, Reflect)]
pub struct LandscapeTextures {
    /// Bark (sRGB).
    pub bark: Handle<Image>,
    /// Meadow grass (sRGB).
    pub grass: Handle<Image>,
    /// Foliage (sRGB).
    pub leaves: Handle<Image>,
    /// Sand and pebbles (sRGB).
    pub sand: Handle<Image>,
    /// Stone (sRGB).
    pub stone: Handle<Image>,
    /// Water ripples, tangent-space normal map (linear).
    pub water_normals: Handle<Image>,
    /// The sky cubemap.
    pub sky: Handle<Image>,
}

impl LandscapeTextures {
    /// Draws every texture (`size` texels square, the sky `sky_size` per face) from `seed` and
    /// adds it to `images`.
    /// ```
    /// use bevy::prelude::*;
    /// use bevy_walkthrough::texturing::LandscapeTextures;
    /// let mut images = Assets::<Image>::default();
    /// let t = LandscapeTextures::generate(&mut images, 16, 16, 1).unwrap();
    /// assert!(images.get(&t.sky).is_some() && images.len() == 7);
    /// ```
    pub fn generate(
        images: &mut Assets<Image>,
        size: u32,
        sky_size: u32,
        seed: u32,
    ) -> Result<Self, TexturingError> {
        let mut add = |img: Result<RgbaImage, TextureError>, encoding| {
            Ok::<_, TexturingError>(images.add(texture_image(&img?, encoding)?))
        };
        let srgb = TexelEncoding::Srgb;
        Ok(Self {
            bark: add(textures::bark(size, seed), srgb)?,
            grass: add(textures::grass(size, seed), srgb)?,
            leaves: add(textures::leaves(size, seed), srgb)?,
            sand: add(textures::sand(size, seed), srgb)?,
            stone: add(textures::stone(size, seed), srgb)?,
            water_normals: add(
                textures::water_normals(size, seed),
                TexelEncoding::NormalMap,
            )?,
            sky: images.add(sky_cubemap_image(&textures::sky_cubemap(sky_size, seed)?)?),
        })
    }
}
