//! The light-transport matrix T: one row per measurement, one column per image pixel.
//!
//! # Model
//!
//! Measurement j collects the light that reaches its sample face `F = [f₀, f₁]` (on the outer
//! film edge) through its neck `N = [n₀, n₁]` (on the sensing boundary). A point of the
//! sensing area sends light to F through N exactly when it lies in the **wedge**: beyond the
//! neck, between the two crossed lines `f₀ → n₁` and `f₁ → n₀` (at depth δ inside the sensing
//! area the wedge spans `[n₀ + (n₀ − f₁)·δ/h, n₁ + (n₁ − f₀)·δ/h]` along the edge). The wedge
//! is convex: the quadrilateral `n₀, n₁, n₁ + D·(n₁ − f₀), n₀ + D·(n₀ − f₁)` (D large) clipped
//! to the sensing square.
//!
//! `T[j, p] = overlap(wedge_j, pixel_p) · exp(−μ·r)`, with overlap the area of wedge ∩ pixel
//! as a fraction of the pixel's area (in [0, 1]) and r the distance from the pixel centre to
//! the neck centre (mm). Overlaps below [`MIN_OVERLAP`] (rounding noise on pixel edges that
//! the wedge only touches) are dropped.
//!
//! # Overlap: exact and deterministic
//!
//! The overlap is computed exactly (up to rounding) by convex polygon clipping
//! (Sutherland–Hodgman against axis-aligned half-planes, on fixed-size stack polygons):
//! the wedge is clipped to each pixel row's strip, then the strip piece to each pixel of the
//! columns it spans, and the area taken by the shoelace formula relative to the first vertex.
//! Only the pixels a wedge can touch are visited, so the cost is O(non-zeros). Rows are
//! computed in parallel and collected in row order, with the same floating-point operations
//! whatever the thread count, so the matrix is bit-for-bit deterministic.
//!
//! # Pixel grid
//!
//! N × N square pixels of side Δ = A/N over the sensing area. Pixel index `p = r·N + c`
//! (0-based; the Matrix Market column is p + 1): row r = 0 at the top (y = +A/2), column c = 0
//! at the left (x = −A/2), as an image is stored. Pixel (r, c) covers
//! `x ∈ [−A/2 + c·Δ, −A/2 + (c+1)·Δ]`, `y ∈ [A/2 − (r+1)·Δ, A/2 − r·Δ]`.

use std::io::Write;

use rayon::prelude::*;
use serde_json::{Value, json};

use super::cut::{P2, signed_area};
use super::design::Lc;
use super::fibres::Measurement;

/// Overlap fractions below this are dropped (rounding noise where a wedge side runs along a
/// pixel edge; real overlaps of this size would be 1e-13 of a pixel).
pub const MIN_OVERLAP: f64 = 1e-13;

/// The default image grid (pixels per side).
pub const DEFAULT_PIXELS: usize = 64;

/// Largest pixel grid accepted (pixels per side).
pub const MAX_PIXELS: usize = 2048;

/// A convex polygon with at most 16 vertices, on the stack.
#[derive(Clone, Copy)]
struct Poly {
    n: usize,
    v: [P2; 16],
}

impl Poly {
    fn new(pts: &[P2]) -> Poly {
        let mut p = Poly {
            n: 0,
            v: [[0.0; 2]; 16],
        };
        for &q in pts.iter().take(16) {
            p.v[p.n] = q;
            p.n += 1;
        }
        p
    }

    fn pts(&self) -> &[P2] {
        &self.v[..self.n]
    }

    /// Keeps the part with `sign·(x[axis] − bound) ≤ 0` (sign = 1: x ≤ bound; −1: x ≥ bound).
    fn clip(&self, axis: usize, bound: f64, sign: f64) -> Poly {
        let mut out = Poly {
            n: 0,
            v: [[0.0; 2]; 16],
        };
        if self.n == 0 {
            return out;
        }
        let inside = |p: &P2| sign * (p[axis] - bound) <= 0.0;
        let other = 1 - axis;
        for i in 0..self.n {
            let a = self.v[i];
            let b = self.v[(i + 1) % self.n];
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                let mut q = [0.0; 2];
                q[axis] = bound;
                q[other] = a[other] + t * (b[other] - a[other]);
                out.push(q);
            }
        }
        out
    }

    fn push(&mut self, p: P2) {
        if self.n < 16 {
            self.v[self.n] = p;
            self.n += 1;
        }
    }

    fn area(&self) -> f64 {
        signed_area(self.pts()).abs()
    }

    fn range(&self, axis: usize) -> (f64, f64) {
        self.pts()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[axis]), hi.max(p[axis]))
            })
    }
}

/// The wedge of a measurement clipped to the sensing square `[−half, half]²`, as a convex
/// counter-clockwise polygon (see the module docs). `depth` is the chamber depth h.
pub fn wedge(m: &Measurement, half: f64, depth: f64) -> Vec<P2> {
    wedge_poly(m, half, depth).pts().to_vec()
}

fn wedge_poly(m: &Measurement, half: f64, depth: f64) -> Poly {
    let [f0, f1] = m.sample_face;
    let [n0, n1] = m.neck;
    let reach = 3.0 * (2.0 * half + 2.0 * depth) / depth;
    let a = [n1[0] - f0[0], n1[1] - f0[1]];
    let b = [n0[0] - f1[0], n0[1] - f1[1]];
    let mut quad = vec![
        n0,
        n1,
        [n1[0] + reach * a[0], n1[1] + reach * a[1]],
        [n0[0] + reach * b[0], n0[1] + reach * b[1]],
    ];
    if signed_area(&quad) < 0.0 {
        quad.reverse();
    }
    Poly::new(&quad)
        .clip(0, half, 1.0)
        .clip(0, -half, -1.0)
        .clip(1, half, 1.0)
        .clip(1, -half, -1.0)
}

/// The transport matrix in compressed-row form.
#[derive(Debug, Clone, PartialEq)]
pub struct Transport {
    /// Pixels per side N.
    pub pixels: usize,
    /// Pixel side Δ, mm.
    pub pixel_size: f64,
    /// Number of rows (measurements).
    pub rows: usize,
    /// Row `j`'s entries are `row_ptr[j]..row_ptr[j + 1]`.
    pub row_ptr: Vec<usize>,
    /// Column (pixel index, 0-based) of each entry, increasing within a row.
    pub col: Vec<u32>,
    /// Value of each entry.
    pub val: Vec<f64>,
}

impl Transport {
    /// Columns: N².
    pub fn cols(&self) -> usize {
        self.pixels * self.pixels
    }

    /// Non-zero entries.
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Row `j` as (columns, values); empty when `j` is out of range.
    pub fn row(&self, j: usize) -> (&[u32], &[f64]) {
        match (self.row_ptr.get(j), self.row_ptr.get(j + 1)) {
            (Some(&a), Some(&b)) => (&self.col[a..b], &self.val[a..b]),
            _ => (&[], &[]),
        }
    }

    /// Sum of each row.
    pub fn row_sums(&self) -> Vec<f64> {
        (0..self.rows).map(|j| self.row(j).1.iter().sum()).collect()
    }
}

/// Centre of pixel `(r, c)` of an N-grid over `[−half, half]²`.
pub fn pixel_centre(r: usize, c: usize, half: f64, delta: f64) -> P2 {
    [
        -half + (c as f64 + 0.5) * delta,
        half - (r as f64 + 0.5) * delta,
    ]
}

fn row_entries(m: &Measurement, lc: &Lc, n: usize) -> (Vec<u32>, Vec<f64>) {
    let half = lc.sensing_side / 2.0;
    let delta = lc.sensing_side / n as f64;
    let pixel_area = delta * delta;
    let mu = lc.attenuation_per_mm;
    let w = wedge_poly(m, half, lc.chamber_depth);
    let mut cols = Vec::new();
    let mut vals = Vec::new();
    if w.n < 3 || n == 0 {
        return (cols, vals);
    }
    let cell = |x: f64| (x.max(0.0) / delta).floor().min((n - 1) as f64) as usize;
    let (ylo, yhi) = w.range(1);
    let (r0, r1) = (cell(half - yhi), cell(half - ylo));
    for r in r0..=r1 {
        let top = half - r as f64 * delta;
        let bottom = half - (r + 1) as f64 * delta;
        let strip = w.clip(1, top, 1.0).clip(1, bottom, -1.0);
        if strip.n < 3 {
            continue;
        }
        let (xlo, xhi) = strip.range(0);
        let (c0, c1) = (cell(xlo + half), cell(xhi + half));
        for c in c0..=c1 {
            let left = -half + c as f64 * delta;
            let right = -half + (c + 1) as f64 * delta;
            let piece = strip.clip(0, left, -1.0).clip(0, right, 1.0);
            if piece.n < 3 {
                continue;
            }
            let overlap = piece.area() / pixel_area;
            if overlap < MIN_OVERLAP {
                continue;
            }
            let pc = pixel_centre(r, c, half, delta);
            let dist = (pc[0] - m.neck_centre[0]).hypot(pc[1] - m.neck_centre[1]);
            cols.push((r * n + c) as u32);
            vals.push(overlap.min(1.0) * (-mu * dist).exp());
        }
    }
    (cols, vals)
}

/// Computes T for a `pixels × pixels` grid (rows in parallel, deterministic). A grid of 0
/// pixels gives a matrix without columns.
pub fn transport(lc: &Lc, ms: &[Measurement], pixels: usize) -> Transport {
    let rows: Vec<(Vec<u32>, Vec<f64>)> =
        ms.par_iter().map(|m| row_entries(m, lc, pixels)).collect();
    let nnz = rows.iter().map(|r| r.0.len()).sum();
    let mut row_ptr = Vec::with_capacity(ms.len() + 1);
    let mut col = Vec::with_capacity(nnz);
    let mut val = Vec::with_capacity(nnz);
    row_ptr.push(0);
    for (c, v) in rows {
        col.extend_from_slice(&c);
        val.extend_from_slice(&v);
        row_ptr.push(col.len());
    }
    Transport {
        pixels,
        pixel_size: lc.sensing_side / pixels as f64,
        rows: ms.len(),
        row_ptr,
        col,
        val,
    }
}

/// T of the film `lc` itself (its cut sheet and fibre measurements), as `soller lc` writes
/// `transport.mtx`.
pub fn film_transport(lc: &Lc, pixels: usize) -> Transport {
    let sheet = super::cut::Sheet::new(lc);
    transport(lc, &super::fibres::measurements(lc, &sheet), pixels)
}

/// Writes T as Matrix Market (coordinate, real, general; 1-based indices, entries in row
/// order, values as shortest round-trip decimals in exponent form).
pub fn write_mtx<W: Write>(t: &Transport, lc: &Lc, out: &mut W) -> std::io::Result<()> {
    writeln!(out, "%%MatrixMarket matrix coordinate real general")?;
    writeln!(
        out,
        "% soller {}: LC light-transport matrix T, {} measurements x {}x{} pixels",
        env!("CARGO_PKG_VERSION"),
        t.rows,
        t.pixels,
        t.pixels
    )?;
    writeln!(
        out,
        "% row i = measurement i-1 (fibres.csv row); column j = pixel j-1 = r*N + c, r = 0 at the top (y = +A/2), c = 0 at the left (x = -A/2)"
    )?;
    writeln!(
        out,
        "% value = (area of wedge intersect pixel / pixel area) * exp(-mu * r), r = pixel centre to neck centre (mm), mu = {} /mm, pixel {} mm",
        lc.attenuation_per_mm, t.pixel_size
    )?;
    writeln!(out, "{} {} {}", t.rows, t.cols(), t.nnz())?;
    let mut line = String::with_capacity(64);
    for j in 0..t.rows {
        let (cols, vals) = t.row(j);
        for (c, v) in cols.iter().zip(vals) {
            use std::fmt::Write as _;
            line.clear();
            let _ = writeln!(line, "{} {} {:e}", j + 1, c + 1, v);
            out.write_all(line.as_bytes())?;
        }
    }
    Ok(())
}

/// `transport.json`: shape, non-zeros, conventions and row sums.
pub fn header_json(t: &Transport, lc: &Lc) -> Value {
    json!({
        "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
        "file": "transport.mtx",
        "format": "Matrix Market, coordinate real general, 1-based",
        "shape": [t.rows, t.cols()],
        "nnz": t.nnz(),
        "pixels": t.pixels,
        "pixel_size_mm": t.pixel_size,
        "sensing_side_mm": lc.sensing_side,
        "attenuation_per_mm": lc.attenuation_per_mm,
        "rows": "measurements, in the order of fibres.csv",
        "columns": "pixel r*N + c (0-based; +1 in the file); r = 0 at the top (y = +A/2), c = 0 at the left (x = -A/2); pixel (r, c) covers x in [-A/2 + c*d, -A/2 + (c+1)*d], y in [A/2 - (r+1)*d, A/2 - r*d]",
        "weight": "overlap * exp(-mu * r): overlap = area(wedge ∩ pixel) / pixel area, r = distance from the pixel centre to the neck centre (mm)",
        "overlap_method": "exact convex polygon clipping (Sutherland-Hodgman) of the wedge against each pixel square, shoelace area",
        "dropped_below_overlap": MIN_OVERLAP,
        "row_sums": t.row_sums(),
    })
}
