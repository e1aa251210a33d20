//! The collimator's file formats, as `--format` names them.

use crate::model::InputError;

/// What a file is: its format and the unit of its lengths, as listed in the summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Kind {
    /// File format, e.g. "binary STL".
    pub format: &'static str,
    /// Unit of lengths and axes, e.g. "mm, Z up".
    pub unit: &'static str,
}

/// The formats `soller build` writes unless `--format` says otherwise: STEP is written only
/// when asked (`--format step`, or `+step` on top of these), because a large plate's STEP
/// takes most of the build time and is rarely wanted with the meshes.
pub const DEFAULT_FORMATS: &str = "stl,glb,3mf";

/// A mesh output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Format {
    /// Binary STL, millimetres, z up.
    Stl,
    /// glTF 2.0 binary, metres, +Y up.
    Glb,
    /// 3MF Core, millimetres, z up (one object).
    ThreeMf,
    /// STEP AP214, millimetres, z up: a flat plate as an instanced assembly of touching
    /// solids (one cell solid placed in rows, plus the rim; [`crate::io::step::assembly`]),
    /// which CAD tools open in seconds; a bent plate as its single solid ([`Format::StepSolid`]).
    Step,
    /// STEP AP214, millimetres, z up, the plate as one solid: exact B-rep when flat or a bent
    /// square lattice in a rectangle, faceted B-rep for other bent plates. For booleans and
    /// surface areas; slow to import at many holes.
    StepSolid,
    /// GDSII mask layout, µm / nm (no mesh; see [`crate::io::gds`]).
    Gds,
    /// Nanoscribe GWL two-photon job folder `gwl/`, µm (no mesh; see [`crate::io::gwl`]).
    Gwl,
    /// An opengate (GATE 10) Python geometry `gate/collimator.py`, mm (designs with a
    /// `radiation` section; [`crate::radiation::export`]).
    Gate,
    /// NeXus `NXcollimator` fields `nexus/NXcollimator.json` and their h5py writer (designs
    /// with a `radiation` section).
    Nexus,
    /// A McStas `Collimator_linear` line `mcstas/collimator_linear.instr`, m and arc minutes
    /// (designs with a `radiation` section).
    Mcstas,
}

impl Format {
    /// File name inside the output folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Stl => "collimator.stl",
            Format::Glb => "collimator.glb",
            Format::ThreeMf => "collimator.3mf",
            Format::Step => "collimator.step",
            Format::StepSolid => "collimator-solid.step",
            Format::Gds => "collimator.gds",
            Format::Gwl => "gwl/job.gwl",
            Format::Gate => "gate/collimator.py",
            Format::Nexus => "nexus/NXcollimator.json",
            Format::Mcstas => "mcstas/collimator_linear.instr",
        }
    }

    /// Human-readable format name for the summary.
    pub fn describe(self) -> &'static str {
        match self {
            Format::Stl => "binary STL",
            Format::Glb => "glTF 2.0 binary (GLB)",
            Format::ThreeMf => "3MF Core",
            Format::Step => "STEP AP214 (ISO 10303-21), instanced assembly",
            Format::StepSolid => "STEP AP214 (ISO 10303-21), single solid",
            Format::Gds => "GDSII stream",
            Format::Gwl => "Nanoscribe GWL",
            Format::Gate => "opengate (GATE 10) Python geometry",
            Format::Nexus => "NeXus NXcollimator fields (JSON)",
            Format::Mcstas => "McStas Collimator_linear component",
        }
    }

    /// Format and unit, as the summary lists them.
    pub fn kind(self) -> Kind {
        Kind {
            format: self.describe(),
            unit: self.unit(),
        }
    }

    /// Length unit and axes of the file.
    pub fn unit(self) -> &'static str {
        match self {
            Format::Stl | Format::ThreeMf | Format::Step | Format::StepSolid => "mm, Z up",
            Format::Glb => "m, +Y up",
            Format::Gds => "user unit 1 µm, database unit 1 nm",
            Format::Gwl => "µm",
            Format::Gate => "mm (× g4_units.mm), g/cm³",
            Format::Nexus => "as each field's units (degrees, mm, Hz)",
            Format::Mcstas => "m, arc minutes",
        }
    }

    /// True for the mesh formats (streamed from the validated mesh); false for GDSII and GWL,
    /// which instance the lattice and need no mesh, and for the simulation exports.
    pub fn is_mesh(self) -> bool {
        !matches!(self, Format::Gds | Format::Gwl) && !self.is_simulation()
    }

    /// True for the lithography formats (GDSII, GWL).
    pub fn is_litho(self) -> bool {
        matches!(self, Format::Gds | Format::Gwl)
    }

    /// True for the simulation exports (GATE, NeXus, McStas), which need a `radiation`
    /// section.
    pub fn is_simulation(self) -> bool {
        matches!(self, Format::Gate | Format::Nexus | Format::Mcstas)
    }

    /// Parses a comma-separated list such as `stl,glb`; entries written `+step` add to
    /// [`DEFAULT_FORMATS`] instead of replacing them.
    pub fn parse_list(s: &str) -> Result<Vec<Format>, InputError> {
        let mut v = Vec::new();
        let adds = s.split(',').any(|p| p.trim().starts_with('+'));
        let defaults = DEFAULT_FORMATS.split(',').filter(|_| adds);
        for part in defaults
            .chain(s.split(','))
            .map(str::trim)
            .filter(|p| !p.is_empty())
        {
            let part = part.strip_prefix('+').unwrap_or(part);
            let f = match part.to_ascii_lowercase().as_str() {
                "stl" => Format::Stl,
                "glb" | "gltf" => Format::Glb,
                "3mf" => Format::ThreeMf,
                "step" | "stp" => Format::Step,
                "step-solid" | "stp-solid" => Format::StepSolid,
                "gds" | "gdsii" | "gds2" => Format::Gds,
                "gwl" => Format::Gwl,
                "gate" | "opengate" => Format::Gate,
                "nexus" | "nxcollimator" => Format::Nexus,
                "mcstas" => Format::Mcstas,
                _ => {
                    return Err(InputError::new(
                        "--format",
                        part,
                        "must be a comma-separated list of: stl, glb, 3mf, step, step-solid, gds, gwl, gate, nexus, mcstas",
                    ));
                }
            };
            if !v.contains(&f) {
                v.push(f);
            }
        }
        if v.is_empty() {
            return Err(InputError::new(
                "--format",
                s,
                "must name at least one of: stl, glb, 3mf, step, step-solid, gds, gwl, gate, nexus, mcstas",
            ));
        }
        v.sort();
        Ok(v)
    }
}
