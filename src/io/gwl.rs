//! Two-photon job (`gwl/`): the walls as stitched write blocks in Nanoscribe's GWL language.
//!
//! # Job
//!
//! `job.gwl` sets the scan mode (`GalvoScanMode` or `PiezoScanMode`, then `ContinuousMode`),
//! `PowerScaling`, `LaserPower`, `ScanSpeed` and `FindInterfaceAt`, then visits every block
//! with absolute stage moves (`StageGotoX x`, `StageGotoY y`, µm) and `include block_….gwl`.
//! Coordinates inside a block are relative to the stage position (the block's centre), in µm;
//! z is measured from the found interface, 0 at the substrate and H at the top.
//!
//! # Blocks
//!
//! A block is a whole number of lattice periods: n·w along x and n·w (square) or m·2s
//! (hexagonal, two rows of spacing s = w·√3/2) along y, the largest that fits the objective's
//! write field with the overlap: n·w + overlap ≤ field. Each block writes its rectangle grown by
//! half the overlap on every side, so neighbours overlap by `overlap`. Seams lie inside holes:
//! through hole centres on the square lattice, through hole-centre rows along y and w/4 off the
//! centres along x on the hexagonal one (where a line through the centres would run along the
//! walls of every other row).
//!
//! Blocks whose grown rectangle holds only placed holes (no outline, no border, no missing
//! site) are *interior*: the lattice repeats with the block, so they are identical and share
//! `block_interior.gwl`. The others (clipped by the outline and border) get `block_K.gwl`.
//! The job's size therefore grows with the plate's perimeter, not its area.
//!
//! # Inside a block
//!
//! The solid is the grown rectangle ∩ outline polygon less the placed holes. It is sliced at
//! z = k·H/N, k = 0…N, N = ⌈H/slice⌉ (the top slice at H). Each slice writes the contours (hole
//! boundaries and the outline, clipped to the block) and then a hatch of lines `hatch` apart,
//! along x on even slices and along y on odd ones (the direction alternates per slice; lines
//! alternate their sense, serpentine). Each trajectory is `x y z` lines ended by `Write`. Holes
//! are never written: hatch lines are the complement of the hole intervals on each line.
//!
//! The 2-D pattern of a block is computed once (contours, x-hatch, y-hatch) and repeated per
//! slice with its z, so planning costs O(blocks files × lines) and writing is text output.
//!
//! # Write time
//!
//! Total written path length (every Write trajectory, contours and hatch, summed over the
//! visits of each file) / scan speed, plus one stage move (travel, settling, interface) per
//! block. [`estimate`] gives the same figure in closed form for designs too large to plan
//! (the fabrication check).
//!
//! Pure: no file I/O; [`GwlJob::files`] lists the files with a write function each, for the
//! build to stage.

use std::io::Write;

use thiserror::Error;

use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::{InputError, Lattice};

/// Micrometres per millimetre.
const UM: f64 = 1000.0;

/// Errors of the GWL writer.
#[derive(Debug, Error)]
pub enum GwlError {
    /// A setting or the design does not allow a job.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing failed.
    #[error("writing GWL: {0}")]
    Io(#[from] std::io::Error),
}

pub use crate::model::{ScanMode, TwoPhotonSettings};

/// What the job needs of the collimator.
#[derive(Debug, Clone, Copy)]
pub struct GwlInput<'a> {
    /// Design name (comment only).
    pub name: &'a str,
    /// The placed holes.
    pub layout: &'a Layout,
    /// The outline polygon the mesh uses.
    pub outline: &'a OutlinePolygon,
    /// Height H, mm.
    pub height: f64,
}

/// Figures of a job, for the summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GwlStats {
    /// Blocks visited.
    pub blocks: u64,
    /// Of which interior (sharing one file).
    pub interior_blocks: u64,
    /// Block files (1 shared interior file when there are interior blocks, plus edge blocks).
    pub block_files: u64,
    /// Block pitch along x and y (stage steps), µm.
    pub block_um: [f64; 2],
    /// Slices per block.
    pub slices: u64,
    /// Slice distance actually used (H/N), µm.
    pub slice_um: f64,
    /// Total written path length, µm.
    pub path_length_um: f64,
    /// Estimated write time: path / scan speed + blocks × stage move, s.
    pub write_time_s: f64,
}

/// A planar segment or polyline of a block, µm relative to the block centre.
type Polyline = Vec<[f64; 2]>;

/// The 2-D pattern of one block file.
#[derive(Debug, Clone, Default)]
struct Pattern {
    contours: Vec<Polyline>,
    hatch_x: Vec<Polyline>,
    hatch_y: Vec<Polyline>,
    /// Both hatch families on every slice (square lattice: each family only along its own
    /// wall bands), instead of x and y on alternate slices.
    both: bool,
}

fn length(lines: &[Polyline]) -> f64 {
    lines
        .iter()
        .map(|l| {
            l.windows(2)
                .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
                .sum::<f64>()
        })
        .sum()
}

impl Pattern {
    fn slice_length(&self, k: usize) -> f64 {
        let fam = [&self.contours, &self.hatch_x, &self.hatch_y];
        self.order(k).iter().map(|&f| length(fam[f])).sum()
    }

    /// The families written on slice k (0 contours, 1 x hatch, 2 y hatch): contours first,
    /// then the hatch, whose family (hexagonal) or order (square) alternates per slice.
    fn order(&self, k: usize) -> &'static [usize] {
        match (self.both, k.is_multiple_of(2)) {
            (true, true) => &[0, 1, 2],
            (true, false) => &[0, 2, 1],
            (false, true) => &[0, 1],
            (false, false) => &[0, 2],
        }
    }

    /// The pattern on a 0.1 nm grid (with its structure): equal vectors, identical files.
    fn quantized(&self) -> Vec<i64> {
        let mut q = vec![i64::from(self.both)];
        for family in [&self.contours, &self.hatch_x, &self.hatch_y] {
            q.push(family.len() as i64);
            for line in family {
                q.push(line.len() as i64);
                for p in line {
                    q.push((p[0] * 1e4).round() as i64);
                    q.push((p[1] * 1e4).round() as i64);
                }
            }
        }
        q
    }
}

/// Block files by content: a fast hash of the quantized pattern, confirmed by comparing the
/// vectors (a hash collision never merges two different blocks).
#[derive(Default)]
struct Dedupe {
    by_hash: std::collections::HashMap<u64, Vec<usize>>,
    keys: Vec<(usize, Vec<i64>)>,
}

impl Dedupe {
    fn hash(q: &[i64]) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = rustc_hash::FxHasher::default();
        q.hash(&mut h);
        h.finish()
    }

    /// The file holding `q`, if any.
    fn find(&self, q: &[i64]) -> Option<usize> {
        self.by_hash
            .get(&Self::hash(q))?
            .iter()
            .find(|&&k| self.keys[k].1 == q)
            .map(|&k| self.keys[k].0)
    }

    fn insert(&mut self, q: Vec<i64>, file: usize) {
        self.by_hash
            .entry(Self::hash(&q))
            .or_default()
            .push(self.keys.len());
        self.keys.push((file, q));
    }
}

/// One block visit.
#[derive(Debug, Clone, Copy)]
struct Visit {
    /// Stage position (block centre), µm.
    at: [f64; 2],
    /// Index into the files.
    file: usize,
}

/// A planned job.
#[derive(Debug, Clone)]
pub struct GwlJob {
    name: String,
    settings: TwoPhotonSettings,
    visits: Vec<Visit>,
    /// (file name, pattern, length of one visit).
    files: Vec<(String, Pattern, f64)>,
    slices: Vec<f64>,
    stats: GwlStats,
}

/// One output file of the job: a path relative to the output folder and its writer.
pub struct JobFile<'a> {
    /// Relative path, e.g. `gwl/job.gwl`.
    pub path: String,
    job: &'a GwlJob,
    /// `None`: job.gwl; `Some(i)`: block file i.
    which: Option<usize>,
}

impl JobFile<'_> {
    /// Writes the file's bytes into `out`.
    pub fn write<W: Write>(&self, out: W) -> Result<(), GwlError> {
        match self.which {
            None => self.job.write_job(out),
            Some(i) => self.job.write_block(i, out),
        }
    }
}

fn bad(field: &str, value: String, limit: String) -> GwlError {
    InputError::new(field, value, limit).into()
}

fn um(v: f64) -> String {
    format!("{} µm", crate::units::sig(v, 6))
}

/// Checks the settings on their own (ranges, field within the objective).
pub fn check_settings(s: &TwoPhotonSettings) -> Result<(), GwlError> {
    let p = "process.two_photon";
    for (name, v) in [
        ("field", s.field_um),
        ("objective_field", s.objective_field_um),
        ("slice", s.slice_um),
        ("hatch", s.hatch_um),
        ("laser_power", s.laser_power),
        ("scan_speed", s.scan_speed_um_s),
        ("max_write_time", s.max_write_time_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(
                &format!("{p}.{name}"),
                format!("{v}"),
                "must be positive and finite".into(),
            ));
        }
    }
    for (name, v) in [
        ("overlap", s.overlap_um),
        ("stage_move_time", s.stage_move_s),
        ("find_interface_at", s.find_interface_at_um),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(
                &format!("{p}.{name}"),
                format!("{v}"),
                "must be zero or positive and finite".into(),
            ));
        }
    }
    if s.laser_power > 100.0 {
        return Err(bad(
            &format!("{p}.laser_power"),
            format!("{}", s.laser_power),
            "is a percentage of the scaled laser power: at most 100".into(),
        ));
    }
    if s.field_um > s.objective_field_um * (1.0 + 1e-12) {
        return Err(bad(
            &format!("{p}.field"),
            um(s.field_um),
            format!(
                "exceeds the objective's write field {} (process.two_photon.objective_field)",
                um(s.objective_field_um)
            ),
        ));
    }
    if s.overlap_um >= s.field_um {
        return Err(bad(
            &format!("{p}.overlap"),
            um(s.overlap_um),
            format!(
                "must be smaller than the block (the field is {})",
                um(s.field_um)
            ),
        ));
    }
    Ok(())
}

/// Block pitch (stage step) along x and y for a lattice, µm; errors name the setting.
pub fn block_size(
    kind: Lattice,
    pitch_mm: f64,
    s: &TwoPhotonSettings,
) -> Result<[f64; 2], GwlError> {
    check_settings(s)?;
    let w = pitch_mm * UM;
    let period_y = match kind {
        Lattice::Square => w,
        Lattice::Hexagonal => w * 3f64.sqrt(),
    };
    let avail = s.field_um - s.overlap_um;
    let n = (avail / w + 1e-9).floor();
    let m = (avail / period_y + 1e-9).floor();
    if n < 1.0 || m < 1.0 {
        return Err(bad(
            "process.two_photon.field",
            um(s.field_um),
            format!(
                "a block must hold at least one lattice period ({} × {} with the {} overlap); the field less the overlap is {}",
                um(w),
                um(period_y),
                um(s.overlap_um),
                um(avail)
            ),
        ));
    }
    let b = [n * w, m * period_y];
    if s.overlap_um >= b[0].min(b[1]) {
        return Err(bad(
            "process.two_photon.overlap",
            um(s.overlap_um),
            format!(
                "must be smaller than the block ({} × {})",
                um(b[0]),
                um(b[1])
            ),
        ));
    }
    Ok(b)
}

/// Slice heights 0 … H, µm.
fn slices(height_um: f64, slice_um: f64) -> Vec<f64> {
    let n = ((height_um / slice_um) - 1e-9).ceil().max(1.0) as usize;
    (0..=n).map(|k| height_um * k as f64 / n as f64).collect()
}

/// The x range of a convex polygon (µm) at height y, if it meets the line.
fn x_range(poly: &[[f64; 2]], y: f64) -> Option<(f64, f64)> {
    span(poly, y, 1, 0)
}

fn y_range(poly: &[[f64; 2]], x: f64) -> Option<(f64, f64)> {
    span(poly, x, 0, 1)
}

/// Range of coordinate `out` of a convex polygon on the line `coord[along] = v`.
fn span(poly: &[[f64; 2]], v: f64, along: usize, out: usize) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (a, b) = (p[along], q[along]);
        if (a <= v && v <= b) || (b <= v && v <= a) {
            let t = if (b - a).abs() > 0.0 {
                (v - a) / (b - a)
            } else {
                0.0
            };
            let t = t.clamp(0.0, 1.0);
            let x = p[out] + t * (q[out] - p[out]);
            lo = lo.min(x);
            hi = hi.max(x);
            if (b - a).abs() == 0.0 {
                lo = lo.min(p[out].min(q[out]));
                hi = hi.max(p[out].max(q[out]));
            }
        }
    }
    (lo < hi).then_some((lo, hi))
}

/// The part of segment p→q inside the rectangle (Liang–Barsky).
fn clip_segment(p: [f64; 2], q: [f64; 2], r: [f64; 4]) -> Option<([f64; 2], [f64; 2])> {
    let d = [q[0] - p[0], q[1] - p[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (num, den) in [
        (p[0] - r[0], -d[0]),
        (r[1] - p[0], d[0]),
        (p[1] - r[2], -d[1]),
        (r[3] - p[1], d[1]),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| {
        (
            [p[0] + t0 * d[0], p[1] + t0 * d[1]],
            [p[0] + t1 * d[0], p[1] + t1 * d[1]],
        )
    })
}

/// A closed polygon's boundary inside the rectangle, as chains.
fn clip_boundary(poly: &[[f64; 2]], r: [f64; 4], out: &mut Vec<Polyline>) {
    let mut chains: Vec<Polyline> = Vec::new();
    for k in 0..poly.len() {
        let Some((a, b)) = clip_segment(poly[k], poly[(k + 1) % poly.len()], r) else {
            continue;
        };
        match chains.last_mut() {
            Some(c)
                if c.last()
                    .is_some_and(|l| (l[0] - a[0]).hypot(l[1] - a[1]) < 1e-9) =>
            {
                c.push(b)
            }
            _ => chains.push(vec![a, b]),
        }
    }
    // Join the last chain to the first when the boundary wraps around vertex 0.
    if chains.len() > 1 {
        let first0 = chains[0][0];
        let joins = chains
            .last()
            .and_then(|c| c.last())
            .is_some_and(|l| (l[0] - first0[0]).hypot(l[1] - first0[1]) < 1e-9);
        if joins && let Some(mut last) = chains.pop() {
            last.extend_from_slice(&chains[0][1..]);
            chains[0] = last;
        }
    }
    out.extend(chains);
}

/// A wall segment on a hatch line, and whether each end stops at a hole (rather than at the
/// outline or the block's edge).
type Span = (f64, f64, bool, bool);

/// The complement of the `holes` intervals within [lo, hi].
fn complement(lo: f64, hi: f64, holes: &mut [(f64, f64)], min_len: f64) -> Vec<Span> {
    holes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let (mut x, mut at_hole) = (lo, false);
    for &(a, b) in holes.iter() {
        if a > x + min_len {
            out.push((x, a.min(hi), at_hole, a < hi));
        }
        if b > x {
            x = b;
            at_hole = true;
        }
        if x >= hi {
            break;
        }
    }
    if hi > x + min_len {
        out.push((x, hi, at_hole, false));
    }
    out.retain(|s| s.1 - s.0 > min_len);
    out
}

/// A block's placement: its grown rectangle (absolute and relative to its centre, µm), its
/// centre, the lattice site at its low corner seam, and the offset from that site to the
/// centre (the same for every block).
struct Frame {
    r_abs: [f64; 4],
    r_local: [f64; 4],
    centre: [f64; 2],
    anchor: (i64, i64),
    shift: [f64; 2],
}

struct Geometry<'a> {
    layout: &'a Layout,
    outline: Vec<[f64; 2]>,
    /// Hole polygon offsets, µm.
    hole: Vec<[f64; 2]>,
    /// Largest |dy| of the hole, µm.
    hole_half_h: f64,
    /// Pitch, row spacing, µm.
    w: f64,
    s: f64,
    origin: [f64; 2],
    hex: bool,
}

impl Geometry<'_> {
    fn column(&self, x: f64, j: i64) -> f64 {
        self.layout.lattice.column_of(x / UM, j)
    }

    /// Placed holes whose polygon may meet the rectangle r (µm), as (i, j).
    fn holes_in(&self, r: [f64; 4]) -> Vec<(i64, i64)> {
        let mut v = Vec::new();
        let j0 = ((r[2] - self.hole_half_h - self.origin[1]) / self.s).floor() as i64;
        let j1 = ((r[3] + self.hole_half_h - self.origin[1]) / self.s).ceil() as i64;
        for j in j0..=j1 {
            let Some(row) = self.layout.row(j) else {
                continue;
            };
            let i0 = (self.column(r[0] - self.w, j).floor() as i64).max(row.holes.0);
            let i1 = (self.column(r[1] + self.w, j).ceil() as i64).min(row.holes.1);
            for i in i0..=i1 {
                v.push((i, j));
            }
        }
        v
    }

    /// Centre of hole (i, j) relative to lattice site `anchor`, from integers only, so that
    /// blocks with the same surroundings get bit-identical coordinates.
    fn local(&self, i: i64, j: i64, anchor: (i64, i64)) -> [f64; 2] {
        let (di, dj) = ((i - anchor.0) as f64, (j - anchor.1) as f64);
        if self.hex {
            let dp = (j.rem_euclid(2) - anchor.1.rem_euclid(2)) as f64;
            [(di + dp / 2.0) * self.w, dj * self.s]
        } else {
            [di * self.w, dj * self.w]
        }
    }

    /// The pattern of a block (see [`Frame`]), in µm relative to the block's centre.
    fn pattern(&self, f: &Frame, hatch: f64) -> Pattern {
        let mut pat = Pattern {
            both: !self.hex,
            ..Pattern::default()
        };
        let holes = self.holes_in(f.r_abs);
        let r = f.r_local;
        let polys: Vec<Vec<[f64; 2]>> = holes
            .iter()
            .map(|&(i, j)| {
                let c = self.local(i, j, f.anchor);
                self.hole
                    .iter()
                    .map(|o| [c[0] - f.shift[0] + o[0], c[1] - f.shift[1] + o[1]])
                    .collect()
            })
            .collect();
        let outline: Vec<[f64; 2]> = self
            .outline
            .iter()
            .map(|p| [p[0] - f.centre[0], p[1] - f.centre[1]])
            .collect();
        let bbox: Vec<[f64; 4]> = polys
            .iter()
            .map(|p| {
                p.iter().fold(
                    [
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                    ],
                    |b, q| {
                        [
                            b[0].min(q[0]),
                            b[1].max(q[0]),
                            b[2].min(q[1]),
                            b[3].max(q[1]),
                        ]
                    },
                )
            })
            .collect();
        // Square lattice: a span between two holes along x lies in a vertical wall band,
        // which the y family hatches end to end (and vice versa); drop it.
        let both = pat.both;
        let keep = |s: &Span| !(both && s.2 && s.3);
        let mut contours = Vec::new();
        for p in &polys {
            clip_boundary(p, r, &mut contours);
        }
        clip_boundary(&outline, r, &mut contours);
        pat.contours = contours;
        let min_len = 1e-6;
        // Hatch along x.
        let ny = ((r[3] - r[2]) / hatch).floor() as i64;
        for k in 0..ny.max(0) {
            let y = r[2] + (k as f64 + 0.5) * hatch;
            let Some((ol, oh)) = x_range(&outline, y) else {
                continue;
            };
            let (lo, hi) = (ol.max(r[0]), oh.min(r[1]));
            if hi <= lo {
                continue;
            }
            let mut iv: Vec<(f64, f64)> = polys
                .iter()
                .zip(&bbox)
                .filter(|(_, b)| b[2] < y && y < b[3])
                .filter_map(|(p, _)| x_range(p, y))
                .collect();
            for (a, b, _, _) in complement(lo, hi, &mut iv, min_len)
                .into_iter()
                .filter(keep)
            {
                let line = if k % 2 == 0 {
                    vec![[a, y], [b, y]]
                } else {
                    vec![[b, y], [a, y]]
                };
                pat.hatch_x.push(line);
            }
        }
        // Hatch along y.
        let nx = ((r[1] - r[0]) / hatch).floor() as i64;
        for k in 0..nx.max(0) {
            let x = r[0] + (k as f64 + 0.5) * hatch;
            let Some((ol, oh)) = y_range(&outline, x) else {
                continue;
            };
            let (lo, hi) = (ol.max(r[2]), oh.min(r[3]));
            if hi <= lo {
                continue;
            }
            let mut iv: Vec<(f64, f64)> = polys
                .iter()
                .zip(&bbox)
                .filter(|(_, b)| b[0] < x && x < b[1])
                .filter_map(|(p, _)| y_range(p, x))
                .collect();
            for (a, b, _, _) in complement(lo, hi, &mut iv, min_len)
                .into_iter()
                .filter(keep)
            {
                let line = if k % 2 == 0 {
                    vec![[x, a], [x, b]]
                } else {
                    vec![[x, b], [x, a]]
                };
                pat.hatch_y.push(line);
            }
        }
        pat
    }

    /// True when every lattice site near the rectangle holds a placed hole.
    fn is_interior(&self, r: [f64; 4]) -> bool {
        let j0 = ((r[2] - 2.0 * self.w - self.origin[1]) / self.s).floor() as i64;
        let j1 = ((r[3] + 2.0 * self.w - self.origin[1]) / self.s).ceil() as i64;
        (j0..=j1).all(|j| {
            self.layout.row(j).is_some_and(|row| {
                let i0 = self.column(r[0] - 2.0 * self.w, j).floor() as i64;
                let i1 = self.column(r[1] + 2.0 * self.w, j).ceil() as i64;
                row.holes.0 <= i0 && i1 <= row.holes.1
            })
        })
    }
}

impl GwlJob {
    /// Plans the job: block grid, files, patterns and figures. Errors name the setting.
    pub fn plan(input: &GwlInput, s: &TwoPhotonSettings) -> Result<GwlJob, GwlError> {
        let lat = input.layout.lattice;
        let block = block_size(lat.kind, lat.pitch, s)?;
        let height_um = input.height * UM;
        let outline: Vec<[f64; 2]> = match input.outline {
            OutlinePolygon::Rectangle { width, depth, .. } => {
                let (x, y) = (width / 2.0 * UM, depth / 2.0 * UM);
                vec![[-x, -y], [x, -y], [x, y], [-x, y]]
            }
            OutlinePolygon::Circle { vertices, .. } => {
                vertices.iter().map(|p| [p[0] * UM, p[1] * UM]).collect()
            }
        };
        let hex = lat.kind == Lattice::Hexagonal;
        let hole: Vec<[f64; 2]> = lat
            .polygon_offsets(lat.hole)
            .iter()
            .map(|p| [p[0] * UM, p[1] * UM])
            .collect();
        let hole_half_h = hole.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        let geo = Geometry {
            layout: input.layout,
            outline,
            hole,
            hole_half_h,
            w: lat.pitch * UM,
            s: lat.row_spacing() * UM,
            origin: [lat.origin[0] * UM, lat.origin[1] * UM],
            hex,
        };
        // Seams: through hole centres (x: w/4 off the centres on the hexagonal lattice).
        let seam_x = geo.origin[0] + if geo.hex { geo.w / 4.0 } else { 0.0 };
        let period_y = if geo.hex { 2.0 * geo.s } else { geo.w };
        let (xmin, xmax, ymin, ymax) = geo.outline.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p[0]), b.max(p[0]), c.min(p[1]), d.max(p[1])),
        );
        // Anchor the grid on the seam line just outside the outline's low edge (any seam
        // line of the lattice will do), so the first blocks cover the edge, not a sliver.
        let ia0 = ((xmin - seam_x) / geo.w).floor() as i64;
        let rows_per_period = if geo.hex { 2 } else { 1 };
        let ja0 = ((ymin - geo.origin[1]) / period_y).floor() as i64 * rows_per_period;
        let x_ref = seam_x + ia0 as f64 * geo.w;
        let y_ref = geo.origin[1] + ja0 as f64 * geo.s;
        let cols_per_block = (block[0] / geo.w).round() as i64;
        let rows_per_block = (block[1] / geo.s).round() as i64;
        let shift = [
            if geo.hex { geo.w / 4.0 } else { 0.0 } + block[0] / 2.0,
            block[1] / 2.0,
        ];
        let r_local = [
            -block[0] / 2.0 - s.overlap_um / 2.0,
            block[0] / 2.0 + s.overlap_um / 2.0,
            -block[1] / 2.0 - s.overlap_um / 2.0,
            block[1] / 2.0 + s.overlap_um / 2.0,
        ];
        let (kx0, ky0) = (0i64, 0i64);
        let kx1 = ((xmax - x_ref) / block[0]).ceil() as i64;
        let ky1 = ((ymax - y_ref) / block[1]).ceil() as i64;
        let half_ov = s.overlap_um / 2.0;
        let mut visits = Vec::new();
        let mut files: Vec<(String, Pattern, f64)> = Vec::new();
        let mut interior_file: Option<usize> = None;
        let zs = slices(height_um, s.slice_um);
        let visit_length = |p: &Pattern| (0..zs.len()).map(|k| p.slice_length(k)).sum::<f64>();
        let mut interior_blocks = 0u64;
        // Edge blocks with identical patterns (a rectangle's sides) share a file too.
        let mut edge_files = Dedupe::default();
        let mut edge_count = 0usize;
        for (row, ky) in (ky0..ky1).enumerate() {
            let cols: Vec<i64> = if row % 2 == 0 {
                (kx0..kx1).collect()
            } else {
                (kx0..kx1).rev().collect()
            };
            for kx in cols {
                let x0 = x_ref + kx as f64 * block[0];
                let y0 = y_ref + ky as f64 * block[1];
                let r = [
                    x0 - half_ov,
                    x0 + block[0] + half_ov,
                    y0 - half_ov,
                    y0 + block[1] + half_ov,
                ];
                let centre = [x0 + block[0] / 2.0, y0 + block[1] / 2.0];
                let frame = Frame {
                    r_abs: r,
                    r_local,
                    centre,
                    anchor: (ia0 + kx * cols_per_block, ja0 + ky * rows_per_block),
                    shift,
                };
                // Skip blocks that miss the outline.
                let meets = (0..geo.outline.len()).any(|k| {
                    clip_segment(geo.outline[k], geo.outline[(k + 1) % geo.outline.len()], r)
                        .is_some()
                }) || x_range(&geo.outline, centre[1])
                    .is_some_and(|(a, b)| a <= centre[0] && centre[0] <= b);
                if !meets {
                    continue;
                }
                let file = if geo.is_interior(r) {
                    interior_blocks += 1;
                    match interior_file {
                        Some(f) => f,
                        None => {
                            let p = geo.pattern(&frame, s.hatch_um);
                            let len = visit_length(&p);
                            files.push(("block_interior.gwl".into(), p, len));
                            interior_file = Some(files.len() - 1);
                            edge_files
                                .insert(files[files.len() - 1].1.quantized(), files.len() - 1);
                            files.len() - 1
                        }
                    }
                } else {
                    let p = geo.pattern(&frame, s.hatch_um);
                    let key = p.quantized();
                    match edge_files.find(&key) {
                        Some(f) => f,
                        None => {
                            let len = visit_length(&p);
                            files.push((format!("block_{edge_count}.gwl"), p, len));
                            edge_count += 1;
                            edge_files.insert(key, files.len() - 1);
                            files.len() - 1
                        }
                    }
                };
                visits.push(Visit { at: centre, file });
            }
        }
        let path: f64 = visits.iter().map(|v| files[v.file].2).sum();
        let stats = GwlStats {
            blocks: visits.len() as u64,
            interior_blocks,
            block_files: files.len() as u64,
            block_um: block,
            slices: zs.len() as u64,
            slice_um: if zs.len() > 1 { zs[1] - zs[0] } else { 0.0 },
            path_length_um: path,
            write_time_s: path / s.scan_speed_um_s + visits.len() as f64 * s.stage_move_s,
        };
        Ok(GwlJob {
            name: input.name.to_string(),
            settings: *s,
            visits,
            files,
            slices: zs,
            stats,
        })
    }

    /// The job's figures.
    pub fn stats(&self) -> GwlStats {
        self.stats
    }

    /// Every file of the job, `gwl/job.gwl` first, each with its writer.
    pub fn files(&self) -> Vec<JobFile<'_>> {
        let mut v = vec![JobFile {
            path: "gwl/job.gwl".into(),
            job: self,
            which: None,
        }];
        for (i, (name, _, _)) in self.files.iter().enumerate() {
            v.push(JobFile {
                path: format!("gwl/{name}"),
                job: self,
                which: Some(i),
            });
        }
        v
    }

    fn write_job<W: Write>(&self, out: W) -> Result<(), GwlError> {
        let mut o = std::io::BufWriter::new(out);
        let s = &self.settings;
        let st = &self.stats;
        writeln!(o, "% soller two-photon job: {}", self.name)?;
        writeln!(
            o,
            "% units: µm, µm/s; stage moves absolute, block coordinates relative to the stage"
        )?;
        writeln!(
            o,
            "% {} blocks of {:.4} × {:.4} µm (+{} µm overlap), {} interior blocks share block_interior.gwl",
            st.blocks, st.block_um[0], st.block_um[1], s.overlap_um, st.interior_blocks
        )?;
        writeln!(
            o,
            "% {} slices of {:.4} µm, hatch {} µm; path {:.1} µm; estimated write time {:.1} s",
            st.slices, st.slice_um, s.hatch_um, st.path_length_um, st.write_time_s
        )?;
        writeln!(
            o,
            "{}",
            match s.scan_mode {
                ScanMode::Galvo => "GalvoScanMode",
                ScanMode::Piezo => "PiezoScanMode",
            }
        )?;
        writeln!(o, "ContinuousMode")?;
        writeln!(o, "PowerScaling 1.0")?;
        writeln!(o, "LaserPower {}", s.laser_power)?;
        writeln!(o, "ScanSpeed {}", s.scan_speed_um_s)?;
        writeln!(o, "FindInterfaceAt {}", s.find_interface_at_um)?;
        for v in &self.visits {
            writeln!(o, "StageGotoX {:.4}", v.at[0])?;
            writeln!(o, "StageGotoY {:.4}", v.at[1])?;
            writeln!(o, "include {}", self.files[v.file].0)?;
        }
        o.flush()?;
        Ok(())
    }

    fn write_block<W: Write>(&self, i: usize, out: W) -> Result<(), GwlError> {
        let mut o = std::io::BufWriter::with_capacity(1 << 16, out);
        let (name, pat, _) = &self.files[i];
        writeln!(
            o,
            "% {name}: coordinates in µm relative to the stage position"
        )?;
        // The points are the same on every slice: format "x y " once, then copy it with
        // each slice's z.
        let render = |lines: &[Polyline]| -> (Vec<u8>, Vec<(usize, usize)>) {
            let mut text = Vec::new();
            let mut spans = Vec::new();
            for l in lines {
                let start = spans.len();
                for p in l {
                    let a = text.len();
                    // Writing into a Vec cannot fail.
                    let _ = write!(text, "{:.4} {:.4} ", p[0], p[1]);
                    spans.push((a, text.len()));
                }
                spans.push((start, usize::MAX)); // end of a trajectory
            }
            (text, spans)
        };
        let families = [
            render(&pat.contours),
            render(&pat.hatch_x),
            render(&pat.hatch_y),
        ];
        for (k, &z) in self.slices.iter().enumerate() {
            writeln!(o, "% slice {k} z = {z:.4}")?;
            let zs = format!("{z:.4}\n");
            for &f in pat.order(k) {
                let (text, spans) = &families[f];
                for &(a, b) in spans {
                    if b == usize::MAX {
                        o.write_all(b"Write\n")?;
                    } else {
                        o.write_all(&text[a..b])?;
                        o.write_all(zs.as_bytes())?;
                    }
                }
            }
        }
        o.flush()?;
        Ok(())
    }
}

pub use crate::fab::{Estimate, estimate};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complement_leaves_the_walls() {
        let mut h = vec![(3.0, 4.0), (1.0, 2.0)];
        let c = complement(0.0, 5.0, &mut h, 1e-9);
        // Each span says whether it ends at a hole or at the line's limits.
        assert_eq!(
            c,
            vec![
                (0.0, 1.0, false, true),
                (2.0, 3.0, true, true),
                (4.0, 5.0, true, false)
            ]
        );
    }

    #[test]
    fn slices_end_at_the_top() {
        let z = slices(6.0, 0.3);
        assert_eq!(z.len(), 21);
        assert_eq!(z[0], 0.0);
        assert!((z[20] - 6.0).abs() < 1e-12);
        let z = slices(1.0, 0.3);
        assert_eq!(z.len(), 5);
        assert!(z.windows(2).all(|p| p[1] - p[0] <= 0.3 + 1e-12));
    }

    #[test]
    fn blocks_hold_whole_periods_and_fit_the_field() {
        let s = TwoPhotonSettings::default();
        let b = block_size(Lattice::Square, 0.02, &s).unwrap();
        assert_eq!(b, [280.0, 280.0]);
        assert!(b[0] + s.overlap_um <= s.field_um);
        let b = block_size(Lattice::Hexagonal, 0.02, &s).unwrap();
        assert!((b[1] - 8.0 * 20.0 * 3f64.sqrt()).abs() < 1e-9);
        assert!(block_size(Lattice::Square, 0.4, &s).is_err());
    }
}
