//! The files `soller lc` reads: a full design with an `lc` section, or a file with only
//! `name` and `lc` (and optionally `mesh`).
//!
//! [`load_lc_design`] looks for a `collimator` key first; with one, the file is loaded and
//! validated exactly as by [`super::load`] (so every other command's rules still apply) and
//! must have an `lc` section; without one, it is read as an [`LcOnlyFile`] (closed,
//! `deny_unknown_fields`) and the camera stack holds the LC layers alone. The design-file
//! format itself is unchanged for every other command: `collimator` stays required there.

use std::path::Path;

use serde::Deserialize;

use crate::lc::Lc;
use crate::model::{InputError, MeshSettings};

use super::file::{LcFile, MeshFile};
use super::{Design, DesignError};

/// A design file read by `soller lc`: a name, the resolved film and, when the file has a
/// collimator, the whole validated design (for the collimator in `assembly.glb`).
#[derive(Debug, Clone, PartialEq)]
pub struct LcDesign {
    /// Design name (the default output folder `out/<name>/`).
    pub name: String,
    /// The resolved `lc` section.
    pub lc: Lc,
    /// The full design when the file has a `collimator`.
    pub design: Option<Design>,
    /// Mesh settings (used for the collimator).
    pub mesh: MeshSettings,
}

impl LcDesign {
    /// From a validated design; it must have an `lc` section.
    pub fn from_design(d: &Design) -> Result<LcDesign, DesignError> {
        let lc = d.lc.clone().ok_or_else(|| {
            InputError::new(
                "lc",
                "(absent)",
                "the design has no lc section; add \"lc\": {} for the default film",
            )
        })?;
        Ok(LcDesign {
            name: d.name.clone(),
            lc,
            design: Some(d.clone()),
            mesh: d.mesh.clone(),
        })
    }
}

/// A design file without a collimator, as `soller lc` accepts it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LcOnlyFile {
    /// Design name.
    pub name: String,
    /// Must be absent or `null` in this form.
    #[serde(default)]
    pub collimator: Option<()>,
    /// The film.
    pub lc: LcFile,
    /// Mesh settings (accepted for symmetry with full designs).
    #[serde(default)]
    pub mesh: Option<MeshFile>,
    /// Derived figures of a resolved file; ignored.
    #[serde(default)]
    pub derived: Option<serde_json::Map<String, serde_json::Value>>,
}

#[derive(Deserialize)]
struct Probe {
    #[serde(default)]
    collimator: Option<serde::de::IgnoredAny>,
}

/// Parses a design for `soller lc` from JSON text (see the module docs); `file` names the
/// source in messages.
pub fn parse_lc_design(json: &str, file: &str) -> Result<LcDesign, DesignError> {
    let has_collimator = serde_json::from_str::<Probe>(json)
        .map(|p| p.collimator.is_some())
        // Malformed JSON: let the full parser report it with line and column.
        .unwrap_or(true);
    if has_collimator {
        let d = super::resolve(&super::parse_file(json, file)?)?;
        return LcDesign::from_design(&d);
    }
    let raw: LcOnlyFile = super::parse_json(json, file)?;
    super::check_name(&raw.name)?;
    let mut mesh = MeshSettings::default();
    if let Some(t) = raw.mesh.as_ref().and_then(|m| m.chord_tolerance.as_ref()) {
        mesh.chord_tolerance = crate::units::parse_positive_length("mesh.chord_tolerance", &t.0)?;
    }
    Ok(LcDesign {
        name: raw.name,
        lc: super::resolve::resolve_lc(&raw.lc)?,
        design: None,
        mesh,
    })
}

/// Reads a design for `soller lc`: with or without a collimator (see the module docs).
pub fn load_lc_design(path: &Path) -> Result<LcDesign, DesignError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    parse_lc_design(&text, &file)
}
