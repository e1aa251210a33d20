//! What the 2-D RCWA tests share: running a reference script of tests/py on a list of cases,
//! comparing one solve's s and p figures against a reference's keys, and reading
//! `soller wave --json`.

use std::io::Write;
use std::process::{Command, Stdio};

/// `soller wave` on the 1.2 µm lattice (a = 0.8 µm, H = 2 µm, 500 nm, θ = 0 and 4°,
/// `--orders 5`, black resin) with `extra` flags, as JSON; asserts success and that the RCWA
/// keys are there.
pub fn wave_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "wave",
        "--pitch",
        "1.2um",
        "--hole",
        "0.8um",
        "--height",
        "2um",
        "--wavelength",
        "500nm",
        "--angles",
        "0,4",
        "--orders",
        "5",
        "--json",
    ];
    args.extend_from_slice(extra);
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(&args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "angles_deg",
        "transmission",
        "transmission_s",
        "transmission_p",
        "transmission_0th",
        "transmission_hole",
        "orders",
        "convergence",
        "method",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    v
}

/// The unpolarised T the JSON reports at angle `i`: the number where converged, else the
/// unconverged estimate (asserting that `transmission` is null exactly there).
pub fn reported_transmission(v: &serde_json::Value, i: usize) -> f64 {
    let t = v["transmission"][i].as_f64();
    let c = v["convergence"]["converged_at"][i].as_bool().unwrap();
    assert_eq!(t.is_some(), c);
    t.or(v["convergence"]["unconverged_estimate"][i].as_f64())
        .unwrap()
}

use soller::wave::Diffraction2d;

/// Runs a reference script on the cases (JSON list on stdin), returns its JSON list.
pub fn run_python(script: &str, cases: &[String]) -> Vec<serde_json::Value> {
    let py = std::env::var("SOLLER_PYTHON")
        .expect("SOLLER_PYTHON must point at the test venv (scripts/setup-test-env.sh)");
    let path = format!("{}/tests/py/{script}", env!("CARGO_MANIFEST_DIR"));
    let mut child = Command::new(py)
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(format!("[{}]", cases.join(",")).as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{script} failed");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v.as_array().unwrap().clone()
}

/// Asserts T, T_0th and R of s and p against the reference's `Ts, Tp, T0s, T0p, Rs, Rp`
/// within `abs + rel·reference`; `label` names the case and the reference in messages.
pub fn assert_matches(label: &str, d: &Diffraction2d, r: &serde_json::Value, abs: f64, rel: f64) {
    for (ours, key) in [
        (d.s.transmission, "Ts"),
        (d.p.transmission, "Tp"),
        (d.s.transmission_0th, "T0s"),
        (d.p.transmission_0th, "T0p"),
        (d.s.reflection, "Rs"),
        (d.p.reflection, "Rp"),
    ] {
        let want = r[key].as_f64().unwrap();
        eprintln!("{label} {key}: ours {ours} reference {want}");
        assert!(
            (ours - want).abs() < abs + rel * want,
            "{label} {key}: ours {ours} vs {want}"
        );
    }
}
