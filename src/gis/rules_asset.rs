//! Rule files as Bevy assets: `*.rules.ron` files load into [`CityRules`] through
//! [`RulesLoader`]. A `.shp` city names its rule file in its loader settings and reads it as
//! a load dependency, so editing the rule file reloads the city where the app watches files
//! (Bevy's `file_watcher` feature).

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;

use super::rules::{Rules, RulesError};

/// A loaded rule file.
#[derive(Asset, TypePath, Debug, Clone, PartialEq)]
pub struct CityRules(pub Rules);

/// Why a rule file failed to load.
#[derive(Debug, thiserror::Error)]
pub enum RulesLoadError {
    /// The bytes could not be read.
    #[error("could not read the rule file: {0}")]
    Io(#[from] std::io::Error),
    /// Not UTF-8 text.
    #[error("the rule file is not UTF-8 text")]
    NotText,
    /// Not a valid rule file.
    #[error(transparent)]
    Rules(#[from] RulesError),
}

/// Loads `*.rules.ron` rule files.
#[derive(Debug, Default, TypePath)]
pub struct RulesLoader;

/// The extension of rule files.
pub const RULES_EXTENSION: &str = "rules.ron";

impl AssetLoader for RulesLoader {
    type Asset = CityRules;
    type Settings = ();
    type Error = RulesLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        _load_context: &mut LoadContext<'_>,
    ) -> Result<CityRules, RulesLoadError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        parse_rules(&bytes).map(CityRules)
    }

    fn extensions(&self) -> &[&str] {
        &[RULES_EXTENSION]
    }
}

/// A rule file's bytes as [`Rules`].
pub(crate) fn parse_rules(bytes: &[u8]) -> Result<Rules, RulesLoadError> {
    let text = std::str::from_utf8(bytes).map_err(|_| RulesLoadError::NotText)?;
    Ok(Rules::from_ron(text)?)
}
