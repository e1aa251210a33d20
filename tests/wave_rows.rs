//! Issue 26: the optics summary's wave rows (which the verdicts, explore, the report and the
//! front ends read) are the lattice's RCWA for square lattices, one figure with `soller wave`;
//! the BPM only for the hexagonal and round holes the RCWA does not model; a lattice above the
//! summary's cost bound says so; an unconverged figure is never a pass.

use serde_json::Value;

use soller::optics::{self, HoleShape, WaveRow};
use soller::units::round_sig;
use soller::verdict::{Collimation, WaveSample, collimation};
use soller::wave::{self, Hole, Method, WallIndex};

const UM: f64 = 1e-3;

fn wave_json(args: &[&str]) -> Value {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_soller"))
        .arg("wave")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// A square lattice under the summary's bound (Λ = 0.6 µm < λ = 650 nm, a = 0.45 µm,
/// H = 1.5 µm): one row, the 2-D RCWA, whose T(0) per hole is `soller wave --method rcwa`'s
/// `transmission_hole` at θ = 0 (the same figure, to the 6 digits the command prints), at the
/// same order count, with the open fraction (a/Λ)².
/// Computed once for the tests of this file (a minute of CPU in a debug build).
fn small_row() -> WaveRow {
    static ROW: std::sync::OnceLock<WaveRow> = std::sync::OnceLock::new();
    ROW.get_or_init(compute_small_row).clone()
}

fn compute_small_row() -> WaveRow {
    let rows = optics::wave_rows(
        1.5 * UM,
        0.6 * UM,
        0.45 * UM,
        HoleShape::Square,
        &[650e-6],
        WallIndex::BLACK_RESIN,
    )
    .unwrap();
    assert_eq!(rows.len(), 1);
    rows[0].clone()
}

#[test]
fn a_square_lattice_row_is_the_rcwa_that_soller_wave_prints() {
    let r = small_row();
    assert_eq!(r.source, "rcwa", "{r:?}");
    assert!(r.is_simulated() && r.is_rcwa());
    let v = wave_json(&[
        "--hole",
        "0.45um",
        "--pitch",
        "0.6um",
        "--height",
        "1.5um",
        "--wavelength",
        "650nm",
        "--method",
        "rcwa",
        "--angles",
        "0",
    ]);
    assert_eq!(v["orders"].as_u64(), r.orders.map(|n| n as u64));
    let converged = v["convergence"]["converged"].as_bool().unwrap();
    assert!(converged, "{v}");
    assert!(r.converged.is_some());
    assert_eq!(
        v["transmission_hole"][0].as_f64().unwrap(),
        round_sig(r.transmission_normal, 6),
        "{r:?} vs {v}"
    );
    // Per cell, the command's `transmission_normal`, is the row's T(0) times (a/Λ)².
    let open = (0.45f64 / 0.6).powi(2);
    assert_eq!(
        v["transmission_normal"].as_f64().unwrap(),
        round_sig(r.transmission_normal * open, 6)
    );
    // The acceptance, when the search found it, is wider than geometry at N_F = 0.21.
    if r.converged == Some(true) {
        let f = r.acceptance_fwhm_deg.unwrap();
        assert!(f > r.acceptance_fwhm_geometric_deg, "{r:?}");
    }
}

/// An unconverged RCWA figure is no evidence: the same row marked unconverged gives
/// `unverified` (no PASS, no wave factor), whatever its T(0) and FWHM.
#[test]
fn an_unconverged_row_gives_no_bare_pass() {
    let mut r = small_row();
    r.regime = wave::Regime::Transitional;
    r.transmission_normal = 0.9;
    r.acceptance_fwhm_deg = Some(10.0);
    r.converged = Some(true);
    assert_eq!(
        collimation(&[WaveSample::of_row(&r)]),
        (Collimation::Wave, Some(0.9))
    );
    r.converged = Some(false);
    let s = WaveSample::of_row(&r);
    assert!(s.simulated && !s.converged);
    assert_eq!(collimation(&[s]), (Collimation::Unverified, None));
}

/// The 300 µm plate (Λ = 41 µm, Λ/λ = 63–91): the 1-D RCWA of the slit lattice is what `auto`
/// picks, and its cost is above the summary's bound, so the rows say so rather than fall back
/// on the single-hole BPM; the verdict is unverified.
#[test]
fn thin_300um_rows_name_the_rcwa_1d_and_its_cost() {
    let design = soller::design::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/thin-300um.json"),
    )
    .unwrap();
    let fig = soller::evaluate::figures(&design).unwrap();
    for w in &fig.optics.wave {
        let l = w.wavelength_nm * 1e-6;
        assert_eq!(
            optics::row_method(41.0 * UM, HoleShape::Square, l),
            Method::Rcwa1d
        );
        assert!(wave::lattice_work(Method::Rcwa1d, 41.0 * UM, l) > wave::RCWA_SUMMARY_WORK);
        assert_eq!(w.source, "not-simulated");
        assert!(w.note.as_deref().unwrap().contains("rcwa-1d"), "{w:?}");
    }
    assert_eq!(
        fig.assessment.verdicts.collimation,
        soller::evaluate::Collimation::Unverified
    );
}

/// Hexagonal holes are not in the RCWA: their rows stay the BPM of one hole (`simulation`),
/// the same figure as before, whatever the pitch.
#[test]
fn hexagonal_rows_stay_the_bpm() {
    let (a, h, l) = (1.0 * UM, 4.0 * UM, 650e-6);
    let rows = optics::wave_rows(
        h,
        2.0 * UM,
        a,
        HoleShape::Hexagon,
        &[l],
        WallIndex::BLACK_RESIN,
    )
    .unwrap();
    let other = optics::wave_rows(
        h,
        3.0 * UM,
        a,
        HoleShape::Hexagon,
        &[l],
        WallIndex::BLACK_RESIN,
    )
    .unwrap();
    assert_eq!(rows, other);
    let flats = &rows[0];
    assert_eq!(flats.source, "simulation");
    assert_eq!(flats.converged, None);
    let acc = wave::acceptance(&Hole::new(a, h, l, WallIndex::BLACK_RESIN).unwrap()).unwrap();
    assert_eq!(flats.transmission_normal, acc.transmission_normal);
    assert_eq!(flats.acceptance_fwhm_deg, acc.fwhm_deg);
}
