//! What a tileset is made from: meshes ("items") in one y-up metre frame (x east, y up,
//! z south, the engine's and glTF's axes), the features they belong to (a building, an
//! object) with their attributes, and the materials features are drawn with. A
//! [`TileScene`] is built from a city ([`TileScene::from_city`]) or item by item from any
//! mesh source; `frame` places its origin on the globe.

use std::io::{Read, Seek};

use glam::{DVec2, Vec3};

use super::TilesError;
use crate::gis::core::city::{self, CityError, CityOptions, CityReport};
use crate::gis::core::crs::{LocalFrame, enu_to_y_up};
use crate::gis::core::read::Shapefile;
use crate::gis::core::{Attributes, Value};
use crate::mesh::core::MeshData;

/// A scene to tile.
#[derive(Debug, Clone, Default)]
pub struct TileScene {
    /// The meshes.
    pub items: Vec<SceneItem>,
    /// The features items belong to; their attributes become the tiles' metadata.
    pub features: Vec<Feature>,
    /// The materials features are drawn with.
    pub materials: Vec<TileMaterial>,
    /// Where the scene's origin is on the WGS 84 globe (its ENU frame); `None` for a local
    /// scene, written without a root transform.
    pub frame: Option<LocalFrame>,
    /// The metadata class every feature belongs to (e.g. `building`).
    pub class: String,
}

/// One mesh of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneItem {
    /// Positions (y-up metres in the scene frame), triangles, optional normals (made at
    /// creases when absent); other attributes are ignored.
    pub mesh: MeshData,
    /// The feature (index into [`TileScene::features`]).
    pub feature: u32,
    /// Never cut between tiles (a building); otherwise an item over the tile budget is cut
    /// into pieces by space.
    pub keep_whole: bool,
}

/// A feature: what a user picks in a viewer and reads attributes of.
#[derive(Debug, Clone, PartialEq)]
pub struct Feature {
    /// Its attributes, in field order.
    pub attributes: Attributes,
    /// Its material (index into [`TileScene::materials`]).
    pub material: u32,
}

/// A plain PBR material.
#[derive(Debug, Clone, PartialEq)]
pub struct TileMaterial {
    /// Name.
    pub name: String,
    /// Linear RGBA base colour.
    pub color: [f32; 4],
    /// Drawn from both sides.
    pub double_sided: bool,
}

impl TileScene {
    /// An empty scene whose features are of metadata class `class`.
    pub fn new(class: impl Into<String>) -> Self {
        Self {
            class: class.into(),
            ..Self::default()
        }
    }

    /// Adds a material; returns its index.
    pub fn add_material(&mut self, material: TileMaterial) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    /// Adds a feature; returns its index.
    pub fn add_feature(&mut self, attributes: Attributes, material: u32) -> u32 {
        self.features.push(Feature {
            attributes,
            material,
        });
        (self.features.len() - 1) as u32
    }

    /// Triangles of every item.
    pub fn triangle_count(&self) -> usize {
        self.items.iter().map(|i| i.mesh.triangle_count()).sum()
    }

    /// Checks every item's mesh and its feature and material indices.
    pub fn validate(&self) -> Result<(), TilesError> {
        for (i, item) in self.items.iter().enumerate() {
            item.mesh
                .validate()
                .map_err(|source| TilesError::Mesh { item: i, source })?;
            let feature = self.features.get(item.feature as usize);
            if feature.is_none_or(|f| f.material as usize >= self.materials.len()) {
                return Err(TilesError::Json(format!(
                    "item {i}: feature {} or its material does not exist",
                    item.feature
                )));
            }
        }
        if self.triangle_count() == 0 {
            return Err(TilesError::Empty);
        }
        Ok(())
    }

    /// A city from a shapefile, built as `options` say (see `gis::city`): one feature per
    /// building with the `.dbf` fields and what the rules decided (`record`, `class`,
    /// `base_m`, `height_m`), one material per rule class, the scene placed by the city's
    /// frame.
    pub fn from_city<R: Read + Seek>(
        file: &mut Shapefile<R>,
        options: &CityOptions,
        ground: &dyn Fn(DVec2) -> Option<f64>,
    ) -> Result<(TileScene, CityReport), CityError> {
        let rules = &options.rules;
        let mut scene = TileScene::new("building");
        let default = scene.add_material(TileMaterial {
            name: "default".into(),
            color: rules.default_style.color,
            double_sided: false,
        });
        for class in &rules.classes {
            scene.add_material(TileMaterial {
                name: class.name.clone(),
                color: class.style.color,
                double_sided: false,
            });
        }
        let (frame, report) = city::for_each_building(file, options, ground, |b| {
            let class = b.decision.class;
            let mut attributes = vec![
                ("record".to_string(), Value::Number(b.record as f64)),
                (
                    "class".to_string(),
                    Value::Text(class.map_or("default".into(), |c| rules.classes[c].name.clone())),
                ),
                ("base_m".to_string(), Value::Number(b.decision.base)),
                (
                    "height_m".to_string(),
                    Value::Number(b.decision.top - b.decision.base),
                ),
            ];
            attributes.extend(b.attributes.0);
            let material = class.map_or(default, |c| c as u32 + 1);
            let feature = scene.add_feature(Attributes(attributes), material);
            let shift: Vec3 = enu_to_y_up(b.anchor);
            // Normals are left out: walls and roofs are flat, and the writer makes them
            // again at 40° creases, so a million buildings keep only what they need.
            let mesh = MeshData {
                positions: b.mesh.positions.iter().map(|p| *p + shift).collect(),
                indices: b.mesh.indices,
                ..MeshData::default()
            };
            scene.items.push(SceneItem {
                mesh,
                feature,
                keep_whole: true,
            });
        })?;
        scene.frame = Some(frame);
        Ok((scene, report))
    }
}
