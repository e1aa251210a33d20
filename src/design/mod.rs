//! The design file: the format, its parsing and validation, the resolved form and the schema.
//!
//! # Design
//!
//! This module is the file format only; what a collimator *is* lives in [`crate::model`],
//! and the pure layers (optics, solve, fab, psf, lc, geometry) never see a file.
//!
//! * [`text`]: quantity strings with units (`"6 mm"`, `"15.19 deg"`), as written;
//! * [`file`](mod@file): the file types, mirroring the JSON exactly (`deny_unknown_fields`, `JsonSchema`);
//! * [`resolve`](mod@resolve): file types → a validated [`Design`], every rule checked once;
//! * [`resolved`]: a [`Design`] → the file format again, every dimension filled in;
//! * [`schema`](mod@schema): the JSON Schema `soller schema` prints;
//! * [`lc_only`]: the collimator-less files `soller lc` also reads;
//! * [`litho`]: the `litho` and `process.two_photon` sections (GDSII mask, two-photon job).
//!
//! Errors are one line and name the field path (`collimator.wall`), the value and the limit;
//! JSON errors carry line and column.

pub mod file;
pub mod lc_only;
pub mod litho;
pub mod resolve;
pub mod resolved;
pub mod schema;
pub mod text;

use std::path::Path;

use thiserror::Error;

use crate::fab::{FabReport, ProcessChoice};
use crate::lc::Lc;
use crate::model::{Collimator, InputError, MeshSettings, OpticsSettings};
use crate::optics::{OpticsError, OpticsReport};
use crate::psf::{Psf, PsfError, PsfOptions};
use crate::solve::SolveError;
use crate::units::UnitError;

pub use crate::model::{
    DEFAULT_BEND_TOLERANCE_MAX, DEFAULT_BORDER_MAX, DEFAULT_CHORD_TOLERANCE, Lattice, Outline,
};
pub use file::{
    CollimatorFile, DesignFile, LatticeFile, LcFile, LcLayerFile, MaterialFile, MeshFile,
    MixtureFile, OpticsFile, OutlineFile, ProcessFile, RadiationFile,
};
pub use lc_only::{LcDesign, load_lc_design, parse_lc_design};
pub use resolve::{CollimatorInputs, check_name, collimator_inputs, resolve, resolve_process};
pub use schema::schema;
pub use text::{
    AngleText, AttenuationText, DensityText, EnergyText, LengthText, RatioText, SignedLengthText,
};

/// A validated design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name; also the default output folder `out/<name>/`.
    pub name: String,
    /// The collimator.
    pub collimator: Collimator,
    /// Optics settings.
    pub optics: OpticsSettings,
    /// Mesh settings.
    pub mesh: MeshSettings,
    /// The fabrication process the design is meant for, when it names one.
    pub process: Option<ProcessChoice>,
    /// The LC film under the collimator, when the file has an `lc` section.
    pub lc: Option<Lc>,
    /// GDSII settings, when the file has a `litho` section (defaults otherwise).
    pub litho: Option<crate::model::LithoSettings>,
    /// Two-photon job settings, when the process section has `two_photon` (defaults otherwise).
    pub two_photon: Option<crate::model::TwoPhotonSettings>,
    /// The radiation settings, when the file has a `radiation` section.
    pub radiation: Option<crate::radiation::Settings>,
}

/// Errors in a design file or in the flags that stand for one. All are the user's to fix
/// (exit code 2).
#[derive(Debug, Error)]
pub enum DesignError {
    /// A field is out of range.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A quantity could not be parsed (missing or unknown unit, not a number).
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// The collimator's dimensions have no solution (Eq. 1).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The file is not valid JSON or does not match the format (unknown key, wrong type…).
    #[error("{file}: {path}{message}")]
    Format {
        /// The file (or `<string>`).
        file: String,
        /// The field path followed by ": ", or empty.
        path: String,
        /// serde's message, with line and column.
        message: String,
    },
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The collimator does not give enough quantities.
    #[error("collimator: {0}")]
    Incomplete(String),
}

impl DesignError {
    /// The process exit code: every design error is the user's to fix (2).
    pub fn exit_code(&self) -> u8 {
        2
    }
}

/// Parses JSON text into the file types (no validation beyond the format). `file` names the
/// source in messages.
pub fn parse_file(json: &str, file: &str) -> Result<DesignFile, DesignError> {
    parse_json(json, file)
}

/// Parses JSON text into any serde file type, with errors that name the key path (or, for
/// syntax errors, the line and column). Shared by every file format soller reads.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    json: &str,
    file: &str,
) -> Result<T, DesignError> {
    let de = &mut serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let syntax = e.inner().is_syntax() || e.inner().is_eof();
        let path = if syntax || path.is_empty() || path == "." {
            String::new()
        } else {
            format!("{path}: ")
        };
        DesignError::Format {
            file: crate::units::one_line(file).into_owned(),
            path: crate::units::one_line(&path).into_owned(),
            message: crate::units::one_line(&e.into_inner().to_string()).into_owned(),
        }
    })
}

/// Reads, parses and validates a design file.
pub fn load(path: &Path) -> Result<Design, DesignError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    resolve(&parse_file(&text, &file)?)
}

/// Reads and parses a design file without resolving it (for `soller solve --design`).
pub fn load_file(path: &Path) -> Result<DesignFile, DesignError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    parse_file(&text, &file)
}

/// Parses and validates a design given as JSON text.
pub fn parse_str(json: &str) -> Result<Design, DesignError> {
    resolve(&parse_file(json, "<design>")?)
}

impl Design {
    /// Every optical figure of the design (Eq. 1–6), as `soller optics --design FILE` prints.
    pub fn optics_report(&self) -> Result<OpticsReport, OpticsError> {
        crate::optics::report_for(&self.collimator, &self.optics)
    }

    /// The design checked against every fabrication preset (its own process marked).
    pub fn fab_report(&self) -> FabReport {
        crate::fab::check(
            &self.collimator,
            self.process.as_ref(),
            &self.two_photon.unwrap_or_default(),
        )
    }

    /// The design's PSF for `opts`.
    pub fn psf(&self, opts: &PsfOptions) -> Result<Psf, PsfError> {
        crate::psf::simulate(&self.name, &self.collimator, opts)
    }
}
