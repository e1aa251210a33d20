//! Design exploration: the closed-form figures of a collimator over a grid of one to three
//! varied dimensions, the fabrication verdict of every point, and the Pareto front of light
//! gathering against blur.
//!
//! # Design
//!
//! A pure layer (units, model, optics, solve, fab, geometry): it takes the design's
//! [`Collimator`], its optics settings and process, and a list of [`Range`]s, and returns an
//! [`Exploration`] whose rows serialise to the `--json` `rows[]` and to the CSV
//! ([`write_csv`], which takes `impl Write`). It writes no file; `soller explore` stages them.
//!
//! * Every row recomputes α by **Eq. 1** from its own H, a = w − g and κ = 1/r, whatever was
//!   varied. When α itself is varied, one dimension is *solved* (the one the design leaves
//!   out, or `--solve`): H by [`solve::height_for_alpha`], the wall g = w − a or the pitch
//!   w = a + g from [`solve::hole_for_alpha`]. A solved dimension cannot also be varied.
//!   The same holds when α is not varied but the design gives α and solves a dimension: that
//!   dimension is re-solved at every point from the design's α.
//! * L = NA²·f (Eq. 4–5), b = 2·tan(α/2)·d (Eq. 3), FOV = α + |W·κ| (Eq. 2), exactly the
//!   functions `soller optics --json` uses.
//! * The hole count comes from [`Layout::place`], the same row-wise placement `soller build`
//!   meshes, with no meshing. It depends on the pitch and wall only (outline, border, lattice
//!   and chord tolerance are fixed), so it is computed once per distinct (w, g) pair, the
//!   pairs in parallel (rayon): a grid over height and pitch places one layout per pitch.
//! * Fabrication: [`fab::check_dimensions`] for the design's process (with its overrides), or
//!   for every preset when the design names none; a point *passes* when it passes the
//!   design's process, or at least one preset. A point is **Pareto-optimal** when it passes,
//!   has at least one hole, and no other such point has L ≥ and b ≤ (at the first distance)
//!   with one of them strict ([`pareto_front`], O(n log n)).
//! * Grid points where Eq. 1 or the geometry is undefined (g ≥ w, a bend tighter than the
//!   hole allows, a distance not above the plate) are not rows: they are listed in
//!   [`Exploration::skipped`] with the reason, so no NaN reaches an output.
//! * The `wave` column ([`WaveCell`]) gives, at the row's wavelength, the Fresnel number
//!   a²/(λH), the diffraction half-angle and the regime of [`crate::wave`] for every row, and
//!   T(0) and the acceptance FWHM: simulated (`source: simulation`) once per distinct
//!   (a, H, λ) where N_F < [`wave::NF_SIMULATE`] and the grid is at most [`WAVE_GRID_WORK`]
//!   point-steps per propagation, within a total of [`WAVE_BUDGET`] simulations per
//!   exploration (in row order, so the output is deterministic); otherwise the geometric
//!   values (T(0) = 1, FWHM 2·atan(a/(2H))), labelled `geometric` where N_F ≥
//!   [`wave::NF_SIMULATE`] (geometry holds there) and `not-simulated` where it does not (the
//!   regime then says how far from geometric the point is; `soller wave` gives the curve).
//!   Geometric designs such as the prototype run no simulation at all, so the 10⁴-point
//!   speed goal holds.

use std::collections::HashMap;
use std::io::Write;

use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

use crate::fab::{self, Dimensions, PRESETS, ProcessChoice};
use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::{Collimator, InputError, OpticsSettings, Outline};
use crate::optics;
use crate::solve;
use crate::units;
use crate::wave::{self, Regime};

/// Largest grid (transverse points × steps) per propagation `explore` simulates.
pub const WAVE_GRID_WORK: f64 = 2.0e5;
/// Most distinct (a, H, λ) simulated per exploration (each an acceptance search of about 20–30
/// propagations).
pub const WAVE_BUDGET: usize = 32;

/// The wave-optics figures of one row (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveCell {
    /// The hole width the 1D model uses (across flats for a hexagon), mm.
    pub hole_mm: f64,
    /// N_F = a²/(λH) at the row's wavelength.
    pub fresnel_number: f64,
    /// λ/a, degrees.
    pub diffraction_half_angle_deg: f64,
    /// `geometric`, `transitional` or `diffraction-limited`.
    pub regime: Regime,
    /// T at normal incidence (1 unless simulated).
    pub transmission_normal: f64,
    /// Acceptance FWHM, degrees (null: T stays above half up to 89°).
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub acceptance_fwhm_geometric_deg: f64,
    /// `simulation`, `geometric` (N_F ≥ the simulation threshold) or `not-simulated` (grid
    /// or budget exceeded: geometric values although the regime is not geometric).
    pub source: &'static str,
}

/// The flag every range error names.
pub const VARY_FLAG: &str = "--vary";

/// Largest number of grid points explored at once.
pub const MAX_POINTS: usize = 1_000_000;

/// Errors of the exploration layer.
#[derive(Debug, Error)]
pub enum ExploreError {
    /// A bad `--vary` or `--solve` value.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing the CSV failed.
    #[error("writing the exploration CSV: {0}")]
    Io(#[source] std::io::Error),
    /// The wave model refused a point (a bug for validated dimensions).
    #[error(transparent)]
    Wave(#[from] wave::WaveError),
}

/// A dimension that can be varied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Dim {
    /// Collimation angle α, degrees.
    Alpha,
    /// Plate height H, mm.
    Height,
    /// Pitch w, mm.
    Pitch,
    /// Wall g, mm.
    Wall,
    /// Signed bend radius r, mm.
    BendRadius,
    /// Wavelength of the diffraction check, mm.
    Wavelength,
}

/// The names accepted by `--vary`.
pub const DIM_NAMES: &str = "alpha, height, pitch, wall, bend_radius, wavelength";

impl Dim {
    /// The name used on the command line.
    pub fn key(self) -> &'static str {
        match self {
            Dim::Alpha => "alpha",
            Dim::Height => "height",
            Dim::Pitch => "pitch",
            Dim::Wall => "wall",
            Dim::BendRadius => "bend_radius",
            Dim::Wavelength => "wavelength",
        }
    }

    /// Parses a dimension name.
    pub fn parse(field: &str, value: &str, name: &str) -> Result<Dim, InputError> {
        Ok(match name.trim() {
            "alpha" => Dim::Alpha,
            "height" => Dim::Height,
            "pitch" => Dim::Pitch,
            "wall" => Dim::Wall,
            "bend_radius" | "bend-radius" => Dim::BendRadius,
            "wavelength" => Dim::Wavelength,
            _ => {
                return Err(InputError::new(
                    field,
                    value,
                    format!(
                        "unknown dimension \"{}\"; expected one of {DIM_NAMES}",
                        name.trim()
                    ),
                ));
            }
        })
    }

    /// The unit of the values of this dimension in the outputs.
    pub fn unit(self) -> &'static str {
        match self {
            Dim::Alpha => "deg",
            Dim::Wavelength => "nm",
            _ => "mm",
        }
    }

    /// The column that carries this dimension in the rows (`pitch_mm`, `alpha_deg`, …).
    pub fn column(self) -> &'static str {
        match self {
            Dim::Alpha => "alpha_deg",
            Dim::Height => "height_mm",
            Dim::Pitch => "pitch_mm",
            Dim::Wall => "wall_mm",
            Dim::BendRadius => "bend_radius_mm",
            Dim::Wavelength => "wavelength_nm",
        }
    }
}

/// One varied dimension: `count` values from `start` to `stop` (both included), evenly or
/// logarithmically spaced. Values are in internal units (mm, degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Range {
    /// The dimension.
    pub dim: Dim,
    /// First value (mm or degrees).
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values, ≥ 2.
    pub count: usize,
    /// Logarithmic spacing.
    pub log: bool,
}

impl Range {
    /// The grid values, in internal units. The first and last are `start` and `stop` exactly.
    pub fn values(&self) -> Vec<f64> {
        let n = self.count;
        (0..n)
            .map(|i| {
                if i == 0 {
                    return self.start;
                }
                if i + 1 == n {
                    return self.stop;
                }
                let t = i as f64 / (n - 1) as f64;
                if self.log {
                    let (a, b) = (self.start.abs().ln(), self.stop.abs().ln());
                    self.start.signum() * (a + t * (b - a)).exp()
                } else {
                    self.start + t * (self.stop - self.start)
                }
            })
            .collect()
    }
}

/// Parses one `--vary` value: `NAME=START:STOP:COUNT[:log]`, e.g. `pitch=1 mm:3 mm:11` or
/// `pitch=10 um:1 mm:21:log`. Every error names `--vary`.
pub fn parse_range(s: &str) -> Result<Range, InputError> {
    let bad = |limit: String| InputError::new(VARY_FLAG, s, limit);
    let Some((name, rest)) = s.split_once('=') else {
        return Err(bad(
            "expected NAME=START:STOP:COUNT[:log], e.g. \"pitch=1 mm:3 mm:11\"".into(),
        ));
    };
    let dim = Dim::parse(VARY_FLAG, s, name)?;
    let parts: Vec<&str> = rest.split(':').map(str::trim).collect();
    let log = match parts.len() {
        3 => false,
        4 if parts[3].eq_ignore_ascii_case("log") => true,
        4 => {
            return Err(bad(format!(
                "the fourth part must be \"log\", not \"{}\"",
                parts[3]
            )));
        }
        _ => {
            return Err(bad(
                "expected NAME=START:STOP:COUNT[:log] (three or four parts after '=')".into(),
            ));
        }
    };
    let value = |t: &str| -> Result<f64, InputError> {
        let v = match dim {
            Dim::Alpha => units::parse_collimation_angle_deg(VARY_FLAG, t),
            Dim::BendRadius => units::parse_nonzero_length(VARY_FLAG, t),
            _ => units::parse_positive_length(VARY_FLAG, t),
        };
        v.map_err(|e| bad(format!("{}: {e}", dim.key())))
    };
    let start = value(parts[0])?;
    let stop = value(parts[1])?;
    let count: usize = parts[2]
        .parse()
        .map_err(|_| bad(format!("count \"{}\" is not a whole number", parts[2])))?;
    if count < 2 {
        return Err(bad(format!("count = {count}: must be at least 2")));
    }
    if count > MAX_POINTS {
        return Err(bad(format!(
            "count = {count}: must be at most {MAX_POINTS}"
        )));
    }
    if start == stop {
        return Err(bad("start and stop must differ".into()));
    }
    if log && start.signum() != stop.signum() {
        return Err(bad(
            "log spacing needs start and stop of the same sign".into()
        ));
    }
    Ok(Range {
        dim,
        start,
        stop,
        count,
        log,
    })
}

/// What to explore.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The design's collimator (every dimension resolved).
    pub collimator: Collimator,
    /// Its optics settings (distances: the blur columns; wavelengths: the diffraction check).
    pub optics: OpticsSettings,
    /// The design's process, if it names one.
    pub process: Option<ProcessChoice>,
    /// The mesh chord tolerance (circle outlines are placed on the same polygon as `build`).
    pub chord_tolerance: f64,
    /// The dimension solved from α at every point, if any (height, pitch or wall).
    pub solved: Option<Dim>,
    /// One to three ranges.
    pub vary: Vec<Range>,
}

/// The fabrication verdict of one point for one process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FabCell {
    /// Process key, e.g. `polyjet`.
    pub process: &'static str,
    /// All checks pass.
    pub pass: bool,
    /// The check with the smallest margin (e.g. `aspect_wall`).
    pub binding_limit: &'static str,
    /// Its margin (value/limit for minima, limit/value for maxima; ≥ 1 passes).
    pub margin: f64,
}

/// Blur at one distance (Eq. 3), as in `optics --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Blur {
    /// Emitter distance d, mm.
    pub distance_mm: f64,
    /// Base width b = 2·tan(α/2)·d, mm.
    pub diameter_mm: f64,
    /// FWHM ≈ b/2, mm.
    pub fwhm_mm: f64,
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Index in the grid (last varied dimension fastest).
    pub index: usize,
    /// H, mm.
    pub height_mm: f64,
    /// w, mm.
    pub pitch_mm: f64,
    /// g, mm.
    pub wall_mm: f64,
    /// a = w − g, mm.
    pub hole_mm: f64,
    /// Signed bend radius, mm, or none (flat).
    pub bend_radius_mm: Option<f64>,
    /// α by Eq. 1 with curvature, degrees.
    pub alpha_deg: f64,
    /// Flat α₀ = 2·atan(a/H), degrees.
    pub alpha_flat_deg: f64,
    /// Field of view α + |β|, degrees.
    pub fov_deg: f64,
    /// Light gathering L = NA²·f.
    pub light_gathering: f64,
    /// Blur at each of the design's distances.
    pub blur: Vec<Blur>,
    /// The wavelength checked (the varied one, else the design's longest), nm.
    pub wavelength_nm: f64,
    /// a exceeds both diffraction cut-offs at that wavelength.
    pub diffraction_ok: bool,
    /// Wave-optics figures at `wavelength_nm` ([`WaveCell`]); `null` when the design has no
    /// wavelength.
    pub wave: Option<WaveCell>,
    /// Holes placed in the outline (as `soller build` places them).
    pub holes: u64,
    /// Fabrication per process.
    pub fabrication: Vec<FabCell>,
    /// Passes the design's process (or at least one preset when it names none).
    pub passes: bool,
    /// Pareto-optimal in (max L, min blur at the first distance) among passing points.
    pub pareto: bool,
}

/// A grid point left out, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skipped {
    /// Index in the grid.
    pub index: usize,
    /// The varied values, in the order of the ranges (output units).
    pub values: Vec<f64>,
    /// Why no row could be computed.
    pub reason: String,
}

/// A varied dimension as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Varied {
    /// Name.
    pub name: &'static str,
    /// The row column carrying it.
    pub column: &'static str,
    /// Unit of its values.
    pub unit: &'static str,
    /// The values (output units).
    pub values: Vec<f64>,
    /// Logarithmic spacing.
    pub log: bool,
}

/// The result of an exploration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exploration {
    /// The varied dimensions.
    pub varied: Vec<Varied>,
    /// The dimension solved from α at each point, if any.
    pub solved: Option<&'static str>,
    /// The processes checked (the design's, or every preset).
    pub processes: Vec<&'static str>,
    /// The distance the Pareto front uses (the design's first), mm.
    pub pareto_distance_mm: f64,
    /// The computed points.
    pub rows: Vec<Row>,
    /// Points with no row.
    pub skipped: Vec<Skipped>,
    /// Units of the columns.
    pub units: Units,
}

/// Units of the outputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Units {
    /// Lengths.
    pub length: &'static str,
    /// Angles.
    pub angle: &'static str,
    /// Wavelengths.
    pub wavelength: &'static str,
}

fn output_value(dim: Dim, v: f64) -> f64 {
    if dim == Dim::Wavelength { v * 1e6 } else { v }
}

/// Checks the ranges against each other and the solved dimension (every error names
/// `--vary`, or `--solve`).
pub fn check_spec(spec: &Spec) -> Result<(), InputError> {
    if spec.vary.is_empty() || spec.vary.len() > 3 {
        return Err(InputError::new(
            VARY_FLAG,
            format!("{} ranges", spec.vary.len()),
            "give one to three --vary ranges",
        ));
    }
    for (i, r) in spec.vary.iter().enumerate() {
        if spec.vary[..i].iter().any(|q| q.dim == r.dim) {
            return Err(InputError::new(
                VARY_FLAG,
                r.dim.key(),
                "a dimension may be varied only once",
            ));
        }
        if Some(r.dim) == spec.solved {
            return Err(InputError::new(
                VARY_FLAG,
                r.dim.key(),
                format!(
                    "the design solves {} from alpha; vary alpha instead, or give {} in the design",
                    r.dim.key(),
                    r.dim.key()
                ),
            ));
        }
    }
    if let Some(s) = spec.solved
        && !matches!(s, Dim::Height | Dim::Pitch | Dim::Wall)
    {
        return Err(InputError::new(
            "--solve",
            s.key(),
            "the solved dimension must be height, pitch or wall",
        ));
    }
    if spec.vary.iter().any(|r| r.dim == Dim::Alpha) && spec.solved.is_none() {
        return Err(InputError::new(
            VARY_FLAG,
            "alpha",
            "varying alpha needs a solved dimension: leave height, pitch or wall out of the design, or pass --solve height|pitch|wall",
        ));
    }
    let n: usize = spec.vary.iter().map(|r| r.count).product();
    if n > MAX_POINTS {
        return Err(InputError::new(
            VARY_FLAG,
            format!("{n} points"),
            format!("the grid must have at most {MAX_POINTS} points"),
        ));
    }
    Ok(())
}

/// The number of holes `soller build` places for these pitch and wall (no meshing).
pub fn hole_count(c: &Collimator, pitch: f64, wall: f64, chord_tolerance: f64) -> u64 {
    let outline = match c.outline {
        Outline::Rectangle { width, depth } => OutlinePolygon::rectangle(width, depth, pitch),
        Outline::Circle { diameter } => {
            OutlinePolygon::circle(diameter, chord_tolerance.min(c.border / 2.0))
        }
    };
    let lattice = CellLattice {
        kind: c.lattice,
        pitch,
        hole: pitch - wall,
        origin: [0.0, 0.0],
    };
    Layout::place(lattice, &outline, c.border).holes
}

/// Marks the Pareto-optimal points of `(eligible, L, b)`: eligible, and no other eligible
/// point has L ≥ and b ≤ with one strict. Equal points do not dominate each other.
pub fn pareto_front(points: &[(bool, f64, f64)]) -> Vec<bool> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| points[i].0).collect();
    // b ascending, then L descending.
    idx.sort_by(|&i, &j| {
        points[i]
            .2
            .total_cmp(&points[j].2)
            .then(points[j].1.total_cmp(&points[i].1))
    });
    let mut out = vec![false; points.len()];
    let mut best_before = f64::NEG_INFINITY; // best L over strictly smaller b
    let mut k = 0;
    while k < idx.len() {
        let b = points[idx[k]].2;
        let group_max = points[idx[k]].1;
        let mut m = k;
        while m < idx.len() && points[idx[m]].2 == b {
            let i = idx[m];
            out[i] = points[i].1 == group_max && points[i].1 > best_before;
            m += 1;
        }
        best_before = best_before.max(group_max);
        k = m;
    }
    out
}

struct Point {
    height: f64,
    pitch: f64,
    wall: f64,
    alpha_deg: f64,
    bend_radius: Option<f64>,
    wavelength: f64,
}

/// Explores the grid: one [`Row`] per computable point, the others in `skipped`.
pub fn explore(spec: &Spec) -> Result<Exploration, ExploreError> {
    check_spec(spec)?;
    let c = &spec.collimator;
    let values: Vec<Vec<f64>> = spec.vary.iter().map(Range::values).collect();
    let n: usize = values.iter().map(Vec::len).product();
    let presets: Vec<(fab::Preset, fab::Limits)> = match &spec.process {
        Some(p) => vec![(p.preset, p.limits())],
        None => PRESETS.iter().map(|&p| (p, p.limits())).collect(),
    };
    let base_wavelength = spec
        .optics
        .wavelengths
        .iter()
        .copied()
        .fold(f64::NAN, f64::max);
    let first_distance = spec.optics.distances.first().copied();
    let width = c.outline.bend_width();
    let mut rows = Vec::with_capacity(n);
    let mut skipped = Vec::new();
    let mut at = vec![0usize; values.len()];
    for index in 0..n {
        // Mixed-radix digits, last range fastest.
        let mut rem = index;
        for d in (0..values.len()).rev() {
            at[d] = rem % values[d].len();
            rem /= values[d].len();
        }
        let mut p = Point {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            alpha_deg: c.alpha_deg,
            bend_radius: c.bend_radius,
            wavelength: base_wavelength,
        };
        for (d, r) in spec.vary.iter().enumerate() {
            let v = values[d][at[d]];
            match r.dim {
                Dim::Alpha => p.alpha_deg = v,
                Dim::Height => p.height = v,
                Dim::Pitch => p.pitch = v,
                Dim::Wall => p.wall = v,
                Dim::BendRadius => p.bend_radius = Some(v),
                Dim::Wavelength => p.wavelength = v,
            }
        }
        let point_values = || {
            spec.vary
                .iter()
                .enumerate()
                .map(|(d, r)| output_value(r.dim, values[d][at[d]]))
                .collect()
        };
        match row(spec, &p, index, width, &presets) {
            Ok(r) => rows.push(r),
            Err(reason) => skipped.push(Skipped {
                index,
                values: point_values(),
                reason,
            }),
        }
    }
    // Hole counts: one row-wise layout per distinct (w, g), in parallel.
    let mut keys: Vec<(u64, u64)> = rows
        .iter()
        .map(|r| (r.pitch_mm.to_bits(), r.wall_mm.to_bits()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    let counts: HashMap<(u64, u64), u64> = keys
        .par_iter()
        .map(|&(w, g)| {
            let n = hole_count(
                c,
                f64::from_bits(w),
                f64::from_bits(g),
                spec.chord_tolerance,
            );
            ((w, g), n)
        })
        .collect();
    for r in &mut rows {
        r.holes = counts
            .get(&(r.pitch_mm.to_bits(), r.wall_mm.to_bits()))
            .copied()
            .unwrap_or(0);
    }
    fill_wave(&mut rows, spec)?;
    let front = pareto_front(
        &rows
            .iter()
            .map(|r| {
                let b = r.blur.first().map_or(0.0, |b| b.diameter_mm);
                (r.passes && r.holes > 0, r.light_gathering, b)
            })
            .collect::<Vec<_>>(),
    );
    for (r, f) in rows.iter_mut().zip(front) {
        r.pareto = f;
    }
    Ok(Exploration {
        varied: spec
            .vary
            .iter()
            .zip(&values)
            .map(|(r, v)| Varied {
                name: r.dim.key(),
                column: r.dim.column(),
                unit: r.dim.unit(),
                values: v.iter().map(|&x| output_value(r.dim, x)).collect(),
                log: r.log,
            })
            .collect(),
        solved: spec.solved.map(Dim::key),
        processes: presets.iter().map(|(p, _)| p.key()).collect(),
        pareto_distance_mm: first_distance.unwrap_or(0.0),
        rows,
        skipped,
        units: Units {
            length: "mm",
            angle: "deg",
            wavelength: "nm",
        },
    })
}

/// One distinct (a, H, λ) and, when it is simulated, its hole and grid.
type WavePlan = (f64, f64, f64, Option<(wave::Hole, wave::Grid)>);

/// Fills every row's [`WaveCell`]: one computation per distinct (a, H, λ).
fn fill_wave(rows: &mut [Row], spec: &Spec) -> Result<(), ExploreError> {
    use std::collections::BTreeMap;
    let wall = spec.optics.wall_index;
    let key = |r: &Row| {
        (
            r.hole_mm.to_bits(),
            r.height_mm.to_bits(),
            (r.wavelength_nm * 1e-6).to_bits(),
        )
    };
    // Distinct keys in row order; decide which to simulate.
    let mut order: Vec<(u64, u64, u64)> = Vec::new();
    let mut seen: BTreeMap<(u64, u64, u64), usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.wavelength_nm > 0.0) {
        let k = key(r);
        if let std::collections::btree_map::Entry::Vacant(e) = seen.entry(k) {
            e.insert(order.len());
            order.push(k);
        }
    }
    let mut budget = WAVE_BUDGET;
    let plan: Vec<WavePlan> = order
        .iter()
        .map(|&(a, h, l)| {
            let (a, h, l) = (f64::from_bits(a), f64::from_bits(h), f64::from_bits(l));
            let mut sim = None;
            // A lower bound of the grid's point-steps (hole cells × steps, module doc of
            // wave): most mm-scale points are ruled out without building a grid.
            let contrast = (4.0 * (wall.n - 1.0).abs()).max(4.0 * wall.kappa).max(1.0);
            let lower = (a / (l / 4.0).min(a / 16.0)) * (h * 4.0 * contrast / l);
            if wave::fresnel_number(a, h, l) < wave::NF_SIMULATE
                && budget > 0
                && lower <= WAVE_GRID_WORK
            {
                let hole = wave::Hole::new(a, h, l, wall)?;
                match wave::Grid::auto(&hole) {
                    Ok(g) if ((g.points * g.steps) as f64) <= WAVE_GRID_WORK => {
                        budget -= 1;
                        sim = Some((hole, g));
                    }
                    Ok(_) | Err(wave::WaveError::GridTooLarge { .. }) => {}
                    Err(e) => return Err(e),
                }
            }
            Ok((a, h, l, sim))
        })
        .collect::<Result<_, wave::WaveError>>()?;
    let cells: Vec<WaveCell> = plan
        .par_iter()
        .map(|(a, h, l, sim)| {
            let (a, h, l) = (*a, *h, *l);
            let nf = wave::fresnel_number(a, h, l);
            let geo = wave::geometric_fwhm_rad(a, h).to_degrees();
            let (t0, fwhm, source) = match sim {
                Some((hole, g)) => {
                    let acc = wave::acceptance_on(hole, g)?;
                    (acc.transmission_normal, acc.fwhm_deg, "simulation")
                }
                None if nf >= wave::NF_SIMULATE => (1.0, Some(geo), "geometric"),
                None => (1.0, Some(geo), "not-simulated"),
            };
            Ok(WaveCell {
                hole_mm: a,
                fresnel_number: nf,
                diffraction_half_angle_deg: wave::diffraction_half_angle_rad(a, l).to_degrees(),
                regime: wave::regime(nf),
                transmission_normal: t0,
                acceptance_fwhm_deg: fwhm,
                acceptance_fwhm_geometric_deg: geo,
                source,
            })
        })
        .collect::<Result<_, wave::WaveError>>()?;
    for r in rows.iter_mut().filter(|r| r.wavelength_nm > 0.0) {
        r.wave = seen.get(&key(r)).map(|&i| cells[i].clone());
    }
    Ok(())
}

fn row(
    spec: &Spec,
    p: &Point,
    index: usize,
    width: f64,
    presets: &[(fab::Preset, fab::Limits)],
) -> Result<Row, String> {
    let c = &spec.collimator;
    let kappa = p.bend_radius.map_or(0.0, |r| 1.0 / r);
    let (mut h, mut w, mut g) = (p.height, p.pitch, p.wall);
    if let Some(s) = spec.solved {
        let target = p.alpha_deg.to_radians();
        match s {
            Dim::Height => {
                let a = optics::hole_width(w, g).map_err(|e| e.to_string())?;
                h = solve::height_for_alpha(target, a, kappa).map_err(|e| e.to_string())?;
            }
            Dim::Pitch => {
                let a = solve::hole_for_alpha(target, h, kappa).map_err(|e| e.to_string())?;
                w = a + g;
            }
            Dim::Wall => {
                let a = solve::hole_for_alpha(target, h, kappa).map_err(|e| e.to_string())?;
                g = w - a;
                if g <= 0.0 {
                    return Err(format!(
                        "the hole a = {} for α = {}° leaves no wall in the pitch {}",
                        units::format_length(a),
                        units::sig(p.alpha_deg, 6),
                        units::format_length(w)
                    ));
                }
            }
            _ => {}
        }
    }
    let a = optics::hole_width(w, g).map_err(|e| e.to_string())?;
    let alpha = optics::alpha_rad(h, a, kappa).map_err(|e| e.to_string())?;
    let beta = optics::beta_rad(width, kappa);
    if beta.abs() >= 2.0 * std::f64::consts::PI {
        return Err(format!(
            "the width {} wraps more than a full turn at r = {}",
            units::format_length(width),
            units::format_length(1.0 / kappa)
        ));
    }
    let na = optics::numerical_aperture(alpha);
    let f = optics::transmission_1d(w, g);
    let mut blur = Vec::with_capacity(spec.optics.distances.len());
    for &d in &spec.optics.distances {
        if d <= h {
            return Err(format!(
                "the distance {} does not exceed the height {}",
                units::format_length(d),
                units::format_length(h)
            ));
        }
        blur.push(Blur {
            distance_mm: d,
            diameter_mm: optics::blur_diameter(alpha, d),
            fwhm_mm: optics::blur_fwhm(alpha, d),
        });
    }
    let shape = c.lattice.hole_shape();
    let diffraction_ok = !p.wavelength.is_finite()
        || (a > optics::paper_cutoff(p.wavelength) && a > optics::mode_cutoff(p.wavelength, shape));
    // Filled in by `explore` from one layout per distinct (w, g), counted in parallel.
    let holes = 0;
    let dims = Dimensions {
        height: h,
        pitch: w,
        wall: g,
        outline: Some(c.outline),
        bend_radius: p.bend_radius,
    };
    let fabrication: Vec<FabCell> = presets
        .iter()
        .map(|(preset, limits)| {
            let pc = fab::check_dimensions(*preset, limits, &dims);
            let margin = pc
                .checks
                .iter()
                .find(|k| k.id == pc.binding)
                .map_or(0.0, |k| k.margin);
            FabCell {
                process: preset.key(),
                pass: pc.pass,
                binding_limit: pc.binding,
                margin,
            }
        })
        .collect();
    let passes = fabrication.iter().any(|f| f.pass);
    let alpha_deg = alpha.to_degrees();
    let l = optics::light_gathering(na, f);
    if !(alpha_deg.is_finite() && l.is_finite() && blur.iter().all(|b| b.diameter_mm.is_finite())) {
        return Err("a figure is not finite at this point".into());
    }
    Ok(Row {
        index,
        height_mm: h,
        pitch_mm: w,
        wall_mm: g,
        hole_mm: a,
        bend_radius_mm: p.bend_radius,
        alpha_deg,
        alpha_flat_deg: optics::alpha_flat_rad(h, a).to_degrees(),
        fov_deg: optics::fov_rad(alpha, beta).to_degrees(),
        light_gathering: l,
        blur,
        wavelength_nm: if p.wavelength.is_finite() {
            p.wavelength * 1e6
        } else {
            0.0
        },
        diffraction_ok,
        wave: None,
        holes,
        fabrication,
        passes,
        pareto: false,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// Writes the rows as CSV: one header line (units in the column names), one line per row,
/// numbers in shortest round-trip form; fabrication as `pass_<process>`,
/// `binding_<process>`, `margin_<process>` columns.
pub fn write_csv(e: &Exploration, mut out: impl Write) -> Result<(), ExploreError> {
    let mut head = vec![
        "index".to_string(),
        "height_mm".into(),
        "pitch_mm".into(),
        "wall_mm".into(),
        "hole_mm".into(),
        "bend_radius_mm".into(),
        "alpha_deg".into(),
        "alpha_flat_deg".into(),
        "fov_deg".into(),
        "light_gathering".into(),
    ];
    let distances: Vec<f64> = e
        .rows
        .first()
        .map(|r| r.blur.iter().map(|b| b.distance_mm).collect())
        .unwrap_or_default();
    for d in &distances {
        head.push(format!("blur_mm_at_{d}mm"));
    }
    head.extend([
        "wavelength_nm".into(),
        "diffraction_ok".into(),
        "fresnel_number".into(),
        "wave_regime".into(),
        "wave_transmission_normal".into(),
        "wave_fwhm_deg".into(),
        "wave_source".into(),
        "holes".into(),
    ]);
    for p in &e.processes {
        head.push(format!("pass_{p}"));
        head.push(format!("binding_{p}"));
        head.push(format!("margin_{p}"));
    }
    head.extend(["passes".into(), "pareto".into()]);
    let io = ExploreError::Io;
    writeln!(out, "{}", head.join(",")).map_err(io)?;
    for r in &e.rows {
        let mut f = vec![
            r.index.to_string(),
            format!("{}", r.height_mm),
            format!("{}", r.pitch_mm),
            format!("{}", r.wall_mm),
            format!("{}", r.hole_mm),
            opt(r.bend_radius_mm),
            format!("{}", r.alpha_deg),
            format!("{}", r.alpha_flat_deg),
            format!("{}", r.fov_deg),
            format!("{}", r.light_gathering),
        ];
        for b in &r.blur {
            f.push(format!("{}", b.diameter_mm));
        }
        f.push(format!("{}", r.wavelength_nm));
        f.push(r.diffraction_ok.to_string());
        match &r.wave {
            Some(w) => {
                f.push(format!("{}", w.fresnel_number));
                f.push(w.regime.as_str().to_string());
                f.push(format!("{}", w.transmission_normal));
                f.push(opt(w.acceptance_fwhm_deg));
                f.push(w.source.to_string());
            }
            None => f.extend(std::iter::repeat_n(String::new(), 5)),
        }
        f.push(r.holes.to_string());
        for c in &r.fabrication {
            f.push(c.pass.to_string());
            f.push(c.binding_limit.to_string());
            f.push(format!("{}", c.margin));
        }
        f.push(r.passes.to_string());
        f.push(r.pareto.to_string());
        writeln!(out, "{}", f.join(",")).map_err(io)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_space() {
        let r = parse_range("pitch=1 mm:3 mm:11").unwrap();
        assert_eq!(r.dim, Dim::Pitch);
        let v = r.values();
        assert_eq!(v.len(), 11);
        assert_eq!(v[0], 1.0);
        assert_eq!(v[10], 3.0);
        assert!((v[5] - 2.0).abs() < 1e-12);
        let r = parse_range("pitch=10 um:1 mm:3:log").unwrap();
        let v = r.values();
        assert!((v[1] - 0.1).abs() < 1e-12, "{v:?}");
        for bad in [
            "pitch=1 mm:3 mm",
            "pitch=1 mm:3 mm:1",
            "pitch=1:3:5",
            "pitch 1 mm:3 mm:5",
            "colour=1 mm:3 mm:5",
            "pitch=1 mm:3 mm:5:lin",
            "bend_radius=-1 m:1 m:5:log",
            "pitch=1 mm:1 mm:5",
        ] {
            let e = parse_range(bad).unwrap_err();
            assert_eq!(e.field, "--vary", "{bad}");
        }
    }

    #[test]
    fn pareto_ties() {
        let p = [
            (true, 1.0, 1.0),
            (true, 1.0, 1.0),
            (true, 0.5, 0.5),
            (true, 0.5, 1.0),
            (false, 2.0, 0.1),
        ];
        assert_eq!(pareto_front(&p), vec![true, true, true, false, false]);
    }
}
