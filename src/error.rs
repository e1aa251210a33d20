//! The top-level error and its exit codes.
//!
//! Each layer has its own `thiserror` enum; this one, used only by the command line, wraps
//! them so that the binary can map any failure to an exit code: 2 for bad input (the user can
//! fix it), 1 for everything else (I/O, a failed mesh validation, which would be a bug in
//! soller). It sits at the top of the house: no other layer returns it.

use thiserror::Error;

use crate::build::BuildError;

/// Any error soller can report.
#[derive(Debug, Error)]
pub enum Error {
    /// A value is out of range.
    #[error(transparent)]
    Input(#[from] crate::model::InputError),
    /// A quantity could not be parsed (missing or unknown unit, not a number).
    #[error(transparent)]
    Unit(#[from] crate::units::UnitError),
    /// A design file or flag set is invalid.
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    /// The optics of a design are undefined (for example |a·κ/2| ≥ 1).
    #[error(transparent)]
    Optics(#[from] crate::optics::OpticsError),
    /// An inverse-design problem has no solution.
    #[error(transparent)]
    Solve(#[from] crate::solve::SolveError),
    /// The plate cannot be meshed (no hole fits, border too wide, format limits).
    #[error(transparent)]
    Geometry(#[from] crate::geometry::GeometryError),
    /// Writing or reading a mesh failed.
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    /// A mesh failed one of the named invariant checks.
    #[error("mesh validation failed: {0}")]
    Validation(#[from] crate::validate::ValidationError),
    /// A PSF simulation option is out of range, or its PNG could not be encoded.
    #[error(transparent)]
    Psf(#[from] crate::psf::PsfError),
    /// A report template is invalid or failed to render.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// An LC output could not be produced (not an input error).
    #[error(transparent)]
    Lc(#[from] crate::lc::LcError),
    /// Writing an output file failed.
    #[error(transparent)]
    Stage(#[from] crate::build::StageError),
    /// Writing a CAD file (STEP) failed.
    #[error(transparent)]
    Cad(#[from] crate::io::step::StepError),
    /// A wave-optics input is out of range, or its grid would be too large.
    #[error(transparent)]
    Wave(#[from] crate::wave::WaveError),
    /// The camera simulation: a bad option, or a failed solve.
    #[error(transparent)]
    Camera(#[from] crate::camera::CameraError),
    /// Any other failure of the build (a JSON encoding, an attachment that is not a report).
    #[error(transparent)]
    Build(BuildError),
}

impl From<crate::evaluate::EvaluateError> for Error {
    /// Unwraps the evaluation's error into the layer it came from, so that exit codes follow
    /// it (a dry run and a build refuse with the same code).
    fn from(e: crate::evaluate::EvaluateError) -> Self {
        use crate::evaluate::EvaluateError as E;
        match e {
            E::Input(e) => Error::Input(e),
            E::Design(e) => Error::Design(e),
            E::Optics(e) => Error::Optics(e),
            E::Geometry(e) => Error::Geometry(e),
            E::Camera(e) => Error::Camera(e),
            other => Error::Build(BuildError::Evaluate(other)),
        }
    }
}

impl From<BuildError> for Error {
    /// Unwraps the build's error into the layer it came from, so that exit codes follow it.
    fn from(e: BuildError) -> Self {
        match e {
            BuildError::Input(e) => Error::Input(e),
            BuildError::Design(e) => Error::Design(e),
            BuildError::Optics(e) => Error::Optics(e),
            BuildError::Geometry(e) => Error::Geometry(e),
            BuildError::Mesh(e) => Error::Mesh(e),
            BuildError::Validation(e) => Error::Validation(e),
            BuildError::Stage(e) => Error::Stage(e),
            BuildError::Cad(e) => Error::Cad(e),
            BuildError::Lc(e) => Error::Lc(e),
            BuildError::Psf(e) => Error::Psf(e),
            BuildError::Camera(e) => Error::Camera(e),
            BuildError::Evaluate(e) => e.into(),
            BuildError::Attachment(b) => match b.downcast::<crate::report::ReportError>() {
                Ok(r) => Error::Report(*r),
                Err(b) => Error::Build(BuildError::Attachment(b)),
            },
            other => Error::Build(other),
        }
    }
}

impl Error {
    /// The process exit code for this error: 2 for input the user must change, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Input(_)
            | Error::Unit(_)
            | Error::Design(_)
            | Error::Optics(_)
            | Error::Solve(_) => 2,
            Error::Geometry(e) if e.is_input_error() => 2,
            Error::Mesh(e) if e.is_input_error() => 2,
            Error::Psf(crate::psf::PsfError::OutOfRange { .. }) => 2,
            Error::Report(e) if e.is_input_error() => 2,
            Error::Wave(e) if e.is_input_error() => 2,
            Error::Camera(e) if e.is_input_error() => 2,
            _ => 1,
        }
    }
}
