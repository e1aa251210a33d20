//! The fibre layout and the sampled lines: one [`Measurement`] per fibre sample.
//!
//! # Model
//!
//! The N_f fibres of an aperture are butt-coupled side by side along its chamber base, centred
//! on the aperture: fibre f's centre is at `u_i + (f − (N_f − 1)/2)·d_f` on the outer film edge.
//! Each fibre face is read as s_f samples; sample q is the q-th of s_f equal parts of the face
//! (width d_f/s_f, in tangent order), so with s_f = 1 the sample is the whole fibre face.
//!
//! Measurement j integrates the light that reaches its sample face through the neck: a
//! *wedge* (see [`super::transport`]). Its centre line, from the sample-face centre through
//! the neck centre, is the **sampled line**. It enters the sensing area at the neck centre and
//! leaves it at `exit`.
//!
//! # Radon coordinates
//!
//! In image coordinates (mm, origin at the centre of the sensing area, x right, y up — the
//! film frame) the sampled line is `{x : x·cos θ + y·sin θ = s}` with θ ∈ [0°, 180°) and s
//! signed: θ is the direction of the line's normal `(cos θ, sin θ)`. A fan of lines through
//! one neck samples a curve of Radon space, not a column: the apertures sample Radon space
//! as fans.
//!
//! # Order
//!
//! Rows are numbered `j = ((k·N_a + i)·N_f + f)·s_f + q` (edge k, aperture i, fibre f, sample
//! q). Rotating the sheet by 90° maps measurement j onto measurement `j + N_a·N_f·s_f`
//! (mod the total).

use serde_json::{Value, json};

use super::cut::{EDGE_NAMES, P2, Sheet, to_film};
use super::design::Lc;

/// One measurement: a fibre sample and its sampled line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Row of the transport matrix (0-based).
    pub row: usize,
    /// Edge k (0 bottom, 1 right, 2 top, 3 left).
    pub edge: usize,
    /// Aperture index i along the edge.
    pub aperture: usize,
    /// Fibre index f within the aperture.
    pub fibre: usize,
    /// Sample index q within the fibre.
    pub sample: usize,
    /// Centre of the fibre face, on the outer film edge, mm.
    pub fibre_centre: P2,
    /// The sample's part of the fibre face (end points in tangent order), mm.
    pub sample_face: [P2; 2],
    /// Centre of the sample's face, mm.
    pub sample_centre: P2,
    /// Neck end points (tangent order), mm.
    pub neck: [P2; 2],
    /// Centre of the neck, mm; also where the sampled line enters the sensing area.
    pub neck_centre: P2,
    /// Unit direction of the sampled line, from the sample through the neck into the image.
    pub direction: P2,
    /// Radon angle θ of the line's normal, degrees in [0, 180).
    pub theta_deg: f64,
    /// Radon offset s = x·cos θ + y·sin θ, mm.
    pub s_mm: f64,
    /// Where the line enters the sensing area (= the neck centre), mm.
    pub entry: P2,
    /// Where the line leaves the sensing area, mm.
    pub exit: P2,
    /// Length of the line inside the sensing area, mm.
    pub chord_mm: f64,
}

/// Where a ray from `p` (on or inside the square `[−half, half]²`) along unit `d` leaves it.
pub fn exit_point(p: P2, d: P2, half: f64) -> (P2, f64) {
    let mut t = f64::INFINITY;
    for a in 0..2 {
        if d[a] > 0.0 {
            t = t.min((half - p[a]) / d[a]);
        } else if d[a] < 0.0 {
            t = t.min((-half - p[a]) / d[a]);
        }
    }
    let t = if t.is_finite() { t.max(0.0) } else { 0.0 };
    let mut q = [p[0] + t * d[0], p[1] + t * d[1]];
    for v in &mut q {
        *v = v.clamp(-half, half);
    }
    (q, t)
}

/// Radon parameters (θ in degrees in [0, 180), s in mm) of the line through `p` along unit `d`.
pub fn radon(p: P2, d: P2) -> (f64, f64) {
    // Normal (−d_y, d_x); flip it into the half-plane θ ∈ [0°, 180°).
    let mut n = [-d[1], d[0]];
    if n[1] < 0.0 || (n[1] == 0.0 && n[0] < 0.0) {
        n = [-n[0], -n[1]];
    }
    // `+ 0.0` turns −0° into 0°.
    let mut theta = n[1].atan2(n[0]).to_degrees() + 0.0;
    if theta >= 180.0 {
        theta -= 180.0;
        n = [-n[0], -n[1]];
    }
    (theta, n[0] * p[0] + n[1] * p[1])
}

/// Every measurement of the film, in row order.
pub fn measurements(lc: &Lc, sheet: &Sheet) -> Vec<Measurement> {
    let half = lc.sensing_side / 2.0;
    let outer = half + lc.chamber_depth;
    let nf = lc.fibres_per_aperture;
    let ns = lc.samples_per_fibre;
    let df = lc.fibre_diameter;
    let ds = df / ns as f64;
    let mut out = Vec::with_capacity(lc.measurements());
    for ap in &sheet.apertures {
        let k = ap.edge;
        for f in 0..nf {
            let uf = ap.u + (f as f64 - (nf as f64 - 1.0) / 2.0) * df;
            for q in 0..ns {
                let us = uf + (q as f64 - (ns as f64 - 1.0) / 2.0) * ds;
                let sample_centre = to_film(k, us, outer);
                let nc = ap.neck_centre;
                let v = [nc[0] - sample_centre[0], nc[1] - sample_centre[1]];
                let len = v[0].hypot(v[1]);
                let d = [v[0] / len, v[1] / len];
                let (theta_deg, s_mm) = radon(nc, d);
                let (exit, chord_mm) = exit_point(nc, d, half);
                out.push(Measurement {
                    row: out.len(),
                    edge: k,
                    aperture: ap.index,
                    fibre: f,
                    sample: q,
                    fibre_centre: to_film(k, uf, outer),
                    sample_face: [
                        to_film(k, us - ds / 2.0, outer),
                        to_film(k, us + ds / 2.0, outer),
                    ],
                    sample_centre,
                    neck: ap.neck,
                    neck_centre: nc,
                    direction: d,
                    theta_deg,
                    s_mm,
                    entry: nc,
                    exit,
                    chord_mm,
                });
            }
        }
    }
    out
}

/// The header of `fibres.csv`.
pub const CSV_HEADER: &str = "row,edge,edge_name,aperture,fibre,sample,fibre_x_mm,fibre_y_mm,sample_x_mm,sample_y_mm,neck_x_mm,neck_y_mm,dir_x,dir_y,theta_deg,s_mm,entry_x_mm,entry_y_mm,exit_x_mm,exit_y_mm,chord_mm";

/// `fibres.csv`: a header line, then one line per measurement (shortest round-trip decimals).
pub fn to_csv(ms: &[Measurement]) -> String {
    let mut s = String::with_capacity(200 * (ms.len() + 1));
    s.push_str(CSV_HEADER);
    s.push('\n');
    for m in ms {
        use std::fmt::Write;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            m.row,
            m.edge,
            EDGE_NAMES[m.edge],
            m.aperture,
            m.fibre,
            m.sample,
            m.fibre_centre[0],
            m.fibre_centre[1],
            m.sample_centre[0],
            m.sample_centre[1],
            m.neck_centre[0],
            m.neck_centre[1],
            m.direction[0],
            m.direction[1],
            m.theta_deg,
            m.s_mm,
            m.entry[0],
            m.entry[1],
            m.exit[0],
            m.exit[1],
            m.chord_mm
        );
    }
    s
}

/// `fibres.json`: conventions, counts and one object per measurement.
pub fn to_json(lc: &Lc, ms: &[Measurement]) -> Value {
    let rows: Vec<Value> = ms
        .iter()
        .map(|m| {
            json!({
                "row": m.row,
                "edge": m.edge,
                "edge_name": EDGE_NAMES[m.edge],
                "aperture": m.aperture,
                "fibre": m.fibre,
                "sample": m.sample,
                "fibre_centre_mm": m.fibre_centre,
                "sample_centre_mm": m.sample_centre,
                "neck_centre_mm": m.neck_centre,
                "direction": m.direction,
                "theta_deg": m.theta_deg,
                "s_mm": m.s_mm,
                "entry_mm": m.entry,
                "exit_mm": m.exit,
                "chord_mm": m.chord_mm,
            })
        })
        .collect();
    json!({
        "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
        "units": {"length": "mm", "angle": "deg"},
        "frame": "film frame: origin at the centre of the sensing area, x right, y up (mm); edges 0 bottom (-y), 1 right (+x), 2 top (+y), 3 left (-x); apertures and fibres numbered along each edge's tangent (counter-clockwise around the sheet)",
        "radon": "sampled line = {(x, y): x cos(theta) + y sin(theta) = s}, theta in [0, 180) deg, s signed, in image (film-frame) coordinates",
        "row_order": "row = ((edge * apertures_per_edge + aperture) * fibres_per_aperture + fibre) * samples_per_fibre + sample",
        "counts": {
            "edges": 4,
            "apertures": lc.apertures(),
            "fibres": lc.fibres(),
            "measurements": ms.len(),
            "apertures_per_edge": lc.apertures_per_edge,
            "fibres_per_aperture": lc.fibres_per_aperture,
            "samples_per_fibre": lc.samples_per_fibre,
        },
        "fibre_diameter_mm": lc.fibre_diameter,
        "sample_width_mm": lc.fibre_diameter / lc.samples_per_fibre as f64,
        "measurements": rows,
    })
}
