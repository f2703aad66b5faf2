//! Bevy adapters for the texturing kernels: meshes out of [`MeshData`] and lathes, and texture
//! coordinates for any Bevy `Mesh` (paper III.C).
//!
//! * Every kernel returns a [`MeshData`], which is a `MeshBuilder` (see [`crate::mesh`]), so
//!   its output goes straight into `Assets<Mesh>`: `meshes.add(content::vase(0.7)?)`.
//! * [`LatheMeshBuilder`]: a contour in, a textured, curvature-adapted surface of revolution
//!   out (eq. 3–4), configured like Bevy's own primitive builders.
//! * [`with_box_uvs`], [`with_patch_uvs`] (eq. 5) and [`set_projective_uvs`] (eq. 6–9) give an
//!   existing mesh texture coordinates. Projections split vertices where patches meet; every
//!   other attribute is carried over, and tangents, if the mesh had them, are regenerated.

use bevy::mesh::{MeshAccessError, MeshBuilder, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use thiserror::Error;

use super::bspline::{BSpline, BSplineError};
use super::content::ContentError;
use super::lathe::{Lathe, LatheError, LatheSettings, Rows, lathe};
use super::projection::{
    Grouping, PlanarMapping, ProjectionError, UvMesh, box_mapping, group_patches, project_patches,
};
use super::projective_uv::{ProjectiveError, ProjectiveH};
use super::textures::TextureError;
use crate::mesh::MeshData;

/// Why a texturing adapter failed.
/// ```
/// use bevy::prelude::*;
/// use bevy::mesh::PrimitiveTopology;
/// use bevy::asset::RenderAssetUsages;
/// use bevy_walkthrough::texturing::{projection::PlanarMapping, with_box_uvs, TexturingError};
/// let lines = Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default());
/// let mapping = PlanarMapping { texture_size: Vec2::ONE, offset: Vec2::ZERO };
/// assert!(matches!(with_box_uvs(&lines, &mapping), Err(TexturingError::NotTriangleList)));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TexturingError {
    /// Only triangle lists are supported.
    #[error("the mesh is not a triangle list")]
    NotTriangleList,
    /// A needed attribute is absent or of another format.
    #[error("the mesh has no {0} attribute in the expected format")]
    MissingAttribute(&'static str),
    /// The mesh's data lives only in the render world.
    #[error("the mesh's data was moved to the render world (RenderAssetUsages without MAIN_WORLD)")]
    Extracted,
    /// A contour was rejected.
    #[error(transparent)]
    Spline(#[from] BSplineError),
    /// A lathe was rejected.
    #[error(transparent)]
    Lathe(#[from] LatheError),
    /// A planar projection failed.
    #[error(transparent)]
    Projection(#[from] ProjectionError),
    /// A projective mapping failed.
    #[error(transparent)]
    Projective(#[from] ProjectiveError),
    /// A scene piece could not be built.
    #[error(transparent)]
    Content(#[from] ContentError),
    /// A texture could not be made.
    #[error(transparent)]
    Texture(#[from] TextureError),
}

impl From<MeshAccessError> for TexturingError {
    fn from(e: MeshAccessError) -> Self {
        match e {
            MeshAccessError::ExtractedToRenderWorld => Self::Extracted,
            MeshAccessError::NotFound => Self::MissingAttribute("requested"),
        }
    }
}

/// A surface of revolution as a Bevy `MeshBuilder`: a B-spline contour through the given
/// points revolved about the y axis (eq. 3), rows placed by curvature (eq. 4) or evenly.
///
/// `build` never panics: a lathe the kernel rejects is logged and gives an empty mesh; use
/// [`try_mesh`](Self::try_mesh) or [`try_lathe`](Self::try_lathe) to see the error.
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::texturing::LatheMeshBuilder;
/// // A 14 cm goblet, drawn bottom-up in centimetres (x: distance from the axis).
/// let goblet = LatheMeshBuilder::new(&[
///     Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.2), Vec2::new(4.2, 0.6), Vec2::new(1.0, 1.5),
///     Vec2::new(0.6, 6.0), Vec2::new(1.0, 8.0), Vec2::new(4.5, 10.0), Vec2::new(5.0, 14.0),
/// ])
/// .unwrap()
/// .segments(32)
/// .max_deviation(0.014);
/// let mesh: Mesh = goblet.try_mesh().unwrap();
/// assert!(mesh.count_vertices() > 0);
/// assert!(goblet.try_lathe().unwrap().profile_error <= 0.014);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LatheMeshBuilder {
    /// The contour, `x` the distance from the axis.
    pub contour: BSpline<Vec2>,
    /// Segments, sweep, rows, caps, UV repeats.
    pub settings: LatheSettings,
}

impl LatheMeshBuilder {
    /// A lathe of the interpolating B-spline through `points` (drawn bottom-up for an outward
    /// surface), with [`LatheSettings::default`].
    pub fn new(points: &[Vec2]) -> Result<Self, BSplineError> {
        Ok(Self::from_spline(BSpline::interpolate(points, None)?))
    }

    /// A lathe of a given spline.
    pub fn from_spline(contour: BSpline<Vec2>) -> Self {
        Self {
            contour,
            settings: LatheSettings::default(),
        }
    }

    /// Steps around the axis.
    pub fn segments(mut self, segments: u32) -> Self {
        self.settings.segments = segments;
        self
    }

    /// Swept angle in radians (a full turn by default).
    pub fn sweep(mut self, sweep: f32) -> Self {
        self.settings.sweep = sweep;
        self
    }

    /// Rows placed by curvature within `max_deviation` of the true contour (eq. 4).
    pub fn max_deviation(mut self, max_deviation: f32) -> Self {
        self.settings.rows = Rows::Adaptive { max_deviation };
        self
    }

    /// `n` evenly spaced rows instead, for comparison.
    pub fn uniform_rows(mut self, n: u32) -> Self {
        self.settings.rows = Rows::Uniform(n);
        self
    }

    /// Whether open ends off the axis get flat caps.
    pub fn caps(mut self, caps: bool) -> Self {
        self.settings.caps = caps;
        self
    }

    /// Texture repeats around the sweep, and the world length of one repeat along the contour
    /// (`None`: `v` spans 0..1).
    pub fn uv_repeats(mut self, around: f32, along: Option<f32>) -> Self {
        self.settings.u_repeats = around;
        self.settings.v_length = along;
        self
    }

    /// The lathe with its measured errors.
    pub fn try_lathe(&self) -> Result<Lathe, LatheError> {
        lathe(&self.contour, &self.settings)
    }

    /// The mesh, or why the kernel rejected the settings.
    pub fn try_mesh(&self) -> Result<Mesh, LatheError> {
        Ok(self.try_lathe()?.mesh.build())
    }
}

impl MeshBuilder for LatheMeshBuilder {
    fn build(&self) -> Mesh {
        self.try_mesh().unwrap_or_else(|e| {
            warn!("LatheMeshBuilder: {e}; building an empty mesh");
            MeshData::default().build()
        })
    }
}

fn positions_and_indices(mesh: &Mesh) -> Result<(Vec<Vec3>, Vec<u32>), TexturingError> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(TexturingError::NotTriangleList);
    }
    let positions: Vec<Vec3> = match mesh.try_attribute_option(Mesh::ATTRIBUTE_POSITION)? {
        Some(VertexAttributeValues::Float32x3(v)) => v.iter().map(|p| Vec3::from(*p)).collect(),
        _ => return Err(TexturingError::MissingAttribute("position")),
    };
    let indices = match mesh.try_indices_option()? {
        Some(i) => i.iter().map(|i| i as u32).collect(),
        None => (0..positions.len() as u32).collect(),
    };
    Ok((positions, indices))
}

/// A copy of `mesh` with box-mapped `UV_0`: every triangle projected onto the coordinate plane
/// nearest its normal, `mapping` giving the world size of one texture repeat.
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::texturing::{projection::PlanarMapping, with_box_uvs};
/// let cube = Cuboid::new(2.0, 2.0, 2.0).mesh().build();
/// let tiled = with_box_uvs(&cube, &PlanarMapping { texture_size: Vec2::splat(0.5), offset: Vec2::ZERO }).unwrap();
/// assert_eq!(tiled.count_vertices(), 24); // one vertex per face corner, as before
/// ```
pub fn with_box_uvs(mesh: &Mesh, mapping: &PlanarMapping) -> Result<Mesh, TexturingError> {
    let (positions, indices) = positions_and_indices(mesh)?;
    let out = box_mapping(&positions, &indices, mapping)?;
    remap_with_uvs(mesh, &out)
}

/// A copy of `mesh` whose patches (grouped by `grouping`) are each projected onto the plane
/// nearest their general direction, the average of their triangle normals (eq. 5).
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::texturing::projection::{Grouping, PlanarMapping};
/// use bevy_walkthrough::texturing::with_patch_uvs;
/// let cube = Cuboid::default().mesh().build();
/// let sides = Grouping::Smooth { max_angle: 0.3 };
/// let uv = with_patch_uvs(&cube, sides, &PlanarMapping::default()).unwrap();
/// assert!(uv.contains_attribute(Mesh::ATTRIBUTE_UV_0));
/// ```
pub fn with_patch_uvs(
    mesh: &Mesh,
    grouping: Grouping,
    mapping: &PlanarMapping,
) -> Result<Mesh, TexturingError> {
    let (positions, indices) = positions_and_indices(mesh)?;
    let labels = group_patches(&positions, &indices, grouping)?;
    let out = project_patches(&positions, &indices, &labels, mapping)?;
    remap_with_uvs(mesh, &out)
}

/// Gives every corner its projected UV, then merges corners that agree on every attribute,
/// so vertices split only where patches meet; tangents are regenerated if the mesh had them.
fn remap_with_uvs(mesh: &Mesh, out: &UvMesh) -> Result<Mesh, TexturingError> {
    // One vertex per corner, in corner order (a mesh without indices already is).
    let mut copy = mesh.clone();
    copy.try_duplicate_vertices()?;
    let corner_uvs: Vec<[f32; 2]> = out
        .indices
        .iter()
        .map(|&v| out.uvs[v as usize].into())
        .collect();
    copy.try_insert_attribute(Mesh::ATTRIBUTE_UV_0, corner_uvs)?;
    copy.merge_duplicate_vertices()
        .map_err(|_| TexturingError::Extracted)?;
    refresh_tangents(&mut copy)?;
    Ok(copy)
}

/// Sets `UV_0` of every vertex from a projective matrix `H` (eq. 6), fitted for instance with
/// [`fit_general`](super::projective_uv::fit_general) from feature points whose texture
/// coordinates are in UV units; tangents, if present, are regenerated.
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::texturing::projective_uv::ProjectiveH;
/// use bevy_walkthrough::texturing::set_projective_uvs;
/// let mut quad = Rectangle::new(2.0, 2.0).mesh().build();
/// // An orthographic slide: u = x / 2 + 0.5, v = 0.5 - y / 2.
/// let h = ProjectiveH { rows: [[0.5, 0.0, 0.0, 0.5], [0.0, -0.5, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]] };
/// set_projective_uvs(&mut quad, &h).unwrap();
/// let Some(bevy::mesh::VertexAttributeValues::Float32x2(uvs)) = quad.attribute(Mesh::ATTRIBUTE_UV_0)
/// else { unreachable!() };
/// let corner = quad.attribute(Mesh::ATTRIBUTE_POSITION).unwrap().as_float3().unwrap()
///     .iter().position(|p| *p == [1.0, 1.0, 0.0]).unwrap();
/// assert_eq!(uvs[corner], [1.0, 0.0], "the top right corner maps to the slide's top right");
/// ```
pub fn set_projective_uvs(mesh: &mut Mesh, h: &ProjectiveH) -> Result<(), TexturingError> {
    let (positions, _) = positions_and_indices(mesh)?;
    let uvs: Vec<[f32; 2]> = h.uvs(&positions)?.into_iter().map(Into::into).collect();
    mesh.try_insert_attribute(Mesh::ATTRIBUTE_UV_0, uvs)?;
    refresh_tangents(mesh)
}

fn refresh_tangents(mesh: &mut Mesh) -> Result<(), TexturingError> {
    if mesh.try_contains_attribute(Mesh::ATTRIBUTE_TANGENT)? && mesh.generate_tangents().is_err() {
        mesh.try_remove_attribute(Mesh::ATTRIBUTE_TANGENT)?;
    }
    Ok(())
}
