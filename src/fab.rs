//! Fabrication processes: presets of the limits a process imposes on a collimator, the
//! checks of a design against them, and the constraints `soller solve --process` applies.
//!
//! # Design
//!
//! * A [`Preset`] is one of five processes (FDM, SLA, PolyJet, two-photon laser lithography,
//!   deep X-ray lithography). Each gives a minimum wall g, a minimum hole a, maximum aspect
//!   ratios H/g and H/a, a maximum part size (footprint and height) and, for two-photon
//!   lithography, the write field beyond which the part must be stitched. Every value has a
//!   [`Source`] saying where it comes from (a vendor's typical figure, the paper, the
//!   literature, or a soller default); `docs/fabrication.md` cites each one.
//! * A design may name a process in its optional `process` section and override any limit
//!   ([`ProcessChoice`]); [`ProcessChoice::limits`] merges the two.
//! * [`check`] runs every check of a design against every preset (the design's own process,
//!   with its overrides, replacing the preset of the same name) and says, per process,
//!   whether the design passes and which limit binds: the check with the smallest margin
//!   (value ÷ limit for a minimum, limit ÷ value for a maximum; below 1 fails). Ties go to
//!   the first check in the order wall, hole, H/g, H/a, footprint, height.
//! * Pure functions, no I/O; lengths in millimetres.

use serde::Serialize;

use crate::model::{Collimator, InputError, Lattice, Outline, TwoPhotonSettings};
use crate::units::{format_length, format_sig};

/// Relative tolerance of the comparisons (a wall of exactly the minimum passes).
pub const REL_TOL: f64 = 1e-9;

/// Relative distance below a limit that still counts as "at the limit", not a failure: the
/// precision of the inputs. A design given as α = 15.19° (four significant digits) carries a
/// relative uncertainty of 3·10⁻⁴ in the dimensions derived from it; the paper's prototype so
/// given comes out 38 nm (4.8·10⁻⁵) under PolyJet's 800 µm wall, which is the rounding of its
/// input, not a fabrication problem.
pub const AT_LIMIT_TOL: f64 = 1e-4;

/// The fabrication processes soller knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Fused deposition modelling (desktop filament printer).
    Fdm,
    /// Stereolithography (desktop resin printer).
    Sla,
    /// Material jetting, Stratasys J750 (the paper's printer).
    Polyjet,
    /// Two-photon laser lithography (direct laser writing).
    TwoPhoton,
    /// Deep X-ray lithography (LIGA), synchrotron exposure.
    DeepXray,
    /// UV mask lithography of a thick negative resist (SU-8), contact or proximity exposure.
    UvMask,
}

/// Every preset, in the order reports list them.
pub const PRESETS: [Preset; 6] = [
    Preset::Fdm,
    Preset::Sla,
    Preset::Polyjet,
    Preset::TwoPhoton,
    Preset::DeepXray,
    Preset::UvMask,
];

/// The preset names accepted in design files and on the command line.
pub const PRESET_NAMES: &str = "fdm, sla, polyjet, two-photon, deep-xray, uv-mask";

impl Preset {
    /// The name used in files and flags, e.g. `two-photon`.
    pub fn key(self) -> &'static str {
        match self {
            Preset::Fdm => "fdm",
            Preset::Sla => "sla",
            Preset::Polyjet => "polyjet",
            Preset::TwoPhoton => "two-photon",
            Preset::DeepXray => "deep-xray",
            Preset::UvMask => "uv-mask",
        }
    }

    /// A readable name, e.g. `PolyJet (Stratasys J750)`.
    pub fn title(self) -> &'static str {
        match self {
            Preset::Fdm => "FDM (desktop filament printer, 0.4 mm nozzle)",
            Preset::Sla => "SLA (desktop resin printer)",
            Preset::Polyjet => "PolyJet (Stratasys J750)",
            Preset::TwoPhoton => "Two-photon laser lithography",
            Preset::DeepXray => "Deep X-ray lithography (LIGA)",
            Preset::UvMask => "UV mask lithography (SU-8)",
        }
    }

    /// Parses a preset name (case-insensitive; `deep-x-ray`, `liga`, `2pp` and `j750` are
    /// accepted as aliases). `field` names the field or flag in the error.
    pub fn parse(field: &str, s: &str) -> Result<Preset, InputError> {
        let k = s.trim().to_ascii_lowercase().replace('_', "-");
        Ok(match k.as_str() {
            "fdm" => Preset::Fdm,
            "sla" => Preset::Sla,
            "polyjet" | "j750" => Preset::Polyjet,
            "two-photon" | "2pp" => Preset::TwoPhoton,
            "deep-xray" | "deep-x-ray" | "liga" => Preset::DeepXray,
            "uv-mask" | "uv" | "su-8" | "su8" => Preset::UvMask,
            _ => {
                return Err(InputError::new(
                    field,
                    format!("\"{}\"", s.trim()),
                    format!("must be one of {PRESET_NAMES}"),
                ));
            }
        })
    }

    /// The preset's limits, each with its source.
    pub fn limits(self) -> Limits {
        use Source::*;
        let l = |value: f64, source: Source, note: &'static str| Limit {
            value,
            source,
            note: note.to_string(),
        };
        match self {
            Preset::Fdm => Limits {
                min_wall: l(0.8, Vendor, "two extrusion widths of a 0.4 mm nozzle"),
                min_hole: l(2.0, Vendor, "typical service-bureau minimum hole"),
                max_aspect_wall: l(10.0, Assumption, "no vendor figure; thin tall walls wobble"),
                max_aspect_hole: l(10.0, Assumption, "no vendor figure"),
                max_width: l(250.0, Vendor, "Prusa MK4 build plate"),
                max_depth: l(210.0, Vendor, "Prusa MK4 build plate"),
                max_height: l(220.0, Vendor, "Prusa MK4 build height"),
                write_field: None,
                mask: None,
            },
            Preset::Sla => Limits {
                min_wall: l(0.4, Vendor, "supported wall (0.6 mm unsupported)"),
                min_hole: l(0.5, Vendor, "typical minimum hole"),
                max_aspect_wall: l(10.0, Assumption, "no vendor figure"),
                max_aspect_hole: l(10.0, Assumption, "no vendor figure; resin must drain"),
                max_width: l(145.0, Vendor, "Formlabs Form 3 build volume"),
                max_depth: l(145.0, Vendor, "Formlabs Form 3 build volume"),
                max_height: l(185.0, Vendor, "Formlabs Form 3 build volume"),
                write_field: None,
                mask: None,
            },
            Preset::Polyjet => Limits {
                min_wall: l(
                    0.8,
                    Paper,
                    "the paper's practical limit on its J750 (vendor minimum 0.6 mm)",
                ),
                min_hole: l(
                    0.8,
                    Paper,
                    "the paper printed 0.8 mm holes; vendor minimum 0.5 mm",
                ),
                max_aspect_wall: l(
                    10.0,
                    Assumption,
                    "no vendor figure; the paper's prototype has H/g = 7.5",
                ),
                max_aspect_hole: l(
                    10.0,
                    Assumption,
                    "no vendor figure; support must be cleaned out of the holes (prototype: 7.5)",
                ),
                max_width: l(490.0, Vendor, "J750 tray"),
                max_depth: l(390.0, Vendor, "J750 tray"),
                max_height: l(200.0, Vendor, "J750 tray"),
                write_field: None,
                mask: None,
            },
            Preset::TwoPhoton => Limits {
                min_wall: l(0.0005, Literature, "sub-µm critical dimensions are routine"),
                min_hole: l(0.0005, Literature, "sub-µm critical dimensions are routine"),
                max_aspect_wall: l(
                    10.0,
                    Literature,
                    "free-standing polymer walls collapse on development beyond ~10",
                ),
                max_aspect_hole: l(10.0, Literature, "developer must clear the holes"),
                max_width: l(100.0, Vendor, "stage travel / substrate with stitching"),
                max_depth: l(100.0, Vendor, "stage travel / substrate with stitching"),
                max_height: l(8.0, Vendor, "maximum structure height"),
                write_field: Some(l(
                    0.2,
                    Literature,
                    "galvo write field of a high-NA objective (~200 µm); larger parts are stitched",
                )),
                mask: None,
            },
            Preset::DeepXray => Limits {
                min_wall: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                min_hole: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                max_aspect_wall: l(100.0, Literature, "aspect ratios of order 50–100"),
                max_aspect_hole: l(100.0, Literature, "aspect ratios of order 50–100"),
                max_width: l(100.0, Literature, "4-inch substrate"),
                max_depth: l(100.0, Literature, "4-inch substrate"),
                max_height: l(3.0, Literature, "resist thickness up to a few mm"),
                write_field: None,
                mask: Some(MaskLimits {
                    min_feature: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                    min_space: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                    field: l(
                        60.0,
                        Assumption,
                        "X-ray mask membrane window; soller default (ask the beamline)",
                    ),
                    max_aspect: l(100.0, Literature, "aspect ratios of order 50–100"),
                }),
            },
            Preset::UvMask => Limits {
                min_wall: l(
                    0.002,
                    Vendor,
                    "SU-8 contact exposure, thick resist: ~2 µm lines",
                ),
                min_hole: l(
                    0.002,
                    Vendor,
                    "SU-8 contact exposure, thick resist: ~2 µm trenches",
                ),
                max_aspect_wall: l(
                    15.0,
                    Literature,
                    "SU-8 walls beyond ~10–20:1 bend or collapse on development",
                ),
                max_aspect_hole: l(15.0, Literature, "developer must clear narrow trenches"),
                max_width: l(100.0, Vendor, "4-inch wafer"),
                max_depth: l(100.0, Vendor, "4-inch wafer"),
                max_height: l(1.0, Vendor, "SU-8 layers up to ~1 mm in several coats"),
                write_field: None,
                mask: Some(MaskLimits {
                    min_feature: l(0.002, Vendor, "chrome-on-glass mask, contact exposure"),
                    min_space: l(0.002, Vendor, "chrome-on-glass mask, contact exposure"),
                    field: l(100.0, Vendor, "5-inch mask plate for a 4-inch wafer"),
                    max_aspect: l(15.0, Literature, "SU-8 high-aspect-ratio lithography"),
                }),
            },
        }
    }
}

/// Where a limit comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// A typical figure from a vendor's or service bureau's design guide.
    Vendor,
    /// Koppelhuber & Bimber 2017.
    Paper,
    /// Published work on the process.
    Literature,
    /// No published figure: soller's conservative default (override it).
    Assumption,
    /// Set in the design's `process` section.
    Design,
}

impl Source {
    /// A short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Source::Vendor => "vendor (typical)",
            Source::Paper => "paper",
            Source::Literature => "literature",
            Source::Assumption => "soller default",
            Source::Design => "design override",
        }
    }
}

/// One limit with its provenance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limit {
    /// The value: mm for lengths, a bare number for ratios.
    pub value: f64,
    /// Where it comes from (see `docs/fabrication.md`).
    pub source: Source,
    /// One phrase on what the figure is.
    pub note: String,
}

/// The limits of a process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limits {
    /// Thinnest wall g, mm.
    pub min_wall: Limit,
    /// Narrowest hole a, mm.
    pub min_hole: Limit,
    /// Largest H/g.
    pub max_aspect_wall: Limit,
    /// Largest H/a.
    pub max_aspect_hole: Limit,
    /// Largest part extent along one side of the build area, mm.
    pub max_width: Limit,
    /// Largest part extent along the other side, mm.
    pub max_depth: Limit,
    /// Tallest part, mm.
    pub max_height: Limit,
    /// Write field beyond which the part is stitched, mm (two-photon lithography).
    pub write_field: Option<Limit>,
    /// Mask-process limits (deep X-ray and UV mask lithography).
    pub mask: Option<MaskLimits>,
}

/// The limits a mask process puts on the layout (the GDSII `collimator.gds`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaskLimits {
    /// Smallest drawn feature (the hole a, the shapes of the holes layer), mm.
    pub min_feature: Limit,
    /// Smallest space between features (the wall g), mm.
    pub min_space: Limit,
    /// Side of the usable mask field, mm.
    pub field: Limit,
    /// Largest resist aspect ratio H / min(a, g).
    pub max_aspect: Limit,
}

/// Overrides of a preset's limits, as given in a design's `process` section (mm, ratios).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Thinnest wall, mm.
    pub min_wall: Option<f64>,
    /// Narrowest hole, mm.
    pub min_hole: Option<f64>,
    /// Largest H/g.
    pub max_aspect_wall: Option<f64>,
    /// Largest H/a.
    pub max_aspect_hole: Option<f64>,
    /// Largest part width, mm.
    pub max_width: Option<f64>,
    /// Largest part depth, mm.
    pub max_depth: Option<f64>,
    /// Tallest part, mm.
    pub max_height: Option<f64>,
    /// Write field, mm.
    pub write_field: Option<f64>,
}

/// A design's choice of process: a preset and its overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessChoice {
    /// The preset.
    pub preset: Preset,
    /// Limits replaced by the design.
    pub overrides: Overrides,
}

impl ProcessChoice {
    /// A preset without overrides.
    pub fn preset(preset: Preset) -> Self {
        ProcessChoice {
            preset,
            overrides: Overrides::default(),
        }
    }

    /// The preset's limits with the overrides applied (source [`Source::Design`]).
    pub fn limits(&self) -> Limits {
        let mut l = self.preset.limits();
        let o = &self.overrides;
        let set = |lim: &mut Limit, v: Option<f64>| {
            if let Some(v) = v {
                *lim = Limit {
                    value: v,
                    source: Source::Design,
                    note: "set in the design's process section".into(),
                };
            }
        };
        set(&mut l.min_wall, o.min_wall);
        set(&mut l.min_hole, o.min_hole);
        set(&mut l.max_aspect_wall, o.max_aspect_wall);
        set(&mut l.max_aspect_hole, o.max_aspect_hole);
        set(&mut l.max_width, o.max_width);
        set(&mut l.max_depth, o.max_depth);
        set(&mut l.max_height, o.max_height);
        if let Some(v) = o.write_field {
            l.write_field = Some(Limit {
                value: v,
                source: Source::Design,
                note: "set in the design's process section".into(),
            });
        }
        l
    }
}

/// One check of a design against one limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// `wall`, `hole`, `aspect_wall`, `aspect_hole`, `footprint` or `height`.
    pub id: &'static str,
    /// The design field the check is about, e.g. `collimator.wall`.
    pub field: &'static str,
    /// What is compared, e.g. `wall g ≥ minimum wall`.
    pub what: String,
    /// The design's value (mm, or a bare ratio).
    pub value: f64,
    /// The limit (mm, or a bare ratio).
    pub limit: f64,
    /// `mm` or `1`.
    pub unit: &'static str,
    /// Value ÷ limit for a minimum, limit ÷ value for a maximum: ≥ 1 passes.
    pub margin: f64,
    /// True when the design meets the limit.
    pub pass: bool,
    /// Where the limit comes from.
    pub source: Source,
    /// One line, e.g. `wall g = 1 µm is below the minimum wall 800 µm`.
    pub message: String,
}

/// A design checked against one process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProcessCheck {
    /// Preset key, e.g. `polyjet`.
    pub process: &'static str,
    /// Readable name.
    pub title: &'static str,
    /// True when this is the design's own process (with its overrides).
    pub selected: bool,
    /// True when every check passes.
    pub pass: bool,
    /// Id of the binding check (smallest margin).
    pub binding: &'static str,
    /// Field of the binding check.
    pub binding_field: &'static str,
    /// One sentence: passes or fails, and which limit binds.
    pub summary: String,
    /// Every check, in order.
    pub checks: Vec<Check>,
    /// Remarks (stitching, bending after printing).
    pub notes: Vec<String>,
    /// The limits used.
    pub limits: Limits,
}

/// The fabrication checks of a design against every process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FabReport {
    /// The design's process key, when it names one.
    pub selected: Option<&'static str>,
    /// One entry per preset, in [`PRESETS`] order.
    pub processes: Vec<ProcessCheck>,
    /// Keys of the processes that can make the design.
    pub feasible: Vec<&'static str>,
    /// Wave-optics warnings ([`FabReport::with_wave`]): one per wavelength at which the design
    /// is not geometric, naming the wave acceptance against α and the transmission at normal
    /// incidence; absent when Eq. 1–6 hold.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub wave_warnings: Vec<String>,
}

impl FabReport {
    /// The report with the wave-optics warnings of the design's optics (the same sentences
    /// as `optics`, prefixed so that a fab reads them before a run).
    pub fn with_wave(mut self, optics: &crate::optics::OpticsReport) -> Self {
        self.wave_warnings = optics
            .wave_warnings
            .iter()
            .map(|w| {
                format!("before fabricating: the part will not collimate as Eq. 1–6 predict: {w}")
            })
            .collect();
        self
    }

    /// The entry for a preset.
    pub fn get(&self, preset: Preset) -> Option<&ProcessCheck> {
        self.processes.iter().find(|p| p.process == preset.key())
    }
}

/// The dimensions a process check looks at (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dimensions {
    /// H.
    pub height: f64,
    /// w.
    pub pitch: f64,
    /// g.
    pub wall: f64,
    /// The outline, when known.
    pub outline: Option<Outline>,
    /// Signed bend radius, when bent.
    pub bend_radius: Option<f64>,
}

impl Dimensions {
    /// The dimensions of a collimator.
    pub fn of(c: &Collimator) -> Self {
        Dimensions {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            outline: Some(c.outline),
            bend_radius: c.bend_radius,
        }
    }
}

fn min_check(id: &'static str, field: &'static str, name: &str, value: f64, lim: &Limit) -> Check {
    let margin = value / lim.value;
    let pass = margin >= 1.0 - AT_LIMIT_TOL;
    let message = if pass && margin < 1.0 - REL_TOL {
        format!(
            "{name} = {} is at the minimum {} (within {} %, the precision of the inputs)",
            format_length(value),
            format_length(lim.value),
            AT_LIMIT_TOL * 100.0
        )
    } else if pass {
        format!(
            "{name} = {} meets the minimum {} (margin ×{})",
            format_length(value),
            format_length(lim.value),
            format_sig(margin, 3)
        )
    } else {
        format!(
            "{name} = {} is below the minimum {} ({})",
            format_length(value),
            format_length(lim.value),
            lim.source.label()
        )
    };
    Check {
        id,
        field,
        what: format!("{name} ≥ minimum"),
        value,
        limit: lim.value,
        unit: "mm",
        margin,
        pass,
        source: lim.source,
        message,
    }
}

fn max_check(
    id: &'static str,
    field: &'static str,
    name: &str,
    value: f64,
    lim: &Limit,
    unit: &'static str,
) -> Check {
    let margin = lim.value / value;
    let pass = margin >= 1.0 - REL_TOL;
    let show = |v: f64| {
        if unit == "mm" {
            format_length(v)
        } else {
            format_sig(v, 4)
        }
    };
    let message = if pass {
        format!(
            "{name} = {} is within the maximum {} (margin ×{})",
            show(value),
            show(lim.value),
            format_sig(margin, 3)
        )
    } else {
        format!(
            "{name} = {} exceeds the maximum {} ({})",
            show(value),
            show(lim.value),
            lim.source.label()
        )
    };
    Check {
        id,
        field,
        what: format!("{name} ≤ maximum"),
        value,
        limit: lim.value,
        unit,
        margin,
        pass,
        source: lim.source,
        message,
    }
}

/// Checks dimensions against one process's limits.
pub fn check_dimensions(preset: Preset, limits: &Limits, dims: &Dimensions) -> ProcessCheck {
    check_dimensions_with(preset, limits, dims, Vec::new())
}

/// [`check_dimensions`] plus `extra` checks (the two-photon write time and wall collapse),
/// which take part in the pass verdict and the choice of the binding limit.
pub fn check_dimensions_with(
    preset: Preset,
    limits: &Limits,
    dims: &Dimensions,
    extra: Vec<Check>,
) -> ProcessCheck {
    let a = dims.pitch - dims.wall;
    let h = dims.height;
    let mut checks = vec![
        min_check(
            "wall",
            "collimator.wall",
            "wall g",
            dims.wall,
            &limits.min_wall,
        ),
        min_check(
            "hole",
            "collimator.pitch",
            "hole a = w − g",
            a,
            &limits.min_hole,
        ),
        max_check(
            "aspect_wall",
            "collimator.height",
            "wall aspect ratio H/g",
            h / dims.wall,
            &limits.max_aspect_wall,
            "1",
        ),
        max_check(
            "aspect_hole",
            "collimator.height",
            "hole aspect ratio H/a",
            h / a,
            &limits.max_aspect_hole,
            "1",
        ),
    ];
    let mut notes = Vec::new();
    if let Some(outline) = dims.outline {
        let (w, d) = match outline {
            Outline::Rectangle { width, depth } => (width, depth),
            Outline::Circle { diameter } => (diameter, diameter),
        };
        // The part may be turned by 90° on the build area: use the better orientation.
        let (bx, by) = (limits.max_width.value, limits.max_depth.value);
        let m1 = (bx / w).min(by / d);
        let m2 = (bx / d).min(by / w);
        let (lim, val) = if m1 >= m2 {
            if bx / w <= by / d { (bx, w) } else { (by, d) }
        } else if bx / d <= by / w {
            (bx, d)
        } else {
            (by, w)
        };
        let src = if limits.max_width.source == Source::Design
            || limits.max_depth.source == Source::Design
        {
            Source::Design
        } else {
            limits.max_width.source
        };
        let mut c = max_check(
            "footprint",
            "collimator.outline",
            "part footprint (its tighter side)",
            val,
            &Limit {
                value: lim,
                source: src,
                note: String::new(),
            },
            "mm",
        );
        c.what = format!(
            "footprint {} × {} fits {} × {}",
            format_length(w),
            format_length(d),
            format_length(bx),
            format_length(by)
        );
        checks.push(c);
        if let Some(field) = &limits.write_field {
            let n = (w / field.value).ceil() * (d / field.value).ceil();
            if n > 1.0 {
                notes.push(format!(
                    "the part ({} × {}) exceeds the {} write field: about {} stitched fields, each seam a possible wall defect",
                    format_length(w),
                    format_length(d),
                    format_length(field.value),
                    format_sig(n, 3)
                ));
            }
        }
    }
    checks.push(max_check(
        "height",
        "collimator.height",
        "plate height H",
        h,
        &limits.max_height,
        "mm",
    ));
    if let Some(m) = &limits.mask {
        checks.extend(mask_checks(m, dims));
    }
    checks.extend(extra);
    if let Some(r) = dims.bend_radius {
        notes.push(format!(
            "bent design (r = {}): the checks apply to the flat plate; bending after fabrication strains the walls",
            format_length(r)
        ));
    }
    // Binding: the smallest margin; ties go to the earlier check.
    let mut bi = 0;
    for (i, c) in checks.iter().enumerate() {
        if c.margin < checks[bi].margin {
            bi = i;
        }
    }
    let pass = checks.iter().all(|c| c.pass);
    let b = &checks[bi];
    let summary = if pass {
        format!(
            "passes {}; the binding limit is {} ({})",
            preset.title(),
            b.what,
            b.message
        )
    } else {
        let failed: Vec<&str> = checks.iter().filter(|c| !c.pass).map(|c| c.id).collect();
        let others: Vec<&str> = failed.into_iter().filter(|id| *id != b.id).collect();
        let also = if others.is_empty() {
            String::new()
        } else {
            format!(" (also failing: {})", others.join(", "))
        };
        format!(
            "fails {} on {}: {}{also}",
            preset.title(),
            b.field,
            b.message
        )
    };
    ProcessCheck {
        process: preset.key(),
        title: preset.title(),
        selected: false,
        pass,
        binding: b.id,
        binding_field: b.field,
        summary,
        notes,
        limits: limits.clone(),
        checks,
    }
}

/// The mask checks (deep X-ray, UV mask): smallest feature (the hole a, drawn on the holes
/// layer), smallest space (the wall g), the part's larger side against the mask field, and
/// the resist aspect ratio H / min(a, g).
pub fn mask_checks(m: &MaskLimits, dims: &Dimensions) -> Vec<Check> {
    let a = dims.pitch - dims.wall;
    let g = dims.wall;
    let mut v = vec![
        min_check(
            "mask_feature",
            "collimator.pitch",
            "mask feature (hole a)",
            a,
            &m.min_feature,
        ),
        min_check(
            "mask_space",
            "collimator.wall",
            "mask space (wall g)",
            g,
            &m.min_space,
        ),
    ];
    if let Some(o) = dims.outline {
        let side = match o {
            Outline::Rectangle { width, depth } => width.max(depth),
            Outline::Circle { diameter } => diameter,
        };
        v.push(max_check(
            "mask_field",
            "collimator.outline",
            "part extent on the mask (larger side)",
            side,
            &m.field,
            "mm",
        ));
    }
    v.push(max_check(
        "mask_aspect",
        "collimator.height",
        "resist aspect ratio H/min(a, g)",
        dims.height / a.min(g),
        &m.max_aspect,
        "1",
    ));
    v
}

/// Largest slenderness of a lattice wall before it collapses on development, for two-photon
/// resists (IP-Dip, IP-S): free-standing polymer walls beyond about 10:1 are pulled over by
/// capillary forces when the developer dries (the figure the two-photon preset's H/g limit
/// uses; critical-point drying allows more — override `process.max_aspect_wall`).
pub const COLLAPSE_SLENDERNESS: f64 = 10.0;

/// The two-photon checks that need the whole collimator: the estimated write time (closed
/// form, [`estimate`]) against `process.two_photon.max_write_time`, and wall
/// collapse. A lattice wall is held at its base and at the junctions one hole width a apart,
/// so its bending under capillary load is governed by the shorter of its spans: slenderness
/// min(H, a)/g must stay within the free-standing limit (the preset's H/g limit, default
/// [`COLLAPSE_SLENDERNESS`]).
pub fn two_photon_checks(
    c: &crate::model::Collimator,
    s: &TwoPhotonSettings,
    limits: &Limits,
) -> (Vec<Check>, Estimate) {
    let est = estimate(c, s);
    let hours = |v: f64| v / 3600.0;
    let mut t = max_check(
        "write_time",
        "process.two_photon.max_write_time",
        "estimated write time",
        hours(est.write_time_s),
        &Limit {
            value: hours(s.max_write_time_s),
            source: Source::Assumption,
            note: "soller default 24 h; set process.two_photon.max_write_time".into(),
        },
        "h",
    );
    t.message = format!(
        "estimated write time {} h ({} blocks, {} m of written path at {} mm/s) {} the maximum {} h",
        format_sig(hours(est.write_time_s), 3),
        est.blocks,
        format_sig(est.path_length_um * 1e-6, 3),
        format_sig(s.scan_speed_um_s * 1e-3, 3),
        if t.pass { "is within" } else { "exceeds" },
        format_sig(hours(s.max_write_time_s), 3)
    );
    let a = c.hole_width();
    let mut k = max_check(
        "collapse",
        "collimator.wall",
        "wall slenderness min(H, a)/g",
        c.height.min(a) / c.wall,
        &Limit {
            value: limits.max_aspect_wall.value,
            source: limits.max_aspect_wall.source,
            note: "free-standing wall limit (IP-Dip/IP-S, capillary collapse on drying)".into(),
        },
        "1",
    );
    k.what = "wall slenderness min(H, a)/g ≤ free-standing limit (collapse)".into();
    (vec![t, k], est)
}

/// Checks a design against every preset; the design's own process (with its overrides)
/// replaces the preset of the same name and is marked `selected`.
pub fn check(
    collimator: &Collimator,
    process: Option<&ProcessChoice>,
    two_photon: &TwoPhotonSettings,
) -> FabReport {
    let dims = Dimensions::of(collimator);
    let mut processes = Vec::new();
    for p in PRESETS {
        let (limits, selected) = match process {
            Some(choice) if choice.preset == p => (choice.limits(), true),
            _ => (p.limits(), false),
        };
        let extra = if p == Preset::TwoPhoton {
            two_photon_checks(collimator, two_photon, &limits).0
        } else {
            Vec::new()
        };
        let mut c = check_dimensions_with(p, &limits, &dims, extra);
        c.selected = selected;
        processes.push(c);
    }
    let feasible = processes
        .iter()
        .filter(|p| p.pass)
        .map(|p| p.process)
        .collect();
    FabReport {
        selected: process.map(|c| c.preset.key()),
        processes,
        feasible,
        wave_warnings: Vec::new(),
    }
}

/// A closed-form write-time estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Written path, µm.
    pub path_length_um: f64,
    /// Blocks (stage moves).
    pub blocks: f64,
    /// Write time, s.
    pub write_time_s: f64,
}

/// Micrometres per millimetre.
const UM: f64 = 1000.0;

/// Closed-form write-time estimate for designs too large to plan (the fabrication check):
/// hatch = solid area / hatch distance per slice, contours = hole and outline perimeters per
/// slice, N + 1 slices, plus one stage move per block (outline area / block area, rounded up).
/// The hole count is the area inside the border over the cell area.
pub fn estimate(c: &Collimator, s: &TwoPhotonSettings) -> Estimate {
    let (pitch, a) = (c.pitch, c.hole_width());
    let (cell_area, hole_area, hole_perimeter) = match c.lattice {
        Lattice::Square => (pitch * pitch, a * a, 4.0 * a),
        Lattice::Hexagonal => (
            3f64.sqrt() / 2.0 * pitch * pitch,
            3f64.sqrt() / 2.0 * a * a,
            2.0 * 3f64.sqrt() * a,
        ),
    };
    let b = c.border;
    let (area, perimeter, inner) = match c.outline {
        Outline::Rectangle { width, depth } => (
            width * depth,
            2.0 * (width + depth),
            (width - 2.0 * b).max(0.0) * (depth - 2.0 * b).max(0.0),
        ),
        Outline::Circle { diameter } => {
            let r = diameter / 2.0;
            let pi = std::f64::consts::PI;
            (pi * r * r, 2.0 * pi * r, pi * (r - b).max(0.0).powi(2))
        }
    };
    let holes = inner / cell_area;
    let solid_um2 = (area - holes * hole_area).max(0.0) * UM * UM;
    let n = ((c.height * UM / s.slice_um) - 1e-9).ceil().max(1.0) + 1.0;
    let per_slice = solid_um2 / s.hatch_um + (holes * hole_perimeter + perimeter) * UM;
    let path = per_slice * n;
    let block = (s.field_um - s.overlap_um).max(1e-9);
    let blocks = (area * UM * UM / (block * block)).ceil().max(1.0);
    Estimate {
        path_length_um: path,
        blocks,
        write_time_s: path / s.scan_speed_um_s + blocks * s.stage_move_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims(h: f64, w: f64, g: f64) -> Dimensions {
        Dimensions {
            height: h,
            pitch: w,
            wall: g,
            outline: Some(Outline::Rectangle {
                width: 60.0,
                depth: 60.0,
            }),
            bend_radius: None,
        }
    }

    #[test]
    fn binding_is_smallest_margin() {
        let p = Preset::Polyjet;
        // Prototype: g = a = 0.8 = minimum (margin 1), H/g = 7.5 vs 10 (margin 1.33).
        let c = check_dimensions(p, &p.limits(), &dims(6.0, 1.6, 0.8));
        assert!(c.pass, "{c:?}");
        assert_eq!(c.binding, "wall");
        // A 9 mm plate: H/g = 11.25 > 10 fails on the aspect ratio, wall still fine.
        let c = check_dimensions(p, &p.limits(), &dims(9.0, 1.6, 0.8));
        assert!(!c.pass);
        assert_eq!(c.binding, "aspect_wall");
        assert_eq!(c.binding_field, "collimator.height");
    }

    #[test]
    fn footprint_may_turn() {
        let p = Preset::Polyjet; // 490 × 390
        let mut d = dims(6.0, 1.6, 0.8);
        d.outline = Some(Outline::Rectangle {
            width: 300.0,
            depth: 450.0,
        });
        let c = check_dimensions(p, &p.limits(), &d);
        let f = c.checks.iter().find(|c| c.id == "footprint").unwrap();
        assert!(f.pass, "{f:?}");
        d.outline = Some(Outline::Rectangle {
            width: 400.0,
            depth: 400.0,
        });
        let c = check_dimensions(p, &p.limits(), &d);
        assert!(!c.pass);
        assert_eq!(c.binding, "footprint");
    }
}
