//! The cells of the mask and the arrays that instance them: `HOLE`, `WALL` and the gap
//! triangles of hexagonal rows, one AREF family per hole run, and the checks that put every
//! coordinate on the 1 nm grid of i32 nanometres.
//!
//! [`GdsPlan::new`] resolves the whole layout here (the frame and the marks come from their
//! own modules); a cell holds convex polygons only, cut into fans below
//! [`MAX_POLYGON_VERTICES`] vertices.

use super::frame::frame;
use super::marks::{ascii_name, marks};
use super::records::timestamp;
use super::{GdsError, GdsInput, GdsOptions, GdsPlan, LayerSpec, MAX_POLYGON_VERTICES, NM_PER_MM};
use crate::geometry::outline::OutlinePolygon;
use crate::geometry::runs::HoleRuns;
use crate::model::{InputError, Lattice};

/// An array of a cell: `cols × rows` instances at `origin + c·(col_step, 0) + r·(0, row_step)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Array {
    pub(super) cell: usize,
    pub(super) origin: [f64; 2],
    pub(super) col_step: f64,
    pub(super) cols: u64,
    pub(super) row_step: f64,
    pub(super) rows: u64,
}

#[derive(Debug, Clone)]
pub(super) struct Poly {
    pub(super) layer: LayerSpec,
    pub(super) pts: Vec<[i32; 2]>,
}

#[derive(Debug, Clone, Default)]
pub(super) struct Cell {
    pub(super) name: String,
    pub(super) polys: Vec<Poly>,
    pub(super) arrays: Vec<Array>,
}

pub(super) const HOLE: usize = 0;
pub(super) const WALL: usize = 1;
pub(super) const GAP_UP: usize = 2;
pub(super) const GAP_DN: usize = 3;

pub(super) fn nm(v: f64) -> f64 {
    v * NM_PER_MM
}

pub(super) fn to_i32(field: &str, mm: f64) -> Result<i32, InputError> {
    let v = nm(mm).round();
    if v.is_finite() && v.abs() <= f64::from(i32::MAX) {
        Ok(v as i32)
    } else {
        Err(InputError::new(
            field,
            crate::units::format_length(mm),
            "does not fit the GDSII i32 coordinates at the 1 nm database unit (|x| ≤ 2147.48 mm)",
        ))
    }
}

pub(super) fn round_pts(field: &str, pts: &[[f64; 2]]) -> Result<Vec<[i32; 2]>, InputError> {
    let mut out: Vec<[i32; 2]> = Vec::with_capacity(pts.len());
    for p in pts {
        let q = [to_i32(field, p[0])?, to_i32(field, p[1])?];
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    Ok(out)
}

/// Twice the signed area of an integer polygon.
fn area2(p: &[[i32; 2]]) -> i128 {
    (0..p.len())
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            i128::from(a[0]) * i128::from(b[1]) - i128::from(b[0]) * i128::from(a[1])
        })
        .sum()
}

impl Cell {
    pub(super) fn named(name: &str) -> Cell {
        Cell {
            name: name.to_string(),
            ..Cell::default()
        }
    }

    /// Adds a convex polygon (mm, relative to `reference`), cut into fans of at most
    /// [`MAX_POLYGON_VERTICES`] vertices; slivers that vanish on the 1 nm grid are dropped.
    pub(super) fn add_convex(
        &mut self,
        layer: LayerSpec,
        pts: &[[f64; 2]],
        reference: [f64; 2],
    ) -> Result<(), InputError> {
        let local: Vec<[f64; 2]> = pts
            .iter()
            .map(|p| [p[0] - reference[0], p[1] - reference[1]])
            .collect();
        let q = round_pts("collimator.outline", &local)?;
        if q.len() < 3 || area2(&q) == 0 {
            return Ok(());
        }
        if q.len() <= MAX_POLYGON_VERTICES {
            self.polys.push(Poly { layer, pts: q });
            return Ok(());
        }
        let step = MAX_POLYGON_VERTICES - 2;
        let mut k = 1;
        while k + 1 < q.len() {
            let end = (k + step).min(q.len() - 1);
            let mut fan = vec![q[0]];
            fan.extend_from_slice(&q[k..=end]);
            self.polys.push(Poly { layer, pts: fan });
            k = end;
        }
        Ok(())
    }
}

impl GdsPlan {
    /// Resolves the layout: every cell, array and polygon, all coordinates checked.
    pub fn new(input: &GdsInput, opts: &GdsOptions) -> Result<GdsPlan, GdsError> {
        let layout = input.layout;
        let lat = layout.lattice;
        let runs = HoleRuns::from_layout(layout);
        let (w, a, g) = (lat.pitch, lat.hole, input.wall);
        for (field, v) in [("collimator.wall", g), ("collimator.pitch", a)] {
            if nm(v) < 2.0 {
                return Err(InputError::new(
                    field,
                    crate::units::format_length(v),
                    "the GDSII database unit is 1 nm: walls and holes must be at least 2 nm",
                )
                .into());
            }
        }
        // Every placed cell must lie inside the outline polygon for the walls layer to be the
        // outline less the holes: the border must cover the cell's reach beyond its hole.
        let reach = match lat.kind {
            Lattice::Square => g / std::f64::consts::SQRT_2,
            Lattice::Hexagonal => g / 3f64.sqrt(),
        };
        let sagitta = match input.outline {
            OutlinePolygon::Circle { sagitta, .. } => *sagitta,
            OutlinePolygon::Rectangle { .. } => 0.0,
        };
        if input.border < reach + sagitta {
            return Err(InputError::new(
                "collimator.border",
                crate::units::format_length(input.border),
                format!(
                    "the GDSII walls layer needs every cell inside the outline: the border must be at least {} (cell corner beyond its hole{})",
                    crate::units::format_length(reach + sagitta),
                    if sagitta > 0.0 { " plus the outline's sagitta" } else { "" }
                ),
            )
            .into());
        }
        let outline = outline_points(input.outline);
        let extent = outline
            .iter()
            .map(|p| p[0].abs().max(p[1].abs()))
            .fold(0.0, f64::max)
            + 2.0 * w;
        to_i32("collimator.outline", extent)?;

        let layers = opts.layers;
        let mut cells: Vec<Cell> = ["HOLE", "WALL", "GAP_UP", "GAP_DN"]
            .iter()
            .map(|n| Cell::named(n))
            .collect();
        let hole = lat.polygon_offsets(a);
        let cellp = lat.polygon_offsets(w);
        cells[HOLE].add_convex(layers.holes, &hole, [0.0, 0.0])?;
        let sides = hole.len();
        for k in 0..sides {
            let k1 = (k + 1) % sides;
            let trap = [hole[k], cellp[k], cellp[k1], hole[k1]];
            cells[WALL].add_convex(layers.walls, &trap, [0.0, 0.0])?;
        }
        let r = w / 3f64.sqrt();
        if lat.kind == Lattice::Hexagonal {
            cells[GAP_UP].add_convex(
                layers.walls,
                &[[0.0, -r], [w, -r], [w / 2.0, -r / 2.0]],
                [0.0, 0.0],
            )?;
            cells[GAP_DN].add_convex(
                layers.walls,
                &[[w / 2.0, r / 2.0], [w, r], [0.0, r]],
                [0.0, 0.0],
            )?;
        }

        let mut top = Cell::named("COLLIMATOR");
        let row_step = runs.row_step();
        for arr in &runs.arrays {
            for cell in [HOLE, WALL] {
                top.arrays.push(Array {
                    cell,
                    origin: runs.origin(arr),
                    col_step: w,
                    cols: arr.cols,
                    row_step,
                    rows: arr.rows,
                });
            }
        }
        frame(
            &lat,
            layout,
            input.outline,
            &outline,
            layers.walls,
            &mut cells,
            &mut top,
        )?;
        top.add_convex(layers.outline, &outline, [0.0, 0.0])?;
        let label = marks(input, opts, &mut top)?;
        cells.push(top);
        Ok(GdsPlan {
            libname: ascii_name(input.name),
            timestamp: timestamp(opts.timestamp),
            cells,
            holes: runs.holes,
            label,
        })
    }
}

fn outline_points(o: &OutlinePolygon) -> Vec<[f64; 2]> {
    match o {
        OutlinePolygon::Rectangle { width, depth, .. } => {
            let (x, y) = (width / 2.0, depth / 2.0);
            vec![[-x, -y], [x, -y], [x, y], [-x, y]]
        }
        OutlinePolygon::Circle { vertices, .. } => vertices.clone(),
    }
}
