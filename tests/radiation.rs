//! Gamma, X-ray and neutron collimators (issue 25): μ against xraylib, the `radiation` block
//! of `soller optics --json` against the formulas recomputed here, traced penetration against
//! the analytic figures in the limits where they hold, and the refusals.

use std::process::Command;

use soller::radiation::{
    self, Geometry, Kind, Material, Settings, Source, TraceSettings, attenuation, isotopes, trace,
};

const ENERGIES: [f64; 5] = [140.5, 159.0, 245.0, 364.5, 511.0];

fn soller(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// xraylib's CS_Total (cm²/g) for each (element, energy).
fn xraylib(queries: &[(&str, f64)]) -> Vec<f64> {
    let Ok(py) = std::env::var("SOLLER_PYTHON") else {
        panic!("SOLLER_PYTHON must point at the test venv (scripts/setup-test-env.sh)");
    };
    let dir = tempfile::tempdir().unwrap();
    let q: Vec<_> = queries
        .iter()
        .map(|(e, k)| serde_json::json!({"element": e, "energy_kev": k}))
        .collect();
    let path = dir.path().join("q.json");
    std::fs::write(&path, serde_json::to_string(&q).unwrap()).unwrap();
    let out = Command::new(py)
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/py/xraylib_check.py"
        ))
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["xraylib"], "4.3.0");
    v["mu_rho_cm2_g"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn mu_equals_xraylib_within_one_percent_for_lead_and_tungsten() {
    let mut q = Vec::new();
    for el in ["Pb", "W"] {
        for e in ENERGIES {
            q.push((el, e));
        }
    }
    let reference = xraylib(&q);
    for ((el, e), r) in q.iter().zip(&reference) {
        let ours = attenuation::mass_attenuation(el, *e).unwrap();
        let rel = (ours - r).abs() / r;
        assert!(
            rel < 0.01,
            "{el} at {e} keV: soller {ours} cm²/g, xraylib {r}: {:.3} %",
            rel * 100.0
        );
    }
    // The comparison can fail: lead's μ/ρ is not tungsten's by far more than 1 %.
    let pb = attenuation::mass_attenuation("Pb", 140.5).unwrap();
    assert!((pb - reference[5]).abs() / reference[5] > 0.01);
}

fn block(design: &str) -> serde_json::Value {
    let out = soller(&["optics", "--design", design, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["radiation"].clone()
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-6 * b.abs().max(1e-300),
        "{what}: {a} vs {b}"
    );
}

/// The formulas of Anger / Cherry, Sorenson & Phelps, recomputed here from the block's μ and
/// the collimator (d, t, L), to 1e-6.
fn check_formulas(r: &serde_json::Value, d: f64, t: f64, l: f64, k: f64, yields: &[(f64, f64)]) {
    let mu = f(r, "mu_per_mm");
    close(
        mu,
        f(r, "mass_attenuation_cm2_g") * f(r, "density_g_cm3") / 10.0,
        "μ",
    );
    let l_eff = l - 2.0 / mu;
    close(f(r, "effective_length_mm"), l_eff, "L_eff");
    let ri = r["intrinsic_resolution_mm"].as_f64();
    let c = f(r, "detector_gap_mm");
    for row in r["resolution"].as_array().unwrap() {
        let z = f(row, "distance_mm");
        let rg = d * (l_eff + z + c) / l_eff;
        close(f(row, "geometric_fwhm_mm"), rg, "R_g");
        if let Some(ri) = ri {
            close(
                f(row, "system_fwhm_mm"),
                (rg * rg + ri * ri).sqrt(),
                "R_sys",
            );
        }
    }
    let g = k * k * (d / l_eff).powi(2) * (d / (d + t)).powi(2);
    assert_eq!(f(r, "k"), k);
    close(f(r, "efficiency"), g, "g");
    if !yields.is_empty() {
        // Each line with its own L_eff; its μ from the block's μ/ρ at that line is not in
        // the block, so only the design line is recomputed exactly and the others bounded.
        let cps = f(r, "sensitivity_cps_per_mbq");
        close(
            f(r, "sensitivity_cpm_per_uci"),
            cps / 1e6 * 3.7e4 * 60.0,
            "cpm/µCi",
        );
        if yields.len() == 1 {
            close(cps, g * yields[0].1 * 1e6, "cps/MBq");
        }
    }
    let w = l * t / (2.0 * d + t);
    let p = &r["penetration"];
    close(f(p, "shortest_path_mm"), w, "w");
    close(f(p, "analytic_fraction"), (-mu * w).exp(), "exp(−μw)");
    close(
        f(r, "septa_for_5pct_mm"),
        6.0 * d / mu / (l - 3.0 / mu),
        "5 % septa",
    );
    let tf = f(p, "traced_fraction");
    assert!(tf > 0.0 && tf < 1.0);
}

#[test]
fn radiation_block_equals_the_formulas_on_real_collimators() {
    // GE LEHR: hexagonal holes 1.5 mm across flats, septa 0.2 mm, length 35 mm, Tc-99m.
    let lehr = block("examples/gamma-lehr.json");
    assert_eq!(lehr["isotope"], "Tc-99m");
    assert_eq!(lehr["hole_convention"], "across flats");
    assert_eq!(f(&lehr, "energy_kev"), 140.511);
    check_formulas(&lehr, 1.5, 0.2, 35.0, 0.26, &[(140.511, 0.89)]);
    // Hand check, μ/ρ(Pb, 140.5 keV) = 2.369 cm²/g (xraylib) → μ = 2.689 /mm, L_eff =
    // 34.256 mm, R_g(10 cm) = 1.5·134.256/34.256 = 5.879 mm, g = 1.009e-4.
    assert!((f(&lehr, "effective_length_mm") - 34.256).abs() < 0.005);
    let rg10 = f(&lehr["resolution"][1], "geometric_fwhm_mm");
    assert!((rg10 - 5.879).abs() < 0.005, "{rg10}");
    assert!((f(&lehr, "efficiency") / 1.009e-4 - 1.0).abs() < 0.005);
    // Philips HEGP: 3.81 / 1.73 / 58.4 mm at 364.5 keV (I-131).
    let hegp = block("examples/gamma-hegp.json");
    assert_eq!(hegp["isotope"], "I-131");
    check_formulas(&hegp, 3.81, 1.73, 58.4, 0.26, &[(364.49, 0.815)]);
    // A HEGP is rated for I-131: its shortest path lets less than 5 % through.
    assert!(f(&hegp["penetration"], "analytic_fraction") < 0.05);
    assert!(f(&hegp, "septa_for_5pct_mm") < 1.73);
}

fn lehr() -> Geometry {
    Geometry {
        length_mm: 35.0,
        hole_mm: 1.5,
        septa_mm: 0.2,
        hexagonal: true,
    }
}

fn mu(material: &Material, density: f64, e: f64) -> f64 {
    material.mass_attenuation(e).unwrap() * density / 10.0
}

#[test]
fn traced_penetration_rises_with_energy() {
    let s = TraceSettings {
        radial: 32,
        angular: 24,
        lines: 16,
        psf_bins: 10,
    };
    let mut last = 0.0;
    for e in [140.5, 245.0, 364.5, 511.0] {
        let t = trace::trace(&lehr(), mu(&Material::Lead, 11.35, e), 100.0, 0.0, &s);
        assert!(t.fraction > last, "{e} keV: {} after {last}", t.fraction);
        last = t.fraction;
    }
    // A LEHR at 511 keV is mostly penetration.
    assert!(last > 0.5, "{last}");
}

#[test]
fn traced_geometric_efficiency_is_the_exact_lattice_integral() {
    // Averaged over the source position, the geometric efficiency is A_hole²/(4π L² A_cell)
    // (small angles): K² = 1/(4π) for squares, √3/(8π) for hexagons, the book's 0.28 and
    // 0.26 rounded. Opaque septa leave only the geometric part.
    let s = TraceSettings {
        radial: 32,
        angular: 24,
        lines: 16,
        psf_bins: 10,
    };
    for hexagonal in [false, true] {
        let g = Geometry {
            hexagonal,
            ..lehr()
        };
        let t = trace::trace(&g, 1e3, 100.0, 0.0, &s);
        let k2 = if hexagonal {
            3f64.sqrt() / (8.0 * std::f64::consts::PI)
        } else {
            1.0 / (4.0 * std::f64::consts::PI)
        };
        let exact = k2 * (1.5f64 / 35.0).powi(2) * (1.5f64 / 1.7).powi(2);
        let rel = t.geometric_efficiency / exact - 1.0;
        assert!(rel.abs() < 0.01, "hexagonal {hexagonal}: {rel}");
        // μ = 1000 /mm: the clipped hole ends add 4/(μL) ≈ 1e-4 of it, no more.
        assert!(t.penetrating_efficiency < 1e-3 * t.geometric_efficiency);
    }
}

#[test]
fn traced_penetration_equals_l_eff_where_it_holds() {
    // Septa thick against the shortest path (μw = 10, e^-10 = 4.5e-5 through a whole
    // septum): penetration is the clipping of the hole ends, which Anger's L_eff = L − 2/μ
    // describes to first order in 1/(μL): total / geometric = (L/L_eff)² = 1.148 here.
    let s = TraceSettings {
        radial: 48,
        angular: 36,
        lines: 24,
        psf_bins: 10,
    };
    for hexagonal in [false, true] {
        let g = Geometry {
            length_mm: 10.0,
            hole_mm: 1.0,
            septa_mm: 1.0,
            hexagonal,
        };
        let m = 3.0;
        assert!((m * radiation::gamma::shortest_septal_path(10.0, 1.0, 1.0) - 10.0).abs() < 1e-12);
        let t = trace::trace(&g, m, 30.0, 0.0, &s);
        let ratio = (t.geometric_efficiency + t.penetrating_efficiency) / t.geometric_efficiency;
        let expect = (10.0 / (10.0 - 2.0 / m)).powi(2);
        assert!(
            (ratio - expect).abs() < 0.1 * (expect - 1.0),
            "hexagonal {hexagonal}: traced {ratio}, L_eff gives {expect}"
        );
    }
}

#[test]
fn the_shortest_septal_ray_crosses_w() {
    // The ray from a hole's far top edge to the next hole's far bottom edge crosses one
    // septum; its path is w = L·t/(2d + t) along the axis, w·sec θ along the ray.
    for hexagonal in [false, true] {
        let g = Geometry {
            hexagonal,
            ..lehr()
        };
        let (d, t, l) = (1.5, 0.2, 35.0);
        let run = 2.0 * d + t;
        let path = trace::material_path(&g, [-d / 2.0 + 1e-9, 0.0], [run - 2e-9, 0.0]);
        let w = radiation::gamma::shortest_septal_path(l, d, t);
        let expect = w * l.hypot(run) / l;
        assert!((path - expect).abs() < 1e-6, "{path} vs {expect}");
    }
}

#[test]
fn report_is_deterministic_and_sensitivity_counts_every_line() {
    let s = Settings {
        kind: Kind::Gamma,
        source: Source::Isotope(isotopes::find("In-111").unwrap()),
        material: Material::Lead,
        density_g_cm3: 11.35,
        intrinsic_resolution_mm: None,
        detector_gap_mm: 0.0,
        distances_mm: vec![100.0],
        neutron_absorption_length_mm: None,
    };
    let g = Geometry {
        length_mm: 40.0,
        hole_mm: 2.5,
        septa_mm: 1.0,
        hexagonal: true,
    };
    let ts = TraceSettings {
        radial: 32,
        angular: 24,
        lines: 16,
        psf_bins: 5,
    };
    let a = radiation::report(&s, &g, &ts).unwrap();
    assert_eq!(a, radiation::report(&s, &g, &ts).unwrap());
    // Two lines, 171 and 245 keV, each with its own L_eff.
    let mut cps = 0.0;
    for (e, y) in [(171.28, 0.907), (245.35, 0.941)] {
        let l_eff = 40.0 - 2.0 / mu(&Material::Lead, 11.35, e);
        cps += (0.26 * 2.5 / l_eff * 2.5 / 3.5f64).powi(2) * y * 1e6;
    }
    let got = a.sensitivity_cps_per_mbq.unwrap();
    assert!((got - cps).abs() < 1e-9 * cps, "{got} vs {cps}");
}

fn refused(design: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.json");
    std::fs::write(&p, design).unwrap();
    let out = soller(&["optics", "--design", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err} lacks {needle}");
    assert!(!err.contains("panick"));
}

fn design_with(radiation: &str, height: &str) -> String {
    format!(
        r#"{{"name": "r", "collimator": {{"height": "{height}", "pitch": "1.7 mm", "wall": "0.2 mm",
        "lattice": "hexagonal", "outline": {{"circle": {{"diameter": "50 mm"}}}}}},
        "optics": {{"distances": ["20 cm"]}}, "radiation": {radiation}}}"#
    )
}

#[test]
fn bad_radiation_input_is_one_line_naming_the_field() {
    refused(
        &design_with(r#"{"energy": "900 keV"}"#, "35 mm"),
        "radiation.energy = 900 keV: 900 keV is outside the Elam attenuation tables",
    );
    refused(
        &design_with(r#"{"energy": "140"}"#, "35 mm"),
        "radiation.energy",
    );
    refused(
        &design_with(r#"{"isotope": "Co-57"}"#, "35 mm"),
        "radiation.isotope = Co-57: must be one of Tc-99m",
    );
    refused(
        &design_with(r#"{"isotope": "Tc-99m", "energy": "140 keV"}"#, "35 mm"),
        "not both",
    );
    refused(
        &design_with(
            r#"{"energy": "140 keV", "material": {"elements": {"Xx": 1}}, "density": "10 g/cm3"}"#,
            "35 mm",
        ),
        "radiation.material.elements.Xx",
    );
    refused(
        &design_with(
            r#"{"energy": "140 keV", "material": {"elements": {"W": 1}}}"#,
            "35 mm",
        ),
        "radiation.density is required",
    );
    // 511 keV in lead: 2/μ = 10.9 mm, so a 5 mm plate has no effective length.
    refused(
        &design_with(r#"{"isotope": "F-18"}"#, "5 mm"),
        "collimator.height = 5 mm",
    );
    // The valid twin passes.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("d.json");
    std::fs::write(&p, design_with(r#"{"isotope": "F-18"}"#, "35 mm")).unwrap();
    assert!(
        soller(&["optics", "--design", p.to_str().unwrap()])
            .status
            .success()
    );
}

fn solve_json(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["solve", "--design", "examples/gamma-lehr.json", "--json"];
    a.extend_from_slice(args);
    let out = soller(&a);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn solve_meets_the_radiation_targets() {
    // Septa for 2 % along the shortest path; the hole and length stay.
    let v = solve_json(&["--penetration", "2%"]);
    let r = &v["radiation"];
    assert_eq!(f(&v, "hole_mm"), 1.5);
    assert_eq!(f(&v, "height_mm"), 35.0);
    close(f(&r["penetration"], "analytic_fraction"), 0.02, "exp(−μw)");
    close(f(&v, "pitch_mm"), 1.5 + f(&v, "wall_mm"), "pitch");
    // Hole length for R_g = 7 mm at 15 cm.
    let v = solve_json(&["--resolution", "7 mm", "--at", "15 cm"]);
    let r = &v["radiation"];
    let mu = f(r, "mu_per_mm");
    let l_eff = f(&v, "height_mm") - 2.0 / mu;
    close(1.5 * (l_eff + 150.0) / l_eff, 7.0, "R_g at 15 cm");
    // The best efficiency at R_g = 7 mm, 10 cm, 5 %: beats the LEHR's hole and septa at the
    // same resolution (those septa pass less than 5 %, so they are a feasible, thicker point).
    let v = solve_json(&["--resolution", "7 mm", "--at", "10 cm", "--best-efficiency"]);
    let r = &v["radiation"];
    close(f(&r["penetration"], "analytic_fraction"), 0.05, "exp(−μw)");
    let rg = r["resolution"]
        .as_array()
        .unwrap()
        .iter()
        .find(|row| f(row, "distance_mm") == 100.0)
        .map(|row| f(row, "geometric_fwhm_mm"))
        .unwrap();
    close(rg, 7.0, "R_g at 10 cm");
    let same = solve_json(&["--resolution", "7 mm", "--at", "10 cm"]);
    assert!(f(&same["radiation"]["penetration"], "analytic_fraction") < 0.05);
    assert!(f(r, "efficiency") > f(&same["radiation"], "efficiency"));
}

#[test]
fn psf_holds_the_efficiency_and_the_geometric_part_ends_at_the_cone() {
    let s = TraceSettings {
        radial: 32,
        angular: 24,
        lines: 16,
        psf_bins: 40,
    };
    let (z, l, d) = (100.0, 35.0, 1.5);
    let t = trace::trace(&lehr(), mu(&Material::Lead, 11.35, 245.0), z, 0.0, &s);
    let area = |b: &radiation::PsfBin, w: f64| {
        let (r0, r1) = (b.radius_mm - w / 2.0, b.radius_mm + w / 2.0);
        std::f64::consts::PI * (r1 * r1 - r0 * r0)
    };
    let w = t.psf[1].radius_mm - t.psf[0].radius_mm;
    let geo: f64 = t.psf.iter().map(|b| b.geometric_per_mm2 * area(b, w)).sum();
    assert!((geo / t.geometric_efficiency - 1.0).abs() < 1e-9);
    // No photon reaches the detector through holes alone beyond the widest open direction:
    // |D| = 2d/√3 (corner to corner of a hexagon), magnified by (z + L)/L.
    let cone = 2.0 * d / 3f64.sqrt() * (z + l) / l;
    for b in &t.psf {
        if b.radius_mm - w / 2.0 > cone {
            assert_eq!(b.geometric_per_mm2, 0.0, "at {} mm", b.radius_mm);
        }
    }
    assert!(
        t.psf
            .iter()
            .any(|b| b.radius_mm > cone && b.penetrating_per_mm2 > 0.0)
    );
}

#[test]
fn report_shows_the_same_radiation_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = soller(&[
        "report",
        "examples/gamma-hegp.json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    let r = block("examples/gamma-hegp.json");
    for key in ["mu_per_mm", "effective_length_mm", "efficiency"] {
        let v = soller::units::format_sig(f(&r, key), 6);
        assert!(
            md.contains(&format!("| {v} |")),
            "{key} = {v} not in report.md"
        );
        assert!(html.contains(&v), "{key} = {v} not in report.html");
    }
    assert!(md.contains("## Radiation") && html.contains("id=\"radiation\""));
    let traced = soller::units::format_sig(f(&r["penetration"], "traced_fraction"), 6);
    assert!(md.contains(&traced));
    // The PSF with penetration as a figure: geometric against penetrating, both drawn.
    let svg = std::fs::read_to_string(dir.path().join("figures/fig-radiation-psf.svg")).unwrap();
    assert!(md.contains("figures/fig-radiation-psf.svg"));
    assert!(html.contains("id=\"fig-radiation-psf\""));
    for c in ["geometric", "penetrating", "total"] {
        assert!(svg.contains(&format!("data-component=\"{c}\"")), "{c}");
    }
    // At 364.5 keV the penetrating photons reach past the geometric cone, where the holes
    // alone deliver nothing: the figure has a tail the geometric PSF lacks.
    let psf = r["penetration"]["traced"]["psf"].as_array().unwrap();
    assert!(
        psf.iter()
            .any(|b| f(b, "geometric_per_mm2") == 0.0 && f(b, "penetrating_per_mm2") > 0.0),
        "no penetrating tail beyond the geometric cone"
    );
}

#[test]
fn soller_slits_and_neutron_collimators_give_their_divergence() {
    let dir = tempfile::tempdir().unwrap();
    let run = |radiation: &str| -> serde_json::Value {
        let p = dir.path().join("d.json");
        let design = format!(
            r#"{{"name": "s", "collimator": {{"height": "100 mm", "pitch": "1.1 mm", "wall": "0.1 mm",
            "outline": {{"rectangle": {{"width": "20 mm", "depth": "20 mm"}}}}}},
            "optics": {{"distances": ["20 cm"]}}, "radiation": {radiation}}}"#
        );
        std::fs::write(&p, design).unwrap();
        block(p.to_str().unwrap())
    };
    // Cu Kα Soller slits: 1 mm gaps, 100 mm long: FWHM atan(0.01) = 0.5729578° = 34.38'.
    let x = run(r#"{"kind": "xray-soller", "energy": "8.04 keV", "material": "tungsten"}"#);
    let dv = &x["divergence"];
    let fwhm = (1.0f64 / 100.0).atan();
    close(f(dv, "fwhm_rad"), fwhm, "rad");
    close(f(dv, "fwhm_deg"), fwhm.to_degrees(), "deg");
    close(f(dv, "fwhm_arcmin"), fwhm.to_degrees() * 60.0, "arcmin");
    close(f(dv, "base_full_deg"), 2.0 * fwhm.to_degrees(), "base");
    close(
        f(dv, "peak_transmission"),
        (1.0f64 / 1.1).powi(2),
        "open fraction",
    );
    // 8 keV in tungsten: the blades are black.
    assert!(f(dv, "blade_transmission") < 1e-30);
    assert_eq!(x["hole_convention"], "square side");
    // A neutron collimator with Gd blades: exp(−w/λ), λ = 1/(Nσ) from Sears' 49 700 b.
    let n = run(r#"{"kind": "neutron", "energy": "100 keV", "neutron_absorber": "Gd"}"#);
    let n_gd = 7.90 * 6.022_140_76e23 / 157.25;
    let lambda_mm = 10.0 / (n_gd * 49_700e-24);
    let w: f64 = 100.0 * 0.1 / 2.1;
    close(
        f(&n["divergence"], "blade_transmission"),
        (-w / lambda_mm).exp(),
        "Gd blade",
    );
    assert!(n["gamma"].is_null() && n["kind"] == "neutron");
}

#[test]
fn resolved_radiation_sections_read_back_identically() {
    for radiation in [
        r#"{"isotope": "Tc-99m", "intrinsic_resolution": "3.8 mm", "distances": ["0 cm", "10 cm"]}"#,
        r#"{"kind": "xray-soller", "energy": "8.04 keV", "material": "tungsten-printed"}"#,
        r#"{"energy": "0.2 MeV", "material": {"elements": {"W": 0.9, "Ni": 0.06, "Fe": 0.04}}, "density": "17 g/cm3", "detector_gap": "7.5 mm"}"#,
        r#"{"kind": "neutron", "energy": "100 keV", "neutron_absorber": "Cd"}"#,
    ] {
        let d = soller::design::parse_str(&design_with(radiation, "35 mm")).unwrap();
        let back = d.resolved_json().unwrap().to_string();
        let again = soller::design::parse_str(&back).unwrap();
        assert_eq!(d, again, "{radiation}");
        assert!(d.radiation.is_some());
    }
}

/// The sensitivity against a vendor's datasheet: Siemens publishes 202 cpm/µCi (91 cps/MBq)
/// for the Symbia with its LEHR collimator, Tc-99m at 10 cm (Siemens Healthineers, Symbia
/// product pages, e.g. siemens-healthineers.com/molecular-imaging/spect-ct-scanner/
/// symbia-prospecta). The LEHR's geometry is SIMIND's `SY-LEHR` record (collim.col, as
/// used by opengate and pytomography): lead, hexagonal holes 1.11 mm across flats, septa
/// 0.16 mm, length 24.05 mm. Recomputed by hand: μ = 2.688/mm, L_eff = 23.31 mm,
/// g = 0.26²·(1.11/23.31)²·(1.11/1.27)² = 1.171·10⁻⁴, × 0.89 photons per decay = 104 cps/MBq
/// = 231 cpm/µCi, 14.6 % over the datasheet. The formula (a perfect detector, no septal
/// shadow on the crystal, no energy window) is known to overshoot measured sensitivities by
/// 10–25 %: the test holds it to that band, so that a wrong K, yield or unit falls out.
#[test]
fn sensitivity_overshoots_the_symbia_lehr_datasheet_by_the_known_10_to_25_percent() {
    const DATASHEET_CPM_PER_UCI: f64 = 202.0;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("symbia.json");
    std::fs::write(
        &p,
        r#"{"name": "symbia-lehr", "collimator": {"height": "24.05 mm", "pitch": "1.27 mm",
        "wall": "0.16 mm", "lattice": "hexagonal", "outline": {"rectangle": {"width": "100 mm", "depth": "100 mm"}}},
        "radiation": {"isotope": "Tc-99m", "material": "lead", "distances": ["10 cm"]}}"#,
    )
    .unwrap();
    let r = block(p.to_str().unwrap());
    let cpm = f(&r, "sensitivity_cpm_per_uci");
    let cps = f(&r, "sensitivity_cps_per_mbq");
    close(cpm, cps * 2.22, "cpm/µCi = 2.22 × cps/MBq");
    let over = cpm / DATASHEET_CPM_PER_UCI;
    assert!(
        (1.10..=1.25).contains(&over),
        "{cpm} cpm/µCi is {over} × the datasheet's {DATASHEET_CPM_PER_UCI}"
    );
    // The hand computation above, to 1 % (μ from the tables, not rounded).
    assert!((cpm / 231.4 - 1.0).abs() < 0.01, "{cpm}");
}
