//! The radiation figures as the readable table `soller optics --design F` prints (and the
//! report's radiation section reads the same rows).

use super::RadiationReport;

/// One row: quantity, value, unit, where it comes from.
pub struct Row {
    /// The quantity.
    pub quantity: String,
    /// Its value, formatted.
    pub value: String,
    /// Its unit.
    pub unit: &'static str,
    /// The formula or source.
    pub source: String,
}

fn row(quantity: impl Into<String>, value: String, unit: &'static str, source: &str) -> Row {
    Row {
        quantity: quantity.into(),
        value,
        unit,
        source: source.to_string(),
    }
}

fn g6(x: f64) -> String {
    crate::units::format_sig(x, 6)
}

/// The rows of the table.
pub fn rows(r: &RadiationReport) -> Vec<Row> {
    let mut v = vec![
        row("kind", r.kind.key().to_string(), "", ""),
        row(
            "energy",
            g6(r.energy_kev),
            "keV",
            r.isotope.unwrap_or("radiation.energy"),
        ),
        row("material", r.material.clone(), "", ""),
        row("density ρ", g6(r.density_g_cm3), "g/cm³", ""),
        row(
            "μ/ρ",
            g6(r.mass_attenuation_cm2_g),
            "cm²/g",
            "Elam tables (xraydb), total with coherent",
        ),
        row("μ", g6(r.mu_per_mm), "1/mm", "(μ/ρ)·ρ"),
        row(
            format!("hole d ({})", r.hole_convention),
            g6(r.hole_mm),
            "mm",
            "pitch − wall",
        ),
        row("septa t", g6(r.septa_mm), "mm", "wall"),
        row("hole length L", g6(r.length_mm), "mm", "height"),
        row(
            "effective length L_eff",
            g6(r.effective_length_mm),
            "mm",
            "L − 2/μ",
        ),
    ];
    for res in &r.resolution {
        v.push(row(
            format!("R_g at z = {} mm", g6(res.distance_mm)),
            g6(res.geometric_fwhm_mm),
            "mm",
            "d·(L_eff + z + c)/L_eff, FWHM",
        ));
        if let Some(s) = res.system_fwhm_mm {
            v.push(row(
                format!("R_sys at z = {} mm", g6(res.distance_mm)),
                g6(s),
                "mm",
                "√(R_g² + R_i²), FWHM",
            ));
        }
    }
    v.push(row(
        "efficiency g",
        g6(r.efficiency),
        "1",
        &format!("K²·(d/L_eff)²·(d/(d+t))², K = {}", r.k),
    ));
    if let (Some(a), Some(b)) = (r.sensitivity_cps_per_mbq, r.sensitivity_cpm_per_uci) {
        v.push(row(
            "sensitivity",
            g6(a),
            "cps/MBq",
            "g × photons per decay",
        ));
        v.push(row(
            "sensitivity",
            g6(b),
            "cpm/µCi",
            "g × photons per decay",
        ));
    }
    let p = &r.penetration;
    v.push(row(
        "shortest septal path w",
        g6(p.shortest_path_mm),
        "mm",
        "L·t/(2d + t)",
    ));
    v.push(row(
        "penetration, analytic",
        g6(p.analytic_fraction),
        "1",
        "exp(−μw)",
    ));
    v.push(row(
        "penetration, traced",
        g6(p.traced_fraction),
        "1",
        "detected photons that crossed a septum (traced lattice)",
    ));
    v.push(row(
        "septa for 5 %",
        r.septa_for_5pct_mm.map_or("none (L ≤ 3/μ)".into(), g6),
        "mm",
        "(6d/μ)/(L − 3/μ)",
    ));
    if let Some(d) = &r.divergence {
        v.push(row(
            "divergence FWHM (full angle)",
            g6(d.fwhm_deg),
            "deg",
            "atan(d/L)",
        ));
        v.push(row(
            "divergence FWHM",
            g6(d.fwhm_arcmin),
            "arcmin",
            "atan(d/L)",
        ));
        v.push(row("divergence FWHM", g6(d.fwhm_rad), "rad", "atan(d/L)"));
        v.push(row(
            "transmission base (full angle)",
            g6(d.base_full_deg),
            "deg",
            "2·atan(d/L), triangular profile",
        ));
        v.push(row(
            "peak transmission",
            g6(d.peak_transmission),
            "1",
            "open fraction (d/(d+t))²",
        ));
        if let Some(b) = d.blade_transmission {
            v.push(row(
                "blade transmission",
                g6(b),
                "1",
                "exp(−w/λ_abs) or exp(−μw)",
            ));
        }
    }
    for c in &r.fabrication {
        v.push(row(
            format!("process {}", c.preset.key),
            format!(
                "{} (margin {})",
                if c.pass { "ok" } else { "too thin" },
                g6(c.margin)
            ),
            "",
            &format!(
                "min septum {} mm; as made: t = {} mm, g = {}",
                g6(c.preset.min_septum_mm.value),
                g6(c.made_septum_mm),
                c.made_efficiency.map_or("none".into(), g6)
            ),
        ));
    }
    v
}

/// The table as text.
pub fn render_table(r: &RadiationReport) -> String {
    let rows = rows(r);
    let wq = rows
        .iter()
        .map(|r| r.quantity.chars().count())
        .max()
        .unwrap_or(0);
    let wv = rows
        .iter()
        .map(|r| r.value.chars().count())
        .max()
        .unwrap_or(0);
    let mut s = String::from("radiation\n");
    for r in &rows {
        let pad_q = wq - r.quantity.chars().count();
        let pad_v = wv - r.value.chars().count();
        let line = format!(
            "{}{}  {}{}  {:<7} {}",
            r.quantity,
            " ".repeat(pad_q),
            " ".repeat(pad_v),
            r.value,
            r.unit,
            r.source
        );
        s.push_str(line.trim_end());
        s.push('\n');
    }
    for n in &r.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s
}
