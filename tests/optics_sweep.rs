//! Fig. 9: α against curvature for the design's height and two others.

use std::process::Command;

#[test]
fn sweep_reproduces_fig9_claims() {
    let a0 = 15.19f64.to_radians();
    let heights = soller::optics::sweep_heights(6.0);
    assert_eq!(heights, [6.0, 0.3, 0.0075]);
    let rows = soller::optics::bend_sweep(a0, &heights, 0.016, 16);
    assert_eq!(rows.len(), 17);
    let last = rows.last().unwrap();
    let r6 = last.ratio[0].unwrap();
    let r300 = last.ratio[1].unwrap();
    // The paper: < 5 % at 6 mm, < 0.3 % at 300 µm, at κ = 0.016 mm⁻¹.
    assert!(r6 > 1.0 && r6 < 1.05, "{r6}");
    assert!(r300 > 1.0 && r300 < 1.003, "{r300}");
    // Independent first-order estimate α_κ/α_0 ≈ 1 + H·κ/2 (optics.md).
    for (h, q) in heights.iter().zip(&last.ratio) {
        let est = 1.0 + h * 0.016 / 2.0;
        assert!(
            (q.unwrap() - est).abs() < 1e-3,
            "H = {h}: {} vs {est}",
            q.unwrap()
        );
    }
    // Flat row: ratio exactly 1 for every height.
    assert!(
        rows[0]
            .ratio
            .iter()
            .all(|q| (q.unwrap() - 1.0).abs() < 1e-12)
    );
}

#[test]
fn optics_sweep_bend_flag_prints_the_table_as_json() {
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args([
            "optics", "--height", "6 mm", "--pitch", "1.6 mm", "--wall", "0.8 mm",
        ])
        .args(["--width", "200 mm", "--sweep-bend", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["bend_sweep"]["rows"].as_array().unwrap();
    // W = 200 mm bent to 180° is κ = π/200 = 0.0157 mm⁻¹, below the paper's 0.016 range end.
    let kmax = rows.last().unwrap()["curvature_per_mm"].as_f64().unwrap();
    assert!((kmax - 0.016).abs() < 1e-12, "{kmax}");
    assert!(v["alpha_deg"].is_number());
}
