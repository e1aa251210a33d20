//! The file types: structs that mirror the design file's JSON exactly. Every quantity is a
//! unit string from [`super::text`], every struct has `deny_unknown_fields`, and they derive
//! `JsonSchema` so that `soller schema` describes precisely what is accepted. They also
//! serialise, which gives the resolved file (`design.json`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::text::{
    AngleText, AttenuationText, DensityText, EnergyText, LengthText, RatioText, SignedLengthText,
};

/// A design file (JSON). See `docs/design-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "soller design")]
pub struct DesignFile {
    /// Design name; also the output folder name. Letters, digits, '-', '_', '.'; not starting
    /// with '.', no "..", at most 100 characters.
    #[schemars(regex(pattern = r"^[A-Za-z0-9_-][A-Za-z0-9._-]{0,99}$"))]
    pub name: String,
    /// The collimator plate.
    pub collimator: CollimatorFile,
    /// Optical evaluation settings (default: 450, 550, 650 nm; 3 cm, 13 cm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optics: Option<OpticsFile>,
    /// Mesh settings (default chord tolerance 10 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshFile>,
    /// Fabrication process: a preset and optional overrides of its limits (default: none;
    /// reports then check every preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process: Option<ProcessFile>,
    /// The luminescent-concentrator film and its edge apertures (see `soller lc`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lc: Option<LcFile>,
    /// GDSII mask settings: layer map and alignment marks (see `docs/litho.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub litho: Option<super::litho::LithoFile>,
    /// A gamma, X-ray or neutron collimator: energy, septal material and camera (see
    /// `docs/radiation.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radiation: Option<RadiationFile>,
    /// Derived figures written by soller into resolved designs; ignored when read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derived: Option<serde_json::Map<String, serde_json::Value>>,
}

/// The collimator: any three of alpha/height/pitch/wall (all four if consistent within
/// 0.01°), the lattice, the outline, the border and an optional bend radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CollimatorFile {
    /// Collimation angle α (Eq. 1, with curvature when bent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<AngleText>,
    /// Plate height H.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<LengthText>,
    /// Hole pitch w (hole + wall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<LengthText>,
    /// Wall thickness g (< pitch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall: Option<LengthText>,
    /// Lattice and hole shape (default square).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<LatticeFile>,
    /// Plate outline, centred on the origin.
    pub outline: OutlineFile,
    /// Solid border inside the outline (default min(1 mm, smaller outline dimension / 10));
    /// must be less than half the smaller dimension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub border: Option<LengthText>,
    /// Signed bend radius of the LC side about the y axis: positive convex, negative concave;
    /// omitted for a flat plate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_radius: Option<SignedLengthText>,
}

/// Lattice names in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum LatticeFile {
    /// Square lattice of square holes.
    Square,
    /// Hexagonal lattice of hexagonal holes (honeycomb).
    Hexagonal,
}

/// The outline: exactly one of `rectangle` or `circle`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum OutlineFile {
    /// A rectangle: width along x (the bend direction), depth along y.
    Rectangle {
        /// Along x.
        width: LengthText,
        /// Along y.
        depth: LengthText,
    },
    /// A disc.
    Circle {
        /// Diameter.
        diameter: LengthText,
    },
}

/// Optics settings in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OpticsFile {
    /// Wavelengths for the diffraction check (default 450 nm, 550 nm, 650 nm); at least one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelengths: Option<Vec<LengthText>>,
    /// Emitter distances from the LC plane for the blur table (default 3 cm, 13 cm); each
    /// must exceed the height; at least one. (`radiation.distances` run from the
    /// collimator's source-side face instead.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distances: Option<Vec<LengthText>>,
    /// Largest acceptable blur diameter b = 2·tan(α/2)·d (Eq. 3); reports draw it on the
    /// blur plot and give the largest distance that meets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_target: Option<LengthText>,
    /// Complex refractive index of the walls, "n+κi", for the wave model (default
    /// "1.5+0.05i", black resin; see docs/wave.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_index: Option<String>,
}

/// Mesh settings in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeshFile {
    /// Largest distance between a curved outline and its polygon (default 10 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chord_tolerance: Option<LengthText>,
    /// Largest distance between a facet of a bent mesh and the true cylinder
    /// (default min(1 um, 1% of the wall)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_tolerance: Option<LengthText>,
}

/// The fabrication process of a design: a preset and optional overrides of its limits.
/// See `docs/fabrication.md` for every preset value and its source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProcessFile {
    /// The preset: fdm, sla, polyjet, two-photon, deep-xray or uv-mask.
    #[schemars(regex(pattern = r"^(fdm|sla|polyjet|two-photon|deep-xray|uv-mask)$"))]
    pub preset: String,
    /// Thinnest wall g the process makes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_wall: Option<LengthText>,
    /// Narrowest hole a the process makes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hole: Option<LengthText>,
    /// Largest wall aspect ratio H/g.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_aspect_wall: Option<RatioText>,
    /// Largest hole aspect ratio H/a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_aspect_hole: Option<RatioText>,
    /// Largest part width (one side of the build area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_width: Option<LengthText>,
    /// Largest part depth (the other side of the build area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_depth: Option<LengthText>,
    /// Tallest part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_height: Option<LengthText>,
    /// Write field beyond which the part is stitched (two-photon lithography).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub write_field: Option<LengthText>,
    /// The stitched two-photon job (`--format gwl`): field, slicing, hatching, laser, limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub two_photon: Option<super::litho::TwoPhotonFile>,
}

/// The `lc` section: the LC film and its edge apertures. Every key is optional.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LcFile {
    /// Side A of the square sensing area (default 216 mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing_side: Option<LengthText>,
    /// Film thickness t of every layer (default 300 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness: Option<LengthText>,
    /// Apertures per edge N_a, at least 1 (default 32); pitch p = sensing_side / N_a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub apertures_per_edge: Option<u32>,
    /// Neck (pinhole) width at the sensing boundary, less than the pitch (default 250 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neck_width: Option<LengthText>,
    /// Chamber depth h from the sensing boundary to the outer film edge (default 6.75 mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chamber_depth: Option<LengthText>,
    /// Bridge width: film left between each slit's apex and the outer edge, less than the
    /// chamber depth (default 500 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridge_width: Option<LengthText>,
    /// Fibres per aperture N_f, at least 1 (default 27).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub fibres_per_aperture: Option<u32>,
    /// Fibre diameter d_f; N_f × d_f must not exceed the pitch (default 250 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fibre_diameter: Option<LengthText>,
    /// Samples per fibre s_f, at least 1 (default 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub samples_per_fibre: Option<u32>,
    /// Attenuation coefficient μ of the film (default "0.01 /mm").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attenuation: Option<AttenuationText>,
    /// The layers of the stack, top (next to the collimator) first; at least one (default one
    /// layer "green", Makrofol LISA Green).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<Vec<LcLayerFile>>,
}

/// One layer of the LC stack in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LcLayerFile {
    /// Layer name, unique in the stack: letters, digits, '-', '_', '.', ' '; 1–64 characters.
    pub name: String,
    /// Dye or sensitive band, free text, e.g. "Makrofol LISA Red" or "600-700 nm".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dye: Option<String>,
    /// Display colour as "#rrggbb" (default "#808080").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^#[0-9A-Fa-f]{6}$"))]
    pub colour: Option<String>,
}

/// The `radiation` section: the collimator as a gamma camera's, an X-ray diffractometer's or
/// a neutron instrument's. Height = hole length L, wall = septa t, hole = d (across flats for
/// hexagonal holes). Give `energy` or `isotope`, not both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RadiationFile {
    /// "gamma" (default), "xray-soller" or "neutron".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^(gamma|xray-soller|neutron)$"))]
    pub kind: Option<String>,
    /// The photon energy, e.g. "140.5 keV" (1 keV to 800 keV, the Elam tables' range).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyText>,
    /// An isotope: Tc-99m, I-123, I-131, In-111, Lu-177, Ga-67 or F-18 (its highest
    /// principal line is the design energy; its yields give the sensitivity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub isotope: Option<String>,
    /// "lead" (default), "tungsten", "tungsten-printed", or {"elements": {"W": 0.9, ...}}
    /// with mass fractions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialFile>,
    /// The septal density (default: lead 11.35, tungsten 19.3, tungsten-printed 15.44 g/cm3
    /// = 80 % assumed; required for a mixture).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<DensityText>,
    /// The camera's intrinsic resolution R_i (FWHM).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intrinsic_resolution: Option<LengthText>,
    /// Gap c from the collimator's back face to the detector's imaging plane (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detector_gap: Option<String>,
    /// Source distances z from the collimator's **source-side face** (default ["10 cm"]);
    /// unlike `optics.distances`, which run from the LC plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distances: Option<Vec<String>>,
    /// Neutron kind: the blades' thermal absorption length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutron_absorption_length: Option<LengthText>,
    /// Neutron kind: a tabulated absorber instead, "Gd", "Cd" or "B-10" (Sears 1992).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^(Gd|Cd|B-10)$"))]
    pub neutron_absorber: Option<String>,
}

/// A septal material: a name, or element mass fractions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum MaterialFile {
    /// "lead", "tungsten" or "tungsten-printed".
    Named(String),
    /// Element symbols and mass fractions (normalised to sum 1).
    Mixture(MixtureFile),
}

/// A mixture of elements by mass fraction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MixtureFile {
    /// E.g. {"W": 0.9, "Ni": 0.06, "Fe": 0.04}.
    pub elements: std::collections::BTreeMap<String, f64>,
}
