//! The LC film as the model sees it: the resolved, validated film (`f64` millimetres, counts
//! as `usize`) and its defaults. The `lc` section of the design file, which resolves into
//! [`Lc`], is `design::file::LcFile`; its validation is
//! `design::resolve::resolve_lc`.
//!
//! An empty `"lc": {}` is the default film, whose numbers come from
//! `/work/shared/reference/lc-edge-apertures.md` (the paper's 32 apertures per edge, 27 fibres
//! per aperture, two samples per fibre, 300 µm film; a 216 mm sensing side so that
//! 27 × 250 µm fibres fill the 6.75 mm pitch exactly).
//!
//! The aperture model is **our reconstruction** (the sources give counts, not dimensions);
//! the neck width, chamber depth, bridge width and attenuation defaults are our choices,
//! documented in `docs/design-format.md`, and every one of them is a parameter.

/// Default side of the square sensing area, mm (216 mm = 32 × 27 × 250 µm).
pub const DEFAULT_SENSING_SIDE: f64 = 216.0;
/// Default film thickness, mm (the prototype's 300 µm Makrofol LISA film).
pub const DEFAULT_THICKNESS: f64 = 0.3;
/// Default apertures per edge (the paper's 128 apertures on four edges).
pub const DEFAULT_APERTURES_PER_EDGE: usize = 32;
/// Default neck (pinhole) width, mm. Our choice; not given by any source.
pub const DEFAULT_NECK_WIDTH: f64 = 0.25;
/// Default chamber depth (sensing boundary to outer film edge), mm. Our choice: 3 mm, a little
/// under half the default pitch (3.375 mm), so that each aperture's fan of sampled lines spans
/// ±atan(3.3125 / 3) = ±47.8° about the edge normal (outermost sample centres 3.3125 mm off
/// axis) and the four edges together cover every Radon angle θ ∈ [0°, 180°) with 2.8° of
/// overlap. A chamber as deep as the pitch (6.75 mm) gives ±26.1° fans and leaves ~40 % of
/// the angles unsampled (a limited-angle tomograph); see `crate::camera::radon_coverage`.
pub const DEFAULT_CHAMBER_DEPTH: f64 = 3.0;
/// Default bridge width (slit apex to outer film edge), mm. Our choice.
pub const DEFAULT_BRIDGE_WIDTH: f64 = 0.5;
/// Default fibres per aperture (the paper's 3456 fibres on 128 apertures).
pub const DEFAULT_FIBRES_PER_APERTURE: usize = 27;
/// Default fibre diameter, mm (27 × 250 µm = 6.75 mm = the default pitch).
pub const DEFAULT_FIBRE_DIAMETER: f64 = 0.25;
/// Default samples per fibre (the paper's "two values per fibre").
pub const DEFAULT_SAMPLES_PER_FIBRE: usize = 2;
/// Default attenuation coefficient μ, 1/mm (an e-folding length of 10 cm). Our choice.
pub const DEFAULT_ATTENUATION: f64 = 0.01;
/// Largest number of measurements (4 × apertures × fibres × samples) accepted.
pub const MAX_MEASUREMENTS: usize = 10_000_000;

/// One resolved layer of the LC stack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LcLayer {
    /// Name (unique in the stack; also the glTF node name).
    pub name: String,
    /// Dye or sensitive band, free text (may be empty).
    pub dye: String,
    /// Display colour, sRGB.
    pub colour: [u8; 3],
}

impl LcLayer {
    /// The colour as `#rrggbb`.
    pub fn colour_hex(&self) -> String {
        let [r, g, b] = self.colour;
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}

/// The resolved LC film (millimetres; μ in 1/mm). See the module docs and
/// `docs/design-format.md` for the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Lc {
    /// Side A of the square sensing area, mm.
    pub sensing_side: f64,
    /// Film thickness t (every layer), mm.
    pub thickness: f64,
    /// Apertures per edge N_a.
    pub apertures_per_edge: usize,
    /// Neck width w_p at the sensing-area boundary, mm.
    pub neck_width: f64,
    /// Chamber depth h from the sensing boundary to the outer film edge, mm.
    pub chamber_depth: f64,
    /// Bridge width b: how far each slit stops short of the outer edge, mm.
    pub bridge_width: f64,
    /// Fibres per aperture N_f.
    pub fibres_per_aperture: usize,
    /// Fibre diameter d_f, mm.
    pub fibre_diameter: f64,
    /// Samples per fibre s_f.
    pub samples_per_fibre: usize,
    /// Attenuation coefficient μ, 1/mm.
    pub attenuation_per_mm: f64,
    /// The layers of the stack, top (next to the collimator) first.
    pub layers: Vec<LcLayer>,
}

impl Default for Lc {
    /// The defaults listed in the module constants, one layer "green".
    fn default() -> Self {
        Lc {
            sensing_side: DEFAULT_SENSING_SIDE,
            thickness: DEFAULT_THICKNESS,
            apertures_per_edge: DEFAULT_APERTURES_PER_EDGE,
            neck_width: DEFAULT_NECK_WIDTH,
            chamber_depth: DEFAULT_CHAMBER_DEPTH,
            bridge_width: DEFAULT_BRIDGE_WIDTH,
            fibres_per_aperture: DEFAULT_FIBRES_PER_APERTURE,
            fibre_diameter: DEFAULT_FIBRE_DIAMETER,
            samples_per_fibre: DEFAULT_SAMPLES_PER_FIBRE,
            attenuation_per_mm: DEFAULT_ATTENUATION,
            layers: default_layers(),
        }
    }
}

/// The default stack: the prototype's single Makrofol LISA Green layer.
pub fn default_layers() -> Vec<LcLayer> {
    vec![LcLayer {
        name: "green".into(),
        dye: "Bayer Makrofol LISA Green".into(),
        colour: [0x3c, 0xb0, 0x43],
    }]
}

impl Lc {
    /// Aperture pitch p = A / N_a, mm; also the width of each chamber base.
    pub fn pitch(&self) -> f64 {
        self.sensing_side / self.apertures_per_edge as f64
    }

    /// Side of the whole film, A + 2h, mm.
    pub fn film_side(&self) -> f64 {
        self.sensing_side + 2.0 * self.chamber_depth
    }

    /// Apertures on the four edges.
    pub fn apertures(&self) -> usize {
        4 * self.apertures_per_edge
    }

    /// Fibres on the four edges.
    pub fn fibres(&self) -> usize {
        self.apertures() * self.fibres_per_aperture
    }

    /// Measurements (rows of T): fibres × samples.
    pub fn measurements(&self) -> usize {
        self.fibres() * self.samples_per_fibre
    }

    /// Closed slits cut through the film: N_a − 1 between the chambers of each edge plus one
    /// at each corner (= 4·N_a). This is the genus of the film solid.
    pub fn slits(&self) -> usize {
        4 * self.apertures_per_edge
    }

    /// Analytic area of the film face, mm²: (A + 2h)² − 2·N_a·(p − w_p)·(h − b) − 2·(h − b)²
    /// (square less 4(N_a − 1) triangular slits and four corner slits, each corner slit two
    /// half-slits plus the right triangle that joins them).
    pub fn film_area(&self) -> f64 {
        let s = self.film_side();
        let d = self.chamber_depth - self.bridge_width;
        s * s
            - 2.0 * self.apertures_per_edge as f64 * (self.pitch() - self.neck_width) * d
            - 2.0 * d * d
    }
}
