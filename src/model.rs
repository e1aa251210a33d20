//! The domain model: what a collimator *is*, independent of any file format.
//!
//! # Design
//!
//! This is the bottom of the house after [`crate::units`]: every pure query (`optics`,
//! `solve`, `fab`, `psf`, `wave`, `lc`, `camera`, `geometry`) takes these types and plain
//! numbers, and nothing here knows about design files, outputs or the command line. Lengths
//! are `f64` millimetres and angles degrees (fields named `_deg`) or radians (`_rad`).
//!
//! The one input-error shape, [`InputError`] `{ field, value, limit }`, lives here too, so
//! that every layer that refuses a value says the same three things: which field (a design
//! path such as `collimator.wall` or a flag such as `--height`), the value as written, and the
//! limit it breaks.

use serde::Serialize;
use thiserror::Error;

/// A value the user gave is out of its range: the field (design path or flag), the value as
/// written, and the limit it breaks. Printed as one line, `field = value: limit`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{} = {}: {}", crate::units::one_line(.field), crate::units::one_line(.value), crate::units::one_line(.limit))]
pub struct InputError {
    /// The field or flag, e.g. `collimator.wall` or `--height`.
    pub field: String,
    /// The value given, as written.
    pub value: String,
    /// The limit it breaks.
    pub limit: String,
}

impl InputError {
    /// An input error for `field` whose `value` breaks `limit`.
    pub fn new(
        field: impl Into<String>,
        value: impl Into<String>,
        limit: impl Into<String>,
    ) -> Self {
        InputError {
            field: field.into(),
            value: value.into(),
            limit: limit.into(),
        }
    }
}

/// Lattice of holes; the hole shape follows the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lattice {
    /// Square lattice of square holes (the paper's); the default.
    #[default]
    Square,
    /// Hexagonal (triangular) lattice of hexagonal holes, flats facing neighbours (honeycomb).
    Hexagonal,
}

impl Lattice {
    /// The hole shape this lattice carries: square holes on the square lattice, hexagons on
    /// the hexagonal one.
    pub fn hole_shape(self) -> HoleShape {
        match self {
            Lattice::Square => HoleShape::Square,
            Lattice::Hexagonal => HoleShape::Hexagon,
        }
    }
}

/// Shape of the holes (the lattice follows it: square holes on a square lattice, hexagons on
/// a hexagonal lattice, circles on a square lattice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HoleShape {
    /// Square holes of side a on a square lattice (the paper's).
    Square,
    /// Regular hexagons, a across flats, on a hexagonal lattice (honeycomb).
    Hexagon,
    /// Round holes of diameter a on a square lattice.
    Circle,
}

/// The plate's outline in the xy plane, centred on the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outline {
    /// Width along x (the bend direction) and depth along y, millimetres.
    Rectangle {
        /// Along x, mm.
        width: f64,
        /// Along y, mm.
        depth: f64,
    },
    /// A disc of this diameter, mm.
    Circle {
        /// Diameter, mm.
        diameter: f64,
    },
}

impl Outline {
    /// The width along the bend (x): rectangle width or circle diameter, mm. This is the W of
    /// Eq. 2 (β = W·κ).
    pub fn bend_width(&self) -> f64 {
        match *self {
            Outline::Rectangle { width, .. } => width,
            Outline::Circle { diameter } => diameter,
        }
    }

    /// The smaller of the outline's dimensions (rectangle: min(width, depth); circle: diameter).
    pub fn smaller_dimension(&self) -> f64 {
        match *self {
            Outline::Rectangle { width, depth } => width.min(depth),
            Outline::Circle { diameter } => diameter,
        }
    }

    /// The area enclosed by the outline, mm².
    pub fn area(&self) -> f64 {
        match *self {
            Outline::Rectangle { width, depth } => width * depth,
            Outline::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        }
    }
}

/// The collimator, every dimension resolved (millimetres, degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct Collimator {
    /// Plate height H, mm.
    pub height: f64,
    /// Hole pitch w (hole + wall), mm.
    pub pitch: f64,
    /// Wall thickness g, mm.
    pub wall: f64,
    /// Collimation angle α (Eq. 1, with curvature when bent), degrees.
    pub alpha_deg: f64,
    /// Lattice and hole shape.
    pub lattice: Lattice,
    /// Outline of the plate.
    pub outline: Outline,
    /// Solid border: holes lie wholly inside the outline shrunk by this, mm.
    pub border: f64,
    /// Signed bend radius of the LC side, mm; `None` when flat.
    pub bend_radius: Option<f64>,
}

impl Collimator {
    /// Hole width a = w − g (across flats for hexagons), mm.
    pub fn hole_width(&self) -> f64 {
        self.pitch - self.wall
    }

    /// Signed curvature κ = 1/r, 1/mm; 0 when flat.
    pub fn curvature(&self) -> f64 {
        self.bend_radius.map_or(0.0, |r| 1.0 / r)
    }

    /// The hole shape of the lattice.
    pub fn hole_shape(&self) -> HoleShape {
        self.lattice.hole_shape()
    }
}

/// Default wavelengths of the diffraction check, mm (450, 550, 650 nm).
pub const DEFAULT_WAVELENGTHS: [f64; 3] = [450e-6, 550e-6, 650e-6];
/// Default emitter distances of the blur table, mm (3 cm and 13 cm, the paper's Fig. 6).
pub const DEFAULT_DISTANCES: [f64; 2] = [30.0, 130.0];

/// Optical evaluation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OpticsSettings {
    /// Wavelengths for the diffraction check, mm.
    pub wavelengths: Vec<f64>,
    /// Emitter distances for the blur table, mm.
    pub distances: Vec<f64>,
    /// Largest acceptable blur diameter b (Eq. 3), mm; drawn on the blur plot.
    pub resolution_target: Option<f64>,
    /// Complex refractive index of the walls for the wave model (default black resin).
    pub wall_index: WallIndex,
}

impl Default for OpticsSettings {
    /// 450, 550, 650 nm, 3 cm, 13 cm (as the CLI) and black-resin walls.
    fn default() -> Self {
        OpticsSettings {
            wavelengths: DEFAULT_WAVELENGTHS.to_vec(),
            distances: DEFAULT_DISTANCES.to_vec(),
            resolution_target: None,
            wall_index: WallIndex::BLACK_RESIN,
        }
    }
}

/// Meshing settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSettings {
    /// Largest distance between a curved outline and its polygon, mm.
    pub chord_tolerance: f64,
    /// Largest distance between a facet of a bent mesh and the true surface, mm
    /// (default min(1 µm, 1% of the wall)).
    pub bend_tolerance: f64,
}

/// Upper limit of the default bend tolerance, mm (the default is min(1 µm, 1% of the wall)).
pub const DEFAULT_BEND_TOLERANCE_MAX: f64 = 0.001;
/// Default chord tolerance, mm (10 µm).
pub const DEFAULT_CHORD_TOLERANCE: f64 = 0.01;
/// Upper limit of the default border, mm (the default is min(1 mm, smaller dimension / 10)).
pub const DEFAULT_BORDER_MAX: f64 = 1.0;

impl Default for MeshSettings {
    /// 10 µm chord tolerance, 1 µm bend tolerance.
    fn default() -> Self {
        MeshSettings {
            chord_tolerance: DEFAULT_CHORD_TOLERANCE,
            bend_tolerance: DEFAULT_BEND_TOLERANCE_MAX,
        }
    }
}

impl MeshSettings {
    /// The default settings for a wall of thickness `wall`: bend tolerance min(1 µm, 1 % of
    /// the wall).
    pub fn for_wall(wall: f64) -> Self {
        MeshSettings {
            chord_tolerance: DEFAULT_CHORD_TOLERANCE,
            bend_tolerance: DEFAULT_BEND_TOLERANCE_MAX.min(0.01 * wall),
        }
    }
}

/// The shortest length a design may give, mm (1 nm, a few atoms): every plate dimension,
/// the hole width w − g, tolerances and wavelengths must be at least this. Below it no process
/// makes a feature, and a mesh coordinate differing by less would collapse triangles.
pub const MIN_LENGTH: f64 = 1e-6;
/// The longest plate dimension, mm (10 m): height, pitch, wall, outline, border, tolerances
/// and the resolution target. Ten metres is past any build volume or wafer by a factor of 10.
pub const MAX_PLATE_LENGTH: f64 = 1e4;
/// The longest emitter distance, mm (10¹² mm = 10⁶ km).
pub const MAX_DISTANCE: f64 = 1e12;
/// The longest wavelength, mm (1 mm, the far infrared's end).
pub const MAX_WAVELENGTH: f64 = 1.0;
/// The largest |bend radius|, mm (10¹² mm). Larger radii are refused rather than treated as
/// flat: over a 10 m plate the sag W²/(8r) is then below 13 nm, so omitting `bend_radius`
/// gives the same part, and a refusal keeps the file honest about what it asks for.
pub const MAX_BEND_RADIUS: f64 = 1e12;

/// The smallest in-plane feature (hole w − g, wall, border; the height too when bent) as a
/// fraction of the outline's larger dimension (10⁻⁶). STL, GLB and 3MF readers hold
/// coordinates as f32, about 7 significant digits (a step of 1.2·10⁻⁷ of the coordinate): a
/// feature below this would span fewer than 8 steps at the plate's edge and weld or collapse
/// in the file, although the mesh in memory (f64) is valid.
pub const MIN_FEATURE_FRACTION: f64 = 1e-6;

/// Checks that a length `mm` (written `value`) lies in `[min, max]` millimetres.
pub fn check_length_range(
    field: &str,
    value: &str,
    mm: f64,
    min: f64,
    max: f64,
) -> Result<f64, InputError> {
    use crate::units::format_length;
    if mm.is_finite() && mm >= min && mm <= max {
        Ok(mm)
    } else if mm.is_finite() && mm < min {
        Err(InputError::new(
            field,
            value.trim(),
            format!(
                "must be at least {} (the range is {} to {})",
                format_length(min),
                format_length(min),
                format_length(max)
            ),
        ))
    } else {
        Err(InputError::new(
            field,
            value.trim(),
            format!(
                "must be at most {} (the range is {} to {})",
                format_length(max),
                format_length(min),
                format_length(max)
            ),
        ))
    }
}

/// The default border for an outline: min(1 mm, smaller dimension / 10).
pub fn default_border(outline: &Outline) -> f64 {
    DEFAULT_BORDER_MAX.min(outline.smaller_dimension() / 10.0)
}

/// The complex refractive index n + iκ of the wall material (κ ≥ 0 absorbs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallIndex {
    /// Real part n.
    pub n: f64,
    /// Extinction coefficient κ (intensity absorption 4πκ/λ).
    pub kappa: f64,
}

impl WallIndex {
    /// Black printing resin, 1.5 + 0.05i (sources in the module doc).
    pub const BLACK_RESIN: WallIndex = WallIndex {
        n: 1.5,
        kappa: 0.05,
    };

    /// A checked index: n finite and > 0, κ finite and ≥ 0. `field` names it in errors.
    pub fn new(field: &str, n: f64, kappa: f64) -> Result<Self, InputError> {
        let text = format!("{n}+{kappa}i");
        if !n.is_finite() || !kappa.is_finite() {
            return Err(InputError::new(
                field,
                text,
                "the index must be finite (n + iκ, e.g. 1.5+0.05i)",
            ));
        }
        if n <= 0.0 {
            return Err(InputError::new(field, text, "the real part n must be > 0"));
        }
        if kappa < 0.0 {
            return Err(InputError::new(
                field,
                text,
                "the extinction κ must be ≥ 0 (a negative κ would amplify)",
            ));
        }
        Ok(WallIndex { n, kappa })
    }

    /// Parses `n+κi` (also `n-κi`, `n+κj`, spaces allowed, or a bare real `n`).
    pub fn parse(field: &str, s: &str) -> Result<Self, InputError> {
        let t: String = s.chars().filter(|c| !c.is_whitespace()).collect();
        let bad = || {
            InputError::new(
                field,
                s.trim(),
                "expected a complex index n+κi, e.g. 1.5+0.05i",
            )
        };
        let num = |x: &str| -> Result<f64, InputError> { x.parse::<f64>().map_err(|_| bad()) };
        let (n, kappa) = if let Some(body) = t.strip_suffix('i').or_else(|| t.strip_suffix('j')) {
            // Split at the last sign that is not the first character and not an exponent's.
            let bytes = body.as_bytes();
            let split = (1..bytes.len())
                .rev()
                .find(|&i| {
                    (bytes[i] == b'+' || bytes[i] == b'-') && !matches!(bytes[i - 1], b'e' | b'E')
                })
                .ok_or_else(bad)?;
            let (re, im) = body.split_at(split);
            let im = match im {
                "+" => "1",
                "-" => "-1",
                x => x,
            };
            (num(re)?, num(im)?)
        } else {
            (num(&t)?, 0.0)
        };
        WallIndex::new(field, n, kappa).map_err(|e| InputError {
            value: s.trim().to_string(),
            ..e
        })
    }
}

impl std::fmt::Display for WallIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}+{}i", self.n, self.kappa)
    }
}

// ---------------------------------------------------------------------------------------
// Fabrication settings: the GDSII mask and the two-photon job
// ---------------------------------------------------------------------------------------

/// A GDSII layer and datatype.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct LayerSpec {
    /// Layer number (0..=255 in most tools; GDSII allows 0..=32767).
    pub layer: i16,
    /// Datatype.
    pub datatype: i16,
}

/// The layer map (documented in `docs/litho.md`; the design may override it in
/// `litho.layers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct LayerMap {
    /// Holes (the clear areas of a positive mask): 1/0.
    pub holes: LayerSpec,
    /// Walls, the outline less the holes (opposite tone): 2/0.
    pub walls: LayerSpec,
    /// The outline: 3/0.
    pub outline: LayerSpec,
    /// Alignment marks and the text label: 4/0.
    pub marks: LayerSpec,
}

impl Default for LayerMap {
    fn default() -> Self {
        let l = |layer| LayerSpec { layer, datatype: 0 };
        LayerMap {
            holes: l(1),
            walls: l(2),
            outline: l(3),
            marks: l(4),
        }
    }
}

/// Style of the alignment marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MarkStyle {
    /// A cross of arm width size/5 (the default).
    #[default]
    Cross,
    /// A filled square.
    Square,
    /// No marks (the label is still written).
    None,
}

/// The design's `litho` section, resolved: layer map and marks.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct LithoSettings {
    /// Layer map.
    pub layers: LayerMap,
    /// Mark style.
    pub marks: MarkStyle,
    /// Mark size, mm; `None`: min(border/2, 200 µm).
    pub mark_size: Option<f64>,
}

/// Galvo (fast, in-plane mirrors) or piezo (slow, precise) scanning inside a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ScanMode {
    /// `GalvoScanMode` (the default).
    #[default]
    Galvo,
    /// `PiezoScanMode`.
    Piezo,
}

/// The `process.two_photon` settings, resolved (µm, µm/s, seconds, percent).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TwoPhotonSettings {
    /// Side of the square write field used per block, µm (default 300).
    pub field_um: f64,
    /// Largest field the objective allows, µm (default 400: a 25× objective's field).
    pub objective_field_um: f64,
    /// Slice distance, µm (default 0.3).
    pub slice_um: f64,
    /// Hatch distance, µm (default 0.2).
    pub hatch_um: f64,
    /// Overlap of neighbouring blocks, µm (default 1).
    pub overlap_um: f64,
    /// `LaserPower`, percent of the laser's scaled power (default 50).
    pub laser_power: f64,
    /// `ScanSpeed`, µm/s (default 10 000).
    pub scan_speed_um_s: f64,
    /// `FindInterfaceAt`, µm (default 0.5: the interface is taken 0.5 µm into the substrate).
    pub find_interface_at_um: f64,
    /// Time per stage move (travel, settling, interface), s (default 2).
    pub stage_move_s: f64,
    /// Largest acceptable write time, s (default 24 h); the two-photon check fails beyond.
    pub max_write_time_s: f64,
    /// Scan mode.
    pub scan_mode: ScanMode,
}

impl Default for TwoPhotonSettings {
    fn default() -> Self {
        TwoPhotonSettings {
            field_um: 300.0,
            objective_field_um: 400.0,
            slice_um: 0.3,
            hatch_um: 0.2,
            overlap_um: 1.0,
            laser_power: 50.0,
            scan_speed_um_s: 10_000.0,
            find_interface_at_um: 0.5,
            stage_move_s: 2.0,
            max_write_time_s: 24.0 * 3600.0,
            scan_mode: ScanMode::Galvo,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hole_shape_follows_lattice() {
        assert_eq!(Lattice::Square.hole_shape(), HoleShape::Square);
        assert_eq!(Lattice::Hexagonal.hole_shape(), HoleShape::Hexagon);
    }

    #[test]
    fn outline_area_and_bend_width() {
        let c = Outline::Circle { diameter: 2.0 };
        assert!((c.area() - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(c.bend_width(), 2.0);
        let r = Outline::Rectangle {
            width: 3.0,
            depth: 2.0,
        };
        assert_eq!(r.area(), 6.0);
        assert_eq!(r.smaller_dimension(), 2.0);
    }

    #[test]
    fn input_error_is_one_line() {
        let e = InputError::new("collimator.wall", "2 mm", "must be less than the pitch");
        assert_eq!(
            e.to_string(),
            "collimator.wall = 2 mm: must be less than the pitch"
        );
    }
}
