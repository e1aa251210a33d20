//! PSF simulation: support against Eq. 3, transmitted fraction against Eq. 5 in the far
//! field, the paper's Fig. 7 comparison (same blur, ≈ 3.8× the light), bent designs, and the
//! PNG/CSV/JSON outputs.
//!
//! Reference values are derived here from the geometry, not taken from soller's output:
//! for a flat square lattice, tan(α/2) = a/H, so b = 2·a·d/H.

use std::path::Path;

use soller::design::{self, Design};
use soller::psf::{Mode, PsfOptions};

fn example(name: &str) -> Design {
    design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

fn with_collimator(c: &str) -> Design {
    design::parse_str(&format!(
        r#"{{"name": "t", "collimator": {c}, "optics": {{"distances": ["30 mm", "130 mm"]}}}}"#
    ))
    .unwrap()
}

#[test]
fn support_is_eq3_within_one_pixel() {
    // Prototype: a = 0.8 mm, H = 6 mm → b = 2·0.8·d/6.
    let proto = example("prototype.json");
    for d in [30.0, 130.0, 12.0] {
        let b = 2.0 * 0.8 * d / 6.0;
        let p = proto.psf(&PsfOptions::new(d)).unwrap();
        let s = &p.stats;
        assert!(
            (s.support_x_mm - b).abs() <= s.pixel_mm,
            "d = {d}: support {} vs b = {b}, pixel {}",
            s.support_x_mm,
            s.pixel_mm
        );
        assert!((s.support_y_mm - b).abs() <= s.pixel_mm);
        assert!((s.eq3_blur_diameter_mm - b).abs() < 1e-9);
        assert!(!s.clipped);
    }
    // 300 µm design: a = 40 µm, H = 300 µm → b = 2·0.04·30/0.3 = 8 mm, pixel = 1.4·8/255.
    let thin = example("thin-300um.json");
    let p = thin.psf(&PsfOptions::new(30.0)).unwrap();
    assert!(
        (p.stats.support_x_mm - 8.0).abs() <= p.stats.pixel_mm,
        "{:?}",
        p.stats
    );
}

#[test]
fn single_emitter_support_is_narrower_than_b() {
    // A single emitter over a hole centre (prototype, d = 30 mm): the last lit hole on each
    // side is the one whose near edge is within a·(d − H)/H = 3.2 mm of the emitter, i.e. the
    // hole centred 3.2 mm away, whose far edge is at 3.6 mm: support 7.2 mm, not b = 8 mm.
    let proto = example("prototype.json");
    let mut o = PsfOptions::new(30.0);
    o.mode = Mode::Single;
    o.pixels = 1001;
    let p = proto.psf(&o).unwrap();
    assert!(
        (p.stats.support_x_mm - 7.2).abs() <= p.stats.pixel_mm,
        "{:?}",
        p.stats
    );
}

#[test]
fn transmitted_fraction_tends_to_eq5() {
    // Single emitter over a hole centre, exact 1D visibility along each axis.
    let proto = example("prototype.json");
    let f = (1.6 - 0.8) / (2.0 * 1.6);
    let frac = |d: f64| {
        let mut o = PsfOptions::new(d);
        o.mode = Mode::Single;
        o.pixels = 101;
        o.profile_samples = 400_001;
        proto.psf(&o).unwrap().stats
    };
    for d in [600.0, 2400.0] {
        let s = frac(d);
        assert!(
            (s.transmitted_fraction_x - f).abs() < 2e-3,
            "d = {d}: {} vs {f}",
            s.transmitted_fraction_x
        );
        assert!((s.transmitted_fraction_y - f).abs() < 2e-3);
        assert_eq!(s.eq5_transmission_1d, f);
    }
    // Close to the plate it is not Eq. 5: with the emitter 1 mm above the top (d = 7 mm) the
    // 1D count is 0.43 (shared/reference/optics.md, Eq. 4/5).
    let near = frac(7.0);
    assert!(
        (near.transmitted_fraction_x - 0.43).abs() < 0.01,
        "{}",
        near.transmitted_fraction_x
    );
    // The 300 µm design far away: (41 − 1)/(2·41).
    let thin = example("thin-300um.json");
    let mut o = PsfOptions::new(60.0);
    o.mode = Mode::Single;
    o.pixels = 101;
    o.profile_samples = 400_001;
    let s = thin.psf(&o).unwrap().stats;
    assert!(
        (s.transmitted_fraction_x - 40.0 / 82.0).abs() < 2e-3,
        "{s:?}"
    );
}

#[test]
fn cell_average_fraction_is_eq5_at_every_distance() {
    // Averaged over emitter positions the 1D visibility at offset ξ is (a − |ξ|·H/d)/w:
    // its integral over b = 2ad/H is a²d/(wH), i.e. a fraction a/(2w) = f of b.
    let proto = example("prototype.json");
    for d in [7.0, 30.0] {
        let s = proto.psf(&PsfOptions::new(d)).unwrap().stats;
        assert!(
            (s.transmitted_fraction_x - 0.25).abs() < 2e-3,
            "d = {d}: {s:?}"
        );
        assert!(
            (s.transmitted_fraction_2d - 0.0625).abs() < 1e-3,
            "d = {d}: {s:?}"
        );
    }
}

#[test]
fn fig7_same_blur_and_about_3_8_times_the_light() {
    // Both at α = 2·atan(a/H) with a/H = 0.8/6 = 0.04/0.3: the same b at every d. The cell
    // average PSF per axis is the triangle (a − |ξ|H/d)/w of base b and peak a/w, so with b
    // and the cos³θ/d² weighting equal, the power gathered scales as (a/w)² = (2f)²: the ratio
    // is (f_thin/f_proto)² with f = (w − g)/(2w): (40/82 ÷ 0.8/3.2)² = 3.807.
    let proto = example("prototype.json");
    let thin = example("thin-300um.json");
    let expected = ((40.0_f64 / 82.0) / (0.8 / 3.2)).powi(2);
    assert!((expected - 3.807).abs() < 1e-3);
    for d in [30.0, 130.0] {
        let a = proto.psf(&PsfOptions::new(d)).unwrap().stats;
        let b = thin.psf(&PsfOptions::new(d)).unwrap().stats;
        assert!(
            (a.support_x_mm - b.support_x_mm).abs() <= a.pixel_mm,
            "d = {d}: {} vs {}",
            a.support_x_mm,
            b.support_x_mm
        );
        let ratio = b.light_gathered_vs_open_plane / a.light_gathered_vs_open_plane;
        assert!(
            (ratio - expected).abs() / expected < 0.01,
            "d = {d}: ratio {ratio}, expected {expected}"
        );
        // The paper's "approximately quadruples" and its L values 0.004096 / 0.001089.
        assert!((ratio - 0.004096 / 0.001089).abs() < 0.1, "{ratio}");
    }
}

#[test]
fn hexagonal_cell_average_fraction() {
    // Averaged over emitter positions, the lit area is (d/H)²·A_hole²/A_cell (the integral of
    // the hole's autocorrelation), so the 2D fraction of b² is (√3/8)·(a/w)² for hexagons
    // (A_hole = (√3/2)a², A_cell = (√3/2)w², b = 2ad/H).
    let d = with_collimator(
        r#"{"height": "2 mm", "pitch": "0.6 mm", "wall": "0.2 mm", "lattice": "hexagonal",
            "outline": {"circle": {"diameter": "20 mm"}}}"#,
    );
    let mut o = PsfOptions::new(30.0);
    o.pixels = 151;
    o.mode = Mode::CellAverage { phases: Some(12) };
    let s = d.psf(&o).unwrap().stats;
    let expected = 3f64.sqrt() / 8.0 * (0.4f64 / 0.6).powi(2);
    assert!(
        (s.transmitted_fraction_2d - expected).abs() / expected < 0.03,
        "{} vs {expected}",
        s.transmitted_fraction_2d
    );
    // Across flats (x) the support is at most b = 2·0.4·30/2 = 12 mm (+ one pixel), and the
    // corners reach farther along y: 2/√3 · b.
    assert!(s.support_x_mm <= 12.0 + s.pixel_mm, "{s:?}");
    assert!(s.support_x_mm > 12.0 * 0.85, "{s:?}");
    assert!(s.support_y_mm > s.support_x_mm, "{s:?}");
}

#[test]
fn gentle_bend_tends_to_flat() {
    let flat = example("prototype.json");
    let mut bent = flat.clone();
    bent.collimator.bend_radius = Some(1e6);
    for r in [1e6, -1e6] {
        bent.collimator.bend_radius = Some(r);
        let mut o = PsfOptions::new(30.0);
        o.pixels = 63;
        o.mode = Mode::Single;
        let a = flat.psf(&o).unwrap();
        let b = bent.psf(&o).unwrap();
        let diff: f64 = a
            .irradiance
            .iter()
            .zip(&b.irradiance)
            .map(|(x, y)| (x - y).abs())
            .sum::<f64>()
            / a.irradiance.iter().sum::<f64>();
        assert!(diff < 1e-3, "r = {r}: relative L1 difference {diff}");
    }
}

#[test]
fn convex_bend_tilts_cones_outward() {
    // A convex plate (r = 60 mm) under an emitter above its apex: away from the apex the
    // hole axes tilt away from the emitter, so the lit region along x (the bend) is narrower
    // than along y, where nothing is bent. The flat plate is symmetric.
    let mut d = example("prototype.json");
    d.collimator.bend_radius = Some(60.0);
    let mut o = PsfOptions::new(130.0);
    o.pixels = 101;
    o.mode = Mode::CellAverage { phases: Some(8) };
    let s = d.psf(&o).unwrap().stats;
    assert!(s.support_x_mm < s.support_y_mm - 2.0 * s.pixel_mm, "{s:?}");
    assert!(s.gathered_w > 0.0);
}

#[test]
fn outputs_png16_csv_json() {
    let proto = example("prototype.json");
    let mut o = PsfOptions::new(30.0);
    o.pixels = 65;
    o.profile_samples = 301;
    let p = proto.psf(&o).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = p.files().unwrap();
    assert_eq!(files.len(), 3);
    for (name, bytes) in &files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("psf.png")).unwrap(),
    ));
    let mut r = dec.read_info().unwrap();
    let info = r.info();
    assert_eq!((info.width, info.height), (65, 65));
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    let px: Vec<u16> = buf
        .chunks(2)
        .map(|c| u16::from_be_bytes([c[0], c[1]]))
        .collect();
    assert_eq!(*px.iter().max().unwrap(), 65535);
    let peak = p.stats.peak_irradiance_w_per_mm2;
    for (i, &v) in px.iter().enumerate().step_by(97) {
        let want = (p.irradiance[i] / peak * 65535.0).round() as u16;
        assert_eq!(v, want, "pixel {i}");
    }
    // The centre pixel sits on the foot point, above a hole centre: the brightest.
    assert_eq!(px[32 * 65 + 32], 65535);
    let csv = std::fs::read_to_string(dir.path().join("psf-profile.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with('#') && lines[0].contains("W/mm2"));
    assert_eq!(lines[1], "x_mm,irradiance_w_per_mm2,visibility");
    assert_eq!(lines.len(), 2 + 301);
    let mid: Vec<f64> = lines[2 + 150]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(mid[0].abs() < 1e-9 && mid[2] > 0.0);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("psf.json")).unwrap())
            .unwrap();
    assert_eq!(j["units"]["length"], "mm");
    assert_eq!(
        j["eq3_blur_diameter_mm"].as_f64().unwrap(),
        p.stats.eq3_blur_diameter_mm
    );
    // Deterministic.
    let q = proto.psf(&o).unwrap();
    assert_eq!(p.png(16).unwrap(), q.png(16).unwrap());
    assert_eq!(p.profile_csv(), q.profile_csv());
}

#[test]
fn psf_cli_writes_files_and_rejects_bad_distance() {
    let dir = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args([
            "psf",
            ex.to_str().unwrap(),
            "--distance",
            "30 mm",
            "--pixels",
            "51",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["psf.png", "psf-profile.csv", "psf.json"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["psf", ex.to_str().unwrap(), "--distance", "5 mm", "--out"])
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--distance") && err.contains("6 mm"), "{err}");
    assert!(!dir.path().join("bad").exists());
}

/// FWHM of a sampled profile peaking at x = 0: the outermost half-maximum crossings on each
/// side, linearly interpolated between samples.
fn fwhm(xs: &[f64], ys: &[f64]) -> f64 {
    let peak = ys.iter().copied().fold(0.0, f64::max);
    let half = peak / 2.0;
    let i0 = ys.iter().position(|&v| v >= half).unwrap();
    let i1 = ys.iter().rposition(|&v| v >= half).unwrap();
    assert!(i0 > 0 && i1 + 1 < ys.len(), "profile does not fall to half");
    let cross = |i: usize, j: usize| xs[i] + (half - ys[i]) / (ys[j] - ys[i]) * (xs[j] - xs[i]);
    cross(i1, i1 + 1) - cross(i0 - 1, i0)
}

#[test]
fn wave_psf_of_the_7p5um_design_follows_the_wave_acceptance() {
    use soller::wave::{self, Hole, WallIndex};
    // The paper's 7.5 µm design (H 7.5 µm, w 2 µm, g 1 µm) at one wavelength, 550 nm.
    let d = design::parse_str(
        r#"{"name": "litho", "collimator": {"height": "7.5 um", "pitch": "2 um", "wall": "1 um",
            "outline": {"rectangle": {"width": "0.4 mm", "depth": "0.4 mm"}}, "border": "20 um"},
            "optics": {"wavelengths": ["550 nm"], "distances": ["3 cm"]}}"#,
    )
    .unwrap();
    let angular = soller::psf::angular_response(&d.collimator, &d.optics).unwrap();
    assert!(matches!(angular, soller::psf::Angular::Wave(_)));
    // Independent reference: the wave model's own FWHM search on the same hole, mapped to the
    // distance as 2·d·tan(FWHM/2) (the PSF's stated approximation: θ = atan(x/d)).
    let hole = Hole::new(1e-3, 7.5e-3, 550e-6, WallIndex::BLACK_RESIN).unwrap();
    let acc = wave::acceptance(&hole).unwrap();
    let fwhm_wave = acc.fwhm_deg.unwrap();
    let geo = acc.fwhm_geometric_deg;
    assert!(
        fwhm_wave > 2.0 * geo,
        "wave {fwhm_wave}° vs geometric {geo}°"
    );
    let dist = 30.0;
    let want = 2.0 * dist * (fwhm_wave.to_radians() / 2.0).tan();
    let want_geo = 2.0 * dist * (geo.to_radians() / 2.0).tan();

    let mut o = PsfOptions::new(dist);
    o.pixels = 63;
    o.profile_samples = 4001;
    o.angular = angular;
    let p = d.psf(&o).unwrap();
    assert_eq!(p.stats.angular_response, "wave");
    assert!(
        p.stats
            .approximation
            .as_deref()
            .unwrap()
            .contains("mapped to the distance")
    );
    let xs: Vec<f64> = p.profile.iter().map(|q| q.0).collect();
    let vis: Vec<f64> = p.profile.iter().map(|q| q.2).collect();
    let got = fwhm(&xs, &vis);
    assert!(
        (got / want - 1.0).abs() < 0.02,
        "PSF visibility FWHM {got} mm vs wave 2·d·tan(FWHM/2) = {want} mm (geometric {want_geo} mm)"
    );
    // The peak visibility is T(0)·(a/w)² of the cell average (open fraction 1/2 per axis).
    let peak = vis.iter().copied().fold(0.0, f64::max);
    let t0 = acc.transmission_normal;
    assert!(
        (peak / (t0 * t0 * 0.25) - 1.0).abs() < 1e-3,
        "peak {peak} vs T(0)²/4 = {}",
        t0 * t0 / 4.0
    );
    // The geometric ray model would have given the triangle of base 2·a·d/H: FWHM a·d/H.
    let geo_psf = d.psf(&PsfOptions::new(dist)).unwrap();
    let gx: Vec<f64> = geo_psf.profile.iter().map(|q| q.0).collect();
    let gv: Vec<f64> = geo_psf.profile.iter().map(|q| q.2).collect();
    let g = fwhm(&gx, &gv);
    assert!((g / (1e-3 * dist / 7.5e-3) - 1.0).abs() < 0.02, "{g}");
    assert!(got > 2.0 * g);
}

#[test]
fn prototype_psf_is_unchanged_by_the_wave_path() {
    // The prototype is geometric at 450–650 nm (N_F = a²/(λH) ≥ 164): the CLI (which asks for
    // the wave response) gives bit for bit the geometric library PSF.
    let proto = example("prototype.json");
    let angular = soller::psf::angular_response(&proto.collimator, &proto.optics).unwrap();
    assert_eq!(angular, soller::psf::Angular::Geometric);
    let dir = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/prototype.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args([
            "psf",
            ex.to_str().unwrap(),
            "--distance",
            "30 mm",
            "--pixels",
            "51",
            "--profile-samples",
            "301",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let mut o = PsfOptions::new(30.0);
    o.pixels = 51;
    o.profile_samples = 301;
    let p = soller::psf::simulate(&proto.name, &proto.collimator, &o).unwrap();
    assert_eq!(
        std::fs::read(dir.path().join("psf.png")).unwrap(),
        p.png(16).unwrap()
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("psf-profile.csv")).unwrap(),
        p.profile_csv()
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("psf.json")).unwrap())
            .unwrap();
    assert_eq!(j["angular_response"], "geometric");
    assert!(j.get("approximation").is_none());
}

#[test]
fn psf_cli_states_the_wave_approximation() {
    let dir = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/lithography-7p5um.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .args([
            "psf",
            ex.to_str().unwrap(),
            "--pixels",
            "31",
            "--profile-samples",
            "201",
            "--json",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["angular_response"], "wave");
    let a = j["approximation"].as_str().unwrap();
    assert!(
        a.contains("angular response mapped to the distance")
            || a.contains("mapped to the distance"),
        "{a}"
    );
    assert!(a.contains("diffraction-limited"), "{a}");
    // The wave FWHM at 3 cm is much wider than Eq. 3's b/2 = 4 mm.
    assert!(j["wave_fwhm_at_distance_mm"].as_f64().unwrap() > 8.0);
}

/// The camera's H uses the wave response for the 7.5 µm design: the kernel's central row has
/// the wave model's half width (T(θ)·cos³θ at half of T(0), in pixels, within 1.5 pixels of
/// pixel integration), not the geometric a·d/H; with the geometric response it has the
/// geometric one.
#[test]
fn camera_kernel_uses_the_wave_response() {
    use soller::camera::operator::collimator_kernel_with;
    use soller::wave::{self, Hole, WallIndex};
    let d = design::parse_str(
        r#"{"name": "litho", "collimator": {"height": "7.5 um", "pitch": "2 um", "wall": "1 um",
            "outline": {"rectangle": {"width": "0.4 mm", "depth": "0.4 mm"}}, "border": "20 um"},
            "optics": {"wavelengths": ["550 nm"], "distances": ["3 cm"]}}"#,
    )
    .unwrap();
    let angular = soller::psf::angular_response(&d.collimator, &d.optics).unwrap();
    let acc = wave::acceptance(&Hole::new(1e-3, 7.5e-3, 550e-6, WallIndex::BLACK_RESIN).unwrap())
        .unwrap();
    let (dist, delta) = (30.0, 2.0);
    let row_fwhm = |k: &soller::camera::operator::Kernel| {
        let r = k.radius as isize;
        let xs: Vec<f64> = (-r..=r).map(|u| u as f64).collect();
        let ys: Vec<f64> = (-r..=r).map(|u| k.at(u, 0)).collect();
        fwhm(&xs, &ys)
    };
    let kw = collimator_kernel_with(&d.collimator, dist, delta, &angular).unwrap();
    // The kernel is irradiance: T(θ)·cos³θ/d² along the row (θ = atan(x/d)), so its half
    // maximum is where T(θ)·cos³θ = T(0)/2, found here by bisection on the wave model itself.
    let hole = Hole::new(1e-3, 7.5e-3, 550e-6, WallIndex::BLACK_RESIN).unwrap();
    let rel = |x: f64| {
        let th = (x / dist).atan();
        wave::transmission_curve(&hole, &[th]).unwrap()[0] * th.cos().powi(3)
            / acc.transmission_normal
    };
    let (mut lo, mut hi) = (0.0, dist);
    for _ in 0..30 {
        let mid = (lo + hi) / 2.0;
        if rel(mid) > 0.5 { lo = mid } else { hi = mid }
    }
    let want = (lo + hi) / delta;
    // Without the cos³ factor it would be the visibility FWHM 2·d·tan(FWHM/2), wider.
    assert!(want < 2.0 * dist * (acc.fwhm_deg.unwrap().to_radians() / 2.0).tan() / delta);
    let got = row_fwhm(&kw);
    assert!(
        (got - want).abs() < 1.5,
        "wave kernel FWHM {got} px vs {want} px"
    );
    let kg = collimator_kernel_with(&d.collimator, dist, delta, &soller::psf::Angular::Geometric)
        .unwrap();
    let geo = 1e-3 * dist / 7.5e-3 / delta;
    let got_geo = row_fwhm(&kg);
    assert!(
        (got_geo - geo).abs() < 1.5,
        "geometric kernel FWHM {got_geo} px vs {geo} px"
    );
}

/// The hexagonal test collimator: a = 0.4 mm across flats, w = 0.6 mm, H = 2 mm.
fn hexagonal() -> Design {
    with_collimator(
        r#"{"height": "2 mm", "pitch": "0.6 mm", "wall": "0.2 mm", "lattice": "hexagonal",
            "outline": {"circle": {"diameter": "20 mm"}}}"#,
    )
}

/// Pixel-centre coordinate of index `i` of an `n`-pixel image of width `window` (x right;
/// row j is at −coord(j), row 0 at the top).
fn centre(i: usize, n: usize, window: f64) -> f64 {
    (i as f64 + 0.5) / n as f64 * window - window / 2.0
}

#[test]
fn exact_square_cell_average_is_the_closed_form() {
    // Prototype a = 0.8, w = 1.6, H = 6: V(x, y) = (a − |x|H/d)₊ (a − |y|H/d)₊ / w², the
    // square's autocorrelation over the cell area, at every pixel centre; irradiance V·d/r³.
    let proto = example("prototype.json");
    let d = 30.0;
    let mut o = PsfOptions::new(d);
    o.pixels = 61;
    let p = proto.psf(&o).unwrap();
    assert!(p.stats.method.starts_with("exact"), "{}", p.stats.method);
    assert_eq!(p.stats.phases_per_axis, 0);
    let win = p.stats.window_mm;
    let tri = |x: f64| (0.8 - x.abs() * 6.0 / d).max(0.0) / 1.6;
    for j in 0..61 {
        for i in 0..61 {
            let (x, y) = (centre(i, 61, win), -centre(j, 61, win));
            let v = tri(x) * tri(y);
            let k = j * 61 + i;
            assert!((p.visibility[k] - v).abs() < 1e-12, "({i}, {j})");
            let r2 = x * x + y * y + d * d;
            assert!((p.irradiance[k] - v * d / (r2 * r2.sqrt())).abs() < 1e-15);
        }
    }
}

#[test]
fn exact_hexagon_support_across_flats_and_corners() {
    // d = 30 mm: across the flats (x) the autocorrelation vanishes at |s| = a, so the support
    // is 2·d·a/H = 12 mm; across the corners (y) at |s| = 2a/√3: 2·d·(2a/√3)/H = 13.856 mm.
    let hex = hexagonal();
    let mut o = PsfOptions::new(30.0);
    o.pixels = 151;
    let s = hex.psf(&o).unwrap().stats;
    assert!(s.method.starts_with("exact"), "{}", s.method);
    let flats = 2.0 * 30.0 * 0.4 / 2.0;
    let corners = flats * 2.0 / 3f64.sqrt();
    assert!((s.support_x_mm - flats).abs() <= s.pixel_mm, "{s:?}");
    assert!((s.support_y_mm - corners).abs() <= s.pixel_mm, "{s:?}");
    assert!(!s.clipped);
    // No "raise --phases" note: nothing was sampled.
    assert!(
        !s.notes.iter().any(|n| n.contains("--phases")),
        "{:?}",
        s.notes
    );
}

#[test]
fn sampled_hexagon_converges_to_the_exact_one() {
    let hex = hexagonal();
    let mut o = PsfOptions::new(30.0);
    o.pixels = 31;
    o.profile_samples = 3;
    let exact = hex.psf(&o).unwrap();
    let total: f64 = exact.visibility.iter().sum();
    let err = |n: usize| {
        let mut s = o.clone();
        s.mode = Mode::CellAverage { phases: Some(n) };
        let p = hex.psf(&s).unwrap();
        assert!(p.stats.method.starts_with("sampled"), "{}", p.stats.method);
        p.visibility
            .iter()
            .zip(&exact.visibility)
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
            / total
    };
    let (e4, e16, e64) = (err(4), err(16), err(64));
    assert!(e16 < e4 && e64 < e16, "{e4} {e16} {e64}");
    // The count of N² emitter positions errs by O(1/N) per pixel.
    assert!(e64 < 0.03, "{e64}");
}

#[test]
fn exact_integral_is_eq4_fraction() {
    // Square (prototype): per axis the lit length over b is Eq. 5's f = (w − g)/(2w) = 0.25
    // at every distance, the 2D lit area over b² is f².
    let proto = example("prototype.json");
    for d in [7.0, 30.0, 130.0] {
        let s = proto.psf(&PsfOptions::new(d)).unwrap().stats;
        assert!(
            (s.transmitted_fraction_x - 0.25).abs() < 1e-3,
            "d = {d}: {s:?}"
        );
        assert!(
            (s.transmitted_fraction_y - 0.25).abs() < 1e-3,
            "d = {d}: {s:?}"
        );
        assert!(
            (s.transmitted_fraction_2d - 0.0625).abs() < 5e-4,
            "d = {d}: {s:?}"
        );
    }
    // Hexagon: ∫V = (d/H)²·A_hole²/A_cell, over b² = (2ad/H)²: (√3/8)(a/w)², now to the
    // pixel quadrature's accuracy (the sampled path above needed 3 %).
    let mut o = PsfOptions::new(30.0);
    o.pixels = 201;
    let s = hexagonal().psf(&o).unwrap().stats;
    let expected = 3f64.sqrt() / 8.0 * (0.4f64 / 0.6).powi(2);
    assert!(
        (s.transmitted_fraction_2d - expected).abs() / expected < 2e-3,
        "{} vs {expected}",
        s.transmitted_fraction_2d
    );
}

#[test]
fn prototype_changes_by_less_than_the_old_sampling_error() {
    // The old default sampled N per axis with N = ceil(50·w·d/(H·pixel)) (≥ 16): a count of
    // N phases errs by at most 1/N per axis, so by at most 2/N on the product.
    let proto = example("prototype.json");
    let d = 30.0;
    let mut o = PsfOptions::new(d);
    o.pixels = 101;
    let exact = proto.psf(&o).unwrap();
    let pixel = exact.stats.pixel_mm;
    let n = ((50.0 * 1.6 * d / (6.0 * pixel)).ceil() as usize).clamp(16, 16384);
    let mut s = o.clone();
    s.mode = Mode::CellAverage { phases: Some(n) };
    let old = proto.psf(&s).unwrap();
    let worst = old
        .visibility
        .iter()
        .zip(&exact.visibility)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= 2.0 / n as f64 + 1e-12,
        "{worst} vs {}",
        2.0 / n as f64
    );
    assert_eq!(old.stats.support_x_mm, exact.stats.support_x_mm);
    let rel = (old.stats.gathered_w - exact.stats.gathered_w).abs() / exact.stats.gathered_w;
    assert!(rel < 2.0 / n as f64, "{rel}");
}
