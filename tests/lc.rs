//! LC edge apertures: counts, sampled lines, fan angles, symmetry and the transport matrix.
//!
//! Reference values come from the paper (128 apertures, 3456 fibres, l = 54 × 32 × 4 = 6912)
//! and from derivations written out here, independently of `soller::lc`: the chamber triangle
//! gives the allowed fan angle, a point-in-wedge test by projection through the neck gives
//! the support of each row, and the wedge's area is integrated over depth.

use std::sync::OnceLock;

use soller::design::LcFile;
use soller::lc::Lc;
use soller::lc::cut::Sheet;
use soller::lc::fibres::{Measurement, measurements};
use soller::lc::transport::{Transport, transport};

struct Fixture {
    lc: Lc,
    sheet: Sheet,
    ms: Vec<Measurement>,
    /// 64 × 64, default μ.
    t: Transport,
    /// 64 × 64, μ = 0.
    t0: Transport,
}

const N: usize = 64;

fn fx() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let lc = soller::design::resolve::resolve_lc(&LcFile::default()).unwrap();
        let sheet = Sheet::new(&lc);
        let ms = measurements(&lc, &sheet);
        let t = transport(&lc, &ms, N);
        let lossless = Lc {
            attenuation_per_mm: 0.0,
            ..lc.clone()
        };
        let t0 = transport(&lossless, &ms, N);
        Fixture {
            lc,
            sheet,
            ms,
            t,
            t0,
        }
    })
}

// ---------------------------------------------------------------------------------------
// Independent geometry (from the design's numbers and the documented frame only)
// ---------------------------------------------------------------------------------------

/// Film point → (u, v) of edge k: u along the edge's tangent, v outward (the inverse of
/// p = u·t_k + v·n_k with t_0 = (1, 0), n_0 = (0, −1), rotated by k·90°).
fn to_local(k: usize, p: [f64; 2]) -> (f64, f64) {
    let (t, n) = match k {
        0 => ([1.0, 0.0], [0.0, -1.0]),
        1 => ([0.0, 1.0], [1.0, 0.0]),
        2 => ([-1.0, 0.0], [0.0, 1.0]),
        _ => ([0.0, -1.0], [-1.0, 0.0]),
    };
    (p[0] * t[0] + p[1] * t[1], p[0] * n[0] + p[1] * n[1])
}

/// The sample face and neck of measurement (k, i, f, q) along the edge (u-intervals).
fn face_and_neck(lc: &Lc, i: usize, f: usize, q: usize) -> ([f64; 2], [f64; 2]) {
    let a = lc.sensing_side;
    let p = a / lc.apertures_per_edge as f64;
    let ui = -a / 2.0 + (i as f64 + 0.5) * p;
    let df = lc.fibre_diameter;
    let nf = lc.fibres_per_aperture as f64;
    let ns = lc.samples_per_fibre as f64;
    let uf = ui + (f as f64 - (nf - 1.0) / 2.0) * df;
    let us = uf + (q as f64 - (ns - 1.0) / 2.0) * df / ns;
    let ds = df / ns;
    (
        [us - ds / 2.0, us + ds / 2.0],
        [ui - lc.neck_width / 2.0, ui + lc.neck_width / 2.0],
    )
}

/// How far inside the wedge of measurement `m` the point `p` is (> 0 inside, < 0 outside;
/// only the sign and a small margin are used). A point at depth δ beyond the neck sees, through
/// the neck [n0, n1], the face line at u ∈ [n0 + (n0 − u)·h/δ, n1 + (n1 − u)·h/δ]; it is in the
/// wedge when that interval meets the sample face and the point is in the sensing square.
fn wedge_slack(lc: &Lc, m: &Measurement, p: [f64; 2]) -> f64 {
    let half = lc.sensing_side / 2.0;
    let h = lc.chamber_depth;
    let (face, neck) = face_and_neck(lc, m.aperture, m.fibre, m.sample);
    let (u, v) = to_local(m.edge, p);
    let square = (half - p[0].abs()).min(half - p[1].abs());
    let delta = half - v;
    let seen = if delta <= 1e-12 {
        (u - neck[0]).min(neck[1] - u)
    } else {
        let lo = neck[0] + (neck[0] - u) * h / delta;
        let hi = neck[1] + (neck[1] - u) * h / delta;
        // Overlap of [lo, hi] with the face, scaled back to the neck plane.
        (hi.min(face[1]) - lo.max(face[0])) * delta / (delta + h)
    };
    square.min(delta).min(seen)
}

fn pixel_box(lc: &Lc, n: usize, pix: usize) -> ([f64; 2], [f64; 2]) {
    let (r, c) = (pix / n, pix % n);
    let d = lc.sensing_side / n as f64;
    let half = lc.sensing_side / 2.0;
    (
        [-half + c as f64 * d, half - (r + 1) as f64 * d],
        [-half + (c + 1) as f64 * d, half - r as f64 * d],
    )
}

fn dense_row(t: &Transport, j: usize) -> Vec<f64> {
    let mut v = vec![0.0; t.cols()];
    let (c, x) = t.row(j);
    for (&c, &x) in c.iter().zip(x) {
        v[c as usize] = x;
    }
    v
}

// ---------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------

#[test]
fn default_counts_are_the_papers() {
    let f = fx();
    assert_eq!(f.sheet.apertures.len(), 4 * 32);
    for k in 0..4 {
        assert_eq!(f.sheet.apertures.iter().filter(|a| a.edge == k).count(), 32);
    }
    let mut fibres: Vec<(usize, usize, usize)> =
        f.ms.iter().map(|m| (m.edge, m.aperture, m.fibre)).collect();
    fibres.dedup();
    assert_eq!(fibres.len(), 4 * 32 * 27);
    assert_eq!(fibres.len(), 3456);
    // l = 54 × 32 × 4 (two values per fibre).
    assert_eq!(f.ms.len(), 54 * 32 * 4);
    assert_eq!(f.t.rows, 6912);
    assert_eq!(f.t.cols(), 64 * 64);
    // The fibres of an aperture sit side by side, d_f apart, filling the 6.75 mm base.
    let d = f.lc.fibre_diameter;
    for w in f.ms.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.edge == b.edge && a.aperture == b.aperture && b.fibre == a.fibre + 1 {
            let gap = (b.fibre_centre[0] - a.fibre_centre[0])
                .hypot(b.fibre_centre[1] - a.fibre_centre[1]);
            assert!((gap - d).abs() < 1e-12, "{gap}");
        }
    }
}

#[test]
fn every_sampled_line_crosses_the_sensing_area() {
    let f = fx();
    let half = f.lc.sensing_side / 2.0;
    let mut shortest = f64::INFINITY;
    for m in &f.ms {
        // Independent: clip the infinite line through the sample and the neck to the square.
        let s = m.sample_centre;
        let dir = [m.neck_centre[0] - s[0], m.neck_centre[1] - s[1]];
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for a in 0..2 {
            assert!(dir[a] != 0.0 || s[a].abs() <= half);
            if dir[a] != 0.0 {
                let (x, y) = ((-half - s[a]) / dir[a], (half - s[a]) / dir[a]);
                t0 = t0.max(x.min(y));
                t1 = t1.min(x.max(y));
            }
        }
        assert!(t1 > t0, "row {}: the line misses the sensing area", m.row);
        let len = dir[0].hypot(dir[1]);
        let chord = (t1 - t0) * len;
        shortest = shortest.min(chord);
        let entry = [s[0] + t0 * dir[0], s[1] + t0 * dir[1]];
        let exit = [s[0] + t1 * dir[0], s[1] + t1 * dir[1]];
        // It enters at the neck (t = 1) and leaves at the reported exit.
        assert!(
            (t0 - 1.0).abs() < 1e-12,
            "row {}: enters at t = {t0}",
            m.row
        );
        for a in 0..2 {
            assert!((entry[a] - m.entry[a]).abs() < 1e-9);
            assert!((exit[a] - m.exit[a]).abs() < 1e-9, "row {}", m.row);
        }
        assert!((chord - m.chord_mm).abs() < 1e-9, "row {}", m.row);
        // (θ, s) describe the same line.
        assert!((0.0..180.0).contains(&m.theta_deg), "{}", m.theta_deg);
        let n = [
            m.theta_deg.to_radians().cos(),
            m.theta_deg.to_radians().sin(),
        ];
        for p in [m.sample_centre, m.neck_centre, m.exit] {
            let r = n[0] * p[0] + n[1] * p[1] - m.s_mm;
            assert!(r.abs() < 1e-9, "row {}: {r}", m.row);
        }
    }
    // The steepest line of a corner aperture leaves through the side: with the neck 3.375 mm
    // from the corner and the extreme fibre sample 3.3125 mm off axis at the default 3 mm
    // depth, the chord is 3.375 / sin(atan(3.3125 / 3)) (it reaches the side after 3.06 mm of
    // depth, long before the far edge).
    let expect = 3.375 / (3.3125f64 / 3.0).atan().sin();
    assert!((shortest - expect).abs() < 1e-9, "{shortest} vs {expect}");
}

#[test]
fn each_fan_lies_within_its_chamber_angle() {
    let f = fx();
    let lc = &f.lc;
    let half = lc.sensing_side / 2.0;
    let p = lc.sensing_side / lc.apertures_per_edge as f64;
    let h = lc.chamber_depth;
    // The chamber triangle: apex at the neck centre, base corners u_i ± p/2 on the outer edge.
    // Its half-angle at the apex, from the triangle's vertices.
    let apex = [0.0, half];
    let corner = [p / 2.0, half + h];
    let mid = [0.0, half + h];
    let ang = |a: [f64; 2], b: [f64; 2]| {
        let (x, y) = (
            [a[0] - apex[0], a[1] - apex[1]],
            [b[0] - apex[0], b[1] - apex[1]],
        );
        ((x[0] * y[0] + x[1] * y[1]) / (x[0].hypot(x[1]) * y[0].hypot(y[1]))).acos()
    };
    let allowed = ang(corner, mid);
    // Half the 6.75 mm chamber base over the default 3 mm depth.
    assert!((allowed.to_degrees() - (3.375f64 / 3.0).atan().to_degrees()).abs() < 1e-9);
    assert!(
        allowed.to_degrees() > 45.0,
        "fans must reach ±45° for full coverage"
    );
    // The outermost sample centre sits (N_f·d_f − d_f/s_f)/2 off axis.
    let off = (lc.fibres_per_aperture as f64 * lc.fibre_diameter
        - lc.fibre_diameter / lc.samples_per_fibre as f64)
        / 2.0;
    let widest = (off / h).atan();
    for ap in &f.sheet.apertures {
        let k = ap.edge;
        // Inward normal of edge k: (0, 1) rotated by k·90°.
        let inward = [[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]][k];
        let fan: Vec<&Measurement> =
            f.ms.iter()
                .filter(|m| m.edge == k && m.aperture == ap.index)
                .collect();
        assert_eq!(fan.len(), 54);
        let mut max_dev: f64 = 0.0;
        let mut thetas = Vec::new();
        for m in &fan {
            let c = m.direction[0] * inward[0] + m.direction[1] * inward[1];
            let dev = c.clamp(-1.0, 1.0).acos();
            assert!(
                dev <= allowed + 1e-12,
                "{k}/{}: {dev} > {allowed}",
                ap.index
            );
            max_dev = max_dev.max(dev);
            thetas.push(m.theta_deg);
        }
        assert!((max_dev - widest).abs() < 1e-9, "{max_dev} vs {widest}");
        // In Radon angle: the fan's θ span (on the circle of line directions, period 180°)
        // is at most the chamber's full apex angle.
        thetas.sort_by(f64::total_cmp);
        let mut gap: f64 = 180.0 - (thetas[thetas.len() - 1] - thetas[0]);
        for w in thetas.windows(2) {
            gap = gap.max(w[1] - w[0]);
        }
        let span = 180.0 - gap;
        assert!(
            span <= 2.0 * allowed.to_degrees() + 1e-9,
            "fan spans {span}°"
        );
        assert!((span - 2.0 * widest.to_degrees()).abs() < 1e-9);
    }
}

#[test]
fn rotating_the_sheet_permutes_measurements_and_rows() {
    let f = fx();
    let total = f.ms.len();
    let quarter = total / 4;
    let rot = |p: [f64; 2]| [-p[1], p[0]];
    let rot_pix = |pix: usize| {
        let (r, c) = (pix / N, pix % N);
        (N - 1 - c) * N + r
    };
    let mut compared = 0usize;
    for j in 0..total {
        let (a, b) = (&f.ms[j], &f.ms[(j + quarter) % total]);
        assert_eq!(
            (b.edge, b.aperture, b.fibre, b.sample),
            ((a.edge + 1) % 4, a.aperture, a.fibre, a.sample)
        );
        for (x, y) in [
            (a.sample_centre, b.sample_centre),
            (a.neck_centre, b.neck_centre),
            (a.exit, b.exit),
        ] {
            let x = rot(x);
            assert!((x[0] - y[0]).abs() < 1e-12 && (x[1] - y[1]).abs() < 1e-12);
        }
        let dt = (b.theta_deg - a.theta_deg - 90.0).rem_euclid(180.0);
        assert!(
            dt < 1e-9 || 180.0 - dt < 1e-9,
            "{} {}",
            a.theta_deg,
            b.theta_deg
        );
        assert!((b.s_mm.abs() - a.s_mm.abs()).abs() < 1e-9);
        // T rows: T[j + quarter, rot(p)] = T[j, p].
        let ra = dense_row(&f.t, j);
        let rb = dense_row(&f.t, (j + quarter) % total);
        for pix in 0..N * N {
            let d = (ra[pix] - rb[rot_pix(pix)]).abs();
            assert!(
                d <= 1e-12,
                "row {j} pixel {pix}: {} vs {}",
                ra[pix],
                rb[rot_pix(pix)]
            );
            if ra[pix] != 0.0 {
                compared += 1;
            }
        }
    }
    assert_eq!(compared, f.t.nnz());
}

#[test]
fn rows_have_support_only_inside_their_wedges() {
    let f = fx();
    let lc = &f.lc;
    let mu = lc.attenuation_per_mm;
    let d = lc.sensing_side / N as f64;
    const K: usize = 33; // sample points per pixel side, edges included
    let (mut full, mut partial, mut sampled) = (0usize, 0usize, 0usize);
    for j in (0..f.ms.len()).step_by(13) {
        let m = &f.ms[j];
        let row = dense_row(&f.t, j);
        for (pix, &w) in row.iter().enumerate() {
            let (lo, hi) = pixel_box(lc, N, pix);
            let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
            let corners = [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
            let slack: Vec<f64> = corners.iter().map(|&c| wedge_slack(lc, m, c)).collect();
            let centre_slack = wedge_slack(lc, m, centre);
            let r = (centre[0] - m.neck_centre[0]).hypot(centre[1] - m.neck_centre[1]);
            let atten = (-mu * r).exp();
            if slack.iter().all(|&s| s > 1e-9) {
                // Wholly inside (the wedge is convex): overlap 1.
                full += 1;
                assert!(
                    (w - atten).abs() <= 1e-12 * atten,
                    "row {j} pixel {pix}: full pixel weighs {w}, expected {atten}"
                );
                continue;
            }
            if slack.iter().chain([&centre_slack]).any(|&s| s > 1e-9) {
                assert!(w > 0.0, "row {j} pixel {pix}: overlaps the wedge but T = 0");
            }
            if w > 0.0 {
                assert!(
                    w < atten * (1.0 + 1e-12),
                    "row {j} pixel {pix}: overlap above 1"
                );
                if slack.iter().chain([&centre_slack]).all(|&s| s < -1e-9) {
                    // Only partly overlapping: some point of the pixel must be in the wedge,
                    // unless the overlap is a sliver between grid points. A convex set that
                    // contains none of a K × K grid of spacing δ has lattice width at most
                    // (1 + 2/√3)·δ, so its area is below 2.16·δ·√2·Δ: an overlap < 0.1.
                    partial += 1;
                    let hit = (0..K * K).any(|s| {
                        let (a, b) = (
                            (s / K) as f64 / (K - 1) as f64,
                            (s % K) as f64 / (K - 1) as f64,
                        );
                        let p = [lo[0] + a * d, lo[1] + b * d];
                        wedge_slack(lc, m, p) >= -1e-9
                    });
                    sampled += 1;
                    if !hit {
                        let overlap = w / atten;
                        assert!(
                            overlap < 0.1,
                            "row {j} pixel {pix}: overlap {overlap} with no point in the wedge"
                        );
                    }
                }
            }
        }
    }
    // The checks above were exercised.
    assert!(full > 10_000, "{full}");
    assert!(partial > 500 && sampled == partial, "{partial}");
}

/// Exact area of a wedge inside the square, integrating its width over depth δ (piecewise
/// linear: the width is [a(δ), b(δ)] clipped to [−A/2, A/2], a and b linear in δ).
fn wedge_area(lc: &Lc, m: &Measurement) -> f64 {
    let half = lc.sensing_side / 2.0;
    let h = lc.chamber_depth;
    let (face, neck) = face_and_neck(lc, m.aperture, m.fibre, m.sample);
    let a = |dl: f64| neck[0] + (neck[0] - face[1]) * dl / h;
    let b = |dl: f64| neck[1] + (neck[1] - face[0]) * dl / h;
    let width = |dl: f64| (b(dl).min(half) - a(dl).max(-half)).max(0.0);
    let mut knots = vec![0.0, lc.sensing_side];
    // Where a(δ) or b(δ) crosses ±A/2: the clipped width is linear between these.
    for (n, s) in [
        (neck[0], (neck[0] - face[1]) / h),
        (neck[1], (neck[1] - face[0]) / h),
    ] {
        for edge in [-half, half] {
            if s != 0.0 {
                knots.push((edge - n) / s);
            }
        }
    }
    let mut k: Vec<f64> = knots
        .into_iter()
        .filter(|&x| x >= 0.0 && x <= lc.sensing_side)
        .collect();
    k.sort_by(f64::total_cmp);
    // Between knots the width is linear (a < b always, so it only reaches 0 when both
    // are clipped to the same side, at a knot): the trapezoid rule is exact.
    k.windows(2)
        .map(|w| 0.5 * (width(w[0]) + width(w[1])) * (w[1] - w[0]))
        .sum()
}

#[test]
fn row_sums_follow_the_attenuation() {
    let f = fx();
    let lc = &f.lc;
    let mu = lc.attenuation_per_mm;
    let d = lc.sensing_side / N as f64;
    assert_eq!(f.t.row_ptr, f.t0.row_ptr);
    assert_eq!(f.t.col, f.t0.col);
    // Each entry: T = T(μ = 0) · exp(−μ·r), r from the pixel centre to the neck centre.
    for j in 0..f.t.rows {
        let m = &f.ms[j];
        let (cols, vals) = f.t.row(j);
        let (_, vals0) = f.t0.row(j);
        for ((&c, &v), &v0) in cols.iter().zip(vals).zip(vals0) {
            let (r, cc) = (c as usize / N, c as usize % N);
            let centre = [
                -lc.sensing_side / 2.0 + (cc as f64 + 0.5) * d,
                lc.sensing_side / 2.0 - (r as f64 + 0.5) * d,
            ];
            let dist = (centre[0] - m.neck_centre[0]).hypot(centre[1] - m.neck_centre[1]);
            let want = v0 * (-mu * dist).exp();
            assert!(
                (v - want).abs() <= 1e-12 * want,
                "row {j} col {c}: {v} vs {want}"
            );
        }
    }
    // Lossless row sums are the wedge areas in pixels.
    let sums0 = f.t0.row_sums();
    for (j, m) in f.ms.iter().enumerate() {
        let want = wedge_area(lc, m) / (d * d);
        assert!(
            (sums0[j] - want).abs() <= 1e-9 * want,
            "row {j}: {} vs {want}",
            sums0[j]
        );
    }
    // With attenuation, the row sum is ∫_wedge exp(−μ·ρ) dA / Δ² up to evaluating ρ at pixel
    // centres (|ρ − r| ≤ Δ/√2, so the error is at most μ·Δ/√2 of the lossless sum), and it
    // falls with distance: the sum is far below the lossless one for long wedges.
    let sums = f.t.row_sums();
    for j in (0..f.ms.len()).step_by(97) {
        let m = &f.ms[j];
        let (face, neck) = face_and_neck(lc, m.aperture, m.fibre, m.sample);
        let half = lc.sensing_side / 2.0;
        let h = lc.chamber_depth;
        let un = (neck[0] + neck[1]) / 2.0;
        let steps = 2000;
        let mut integral = 0.0;
        for s in 0..steps {
            let dl = (s as f64 + 0.5) / steps as f64 * lc.sensing_side;
            let a = (neck[0] + (neck[0] - face[1]) * dl / h).max(-half);
            let b = (neck[1] + (neck[1] - face[0]) * dl / h).min(half);
            if b <= a {
                continue;
            }
            let sub = 200;
            let mut line = 0.0;
            for q in 0..sub {
                let u = a + (q as f64 + 0.5) / sub as f64 * (b - a);
                line += (-mu * (u - un).hypot(dl)).exp();
            }
            integral += line / sub as f64 * (b - a) * lc.sensing_side / steps as f64;
        }
        let want = integral / (d * d);
        let bound = mu * d / 2f64.sqrt() * sums0[j] + 1e-3 * want;
        assert!(
            (sums[j] - want).abs() <= bound,
            "row {j}: {} vs {want} (bound {bound})",
            sums[j]
        );
        assert!(sums[j] < sums0[j] * (-mu * 0.3 * m.chord_mm).exp());
    }
}

#[test]
fn transport_64_formats_every_entry() {
    let lc = Lc::default();
    let sheet = Sheet::new(&lc);
    let ms = measurements(&lc, &sheet);
    // Its speed is measured in benches/lc_transport.rs, not asserted here.
    let t = transport(&lc, &ms, 64);
    let mut out = Vec::new();
    soller::lc::transport::write_mtx(&t, &lc, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    // Matrix Market: comment lines, a size line "rows cols nnz", then one line per entry.
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(size, vec![t.rows, 64 * 64, t.nnz()]);
    assert_eq!(lines.count(), t.nnz());
}

#[test]
fn film_solid_has_genus_of_slits_and_analytic_volume() {
    let f = fx();
    let lc = &f.lc;
    let mesh = soller::lc::mesh::film_mesh(&f.sheet, lc.thickness).unwrap();
    let rep = soller::validate::check_mesh(&mesh);
    assert!(
        rep.watertight && rep.oriented && rep.manifold,
        "{:?}",
        rep.problems
    );
    // 31 slits between the 32 chambers of each edge, one at each corner.
    assert_eq!(rep.genus, Some(4 * 31 + 4));
    // Film area: (A + 2h)² less 124 triangles (base p − w_p, height h − b) and four corner
    // pentagons (two half triangles plus a right triangle with legs h − b).
    let (a, h, w, b) = (216.0f64, 3.0, 0.25, 0.5);
    let p = a / 32.0;
    let area = (a + 2.0 * h).powi(2)
        - 124.0 * 0.5 * (p - w) * (h - b)
        - 4.0 * (2.0 * 0.5 * (p - w) / 2.0 * (h - b) + 0.5 * (h - b) * (h - b));
    let vol = area * 0.3;
    assert!(
        (rep.volume_mm3 - vol).abs() <= 1e-9 * vol,
        "{} vs {vol}",
        rep.volume_mm3
    );
    assert_eq!(rep.bbox_mm, [[-111.0, -111.0, 0.0], [111.0, 111.0, 0.3]]);
}
