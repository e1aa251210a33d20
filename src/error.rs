//! The top-level error and its exit codes.
//!
//! Each layer has its own `thiserror` enum; this one wraps them so that the binary can map
//! any failure to an exit code: 2 for bad input (the user can fix it), 1 for everything
//! else (I/O, a failed mesh validation, which would be a bug in soller).

use thiserror::Error;

/// Any error soller can report.
#[derive(Debug, Error)]
pub enum Error {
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
    Validation(#[from] crate::mesh::validate::ValidationError),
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
    Output(#[from] crate::output::OutputError),
    /// Writing a CAD file (STEP) failed.
    #[error(transparent)]
    Cad(#[from] crate::cad::CadError),
    /// The camera simulation: a bad option, or a failed solve.
    #[error(transparent)]
    Camera(#[from] crate::camera::CameraError),
}

impl Error {
    /// The process exit code for this error: 2 for input the user must change, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Unit(_) | Error::Design(_) | Error::Optics(_) | Error::Solve(_) => 2,
            Error::Geometry(e) if e.is_input_error() => 2,
            Error::Mesh(e) if e.is_input_error() => 2,
            Error::Psf(crate::psf::PsfError::OutOfRange { .. }) => 2,
            Error::Report(e) if e.is_input_error() => 2,
            Error::Camera(e) if e.is_input_error() => 2,
            _ => 1,
        }
    }
}
