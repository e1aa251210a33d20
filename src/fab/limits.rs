//! The limits of a process, each with its provenance, and a design's overrides of them.
//!
//! # Design
//!
//! A [`Limits`] is plain data (mm or bare ratios); [`ProcessChoice::limits`] starts from the
//! preset's table and replaces every overridden value by one whose source is
//! [`Source::Design`], so reports can say which limits the design set.

use serde::Serialize;

use super::Preset;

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
