//! The readable table `soller optics` prints: one row per figure with its value, unit and
//! equation, values in engineering notation ([`crate::units::format_number`]).

use super::*;

/// Renders a report as the readable table `soller optics` prints: one row per figure with
/// its value, unit and equation.
pub fn render_table(r: &OpticsReport) -> String {
    use std::fmt::Write;
    let i = &r.inputs;
    let mut s = String::new();
    let bend = match i.bend_radius_mm {
        None => "flat".to_string(),
        Some(rad) => format!(
            "bent, r = {} (κ = {} 1/mm)",
            format_length(rad),
            round_sig(i.curvature_per_mm, 6)
        ),
    };
    let shape = match i.hole_shape {
        HoleShape::Square => "square holes, square lattice",
        HoleShape::Hexagon => "hexagonal holes, hexagonal lattice",
        HoleShape::Circle => "round holes, square lattice",
    };
    let _ = writeln!(
        s,
        "H = {}, w = {}, g = {}, a = w − g = {}; {bend}; {shape}",
        format_length(i.height_mm),
        format_length(i.pitch_mm),
        format_length(i.wall_mm),
        format_length(i.hole_mm)
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<34} {:>14}  {:<5} equation",
        "quantity", "value", "unit"
    );
    let mut row = |name: &str, v: f64, unit: &str, eq: &str| {
        let _ = writeln!(s, "{name:<34} {:>14}  {unit:<5} {eq}", format_number(v));
    };
    row("collimation angle α", r.alpha_deg, "deg", "Eq. 1");
    row(
        "collimation angle α, flat",
        r.alpha_flat_deg,
        "deg",
        "Eq. 1, κ = 0: 2·atan(a/H)",
    );
    if let Some(c) = r.alpha_corners_deg {
        row(
            "collimation angle α, across corners",
            c,
            "deg",
            "Eq. 1 with the hexagon's corner width 2a/√3",
        );
    }
    let beta_note = if i.width_mm.is_none() && i.bend_radius_mm.is_some() {
        "Eq. 2: W·κ (no width given: 0)"
    } else {
        "Eq. 2: W·κ"
    };
    row("bend angle β", r.beta_deg, "deg", beta_note);
    row("field of view", r.fov_deg, "deg", "Eq. 2: α + |β|");
    row(
        "transmitted fraction f (1D)",
        r.transmission_1d,
        "1",
        "Eq. 5: (w − g)/(2w)",
    );
    row(
        "open-area fraction (2D)",
        r.open_area_fraction,
        "1",
        "hole area / cell area",
    );
    row(
        "numerical aperture NA",
        r.numerical_aperture,
        "1",
        "Eq. 6: sin(α/2)",
    );
    row(
        "light gathering L",
        r.light_gathering,
        "1",
        "Eq. 6: (NA·f)²",
    );
    row(
        "light gathering L, paper rounding",
        r.light_gathering_paper,
        "1",
        "Eq. 6: round(NA·f, 3)²",
    );
    row(
        "light-gathering bound",
        r.light_gathering_bound,
        "1",
        "Eq. 6: NA²/4 (g → 0)",
    );
    for b in &r.blur {
        row(
            &format!("blur diameter b at d = {}", format_length(b.distance_mm)),
            b.diameter_mm,
            "mm",
            "Eq. 3: 2·tan(α/2)·d, PSF base width",
        );
        row(
            &format!("blur FWHM at d = {}", format_length(b.distance_mm)),
            b.fwhm_mm,
            "mm",
            "≈ b/2",
        );
    }
    for c in &r.ray_count {
        row(
            &format!("ray-count f at d = {}", format_length(c.distance_mm)),
            c.transmission_1d,
            "1",
            "Eq. 4, exact 1D count, emitter over a hole",
        );
    }
    for d in &r.diffraction {
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} the paper's criterion: hole {} µm vs 3.68λ/(2π) = {} µm, lowest mode = {} µm",
            format!(
                "paper's cut-off at λ = {} nm",
                round_sig(d.wavelength_nm, 6)
            ),
            if d.ok { "ok" } else { "BELOW CUT-OFF" },
            "",
            round_sig(d.hole_um, 6),
            round_sig(d.paper_cutoff_um, 6),
            round_sig(d.mode_cutoff_um, 6)
        );
    }
    for w in &r.wave {
        let dir = w.direction.map_or(String::new(), |d| {
            format!(
                ", {d}: a = {} µm, α = {}°",
                round_sig(w.hole_um, 4),
                round_sig(w.alpha_geometric_deg, 4)
            )
        });
        let fwhm = w
            .acceptance_fwhm_deg
            .map_or("> 178".to_string(), |f| format!("{}", round_sig(f, 4)));
        let command = || {
            crate::optics::wave_command(
                w,
                r.inputs.height_mm,
                r.inputs.pitch_mm,
                r.inputs.hole_shape,
                r.wall_index,
            )
        };
        let figures = match w.source {
            _ if w.converged == Some(false) => format!(
                "{} not converged at {} orders (change {}): no wave figure; `{}`",
                w.source,
                w.orders.unwrap_or(0),
                round_sig(w.convergence_delta.unwrap_or(0.0), 3),
                command()
            ),
            "simulation" | "rcwa" | "rcwa-1d" => format!(
                "wave T(0) = {}, wave FWHM {}° vs geometric {}° ({}, walls {})",
                round_sig(w.transmission_normal, 4),
                fwhm,
                round_sig(w.acceptance_fwhm_geometric_deg, 4),
                match w.orders {
                    Some(n) => format!("{}, {n} orders, per hole", w.source),
                    None => "BPM of one hole".to_string(),
                },
                r.wall_index
            ),
            "geometric" => format!(
                "geometry holds: FWHM {}° (geometric)",
                round_sig(w.acceptance_fwhm_geometric_deg, 4)
            ),
            _ => format!(
                "wave model not run here ({}): geometric FWHM {}°; `{}`",
                w.note.as_deref().unwrap_or("too costly for the summary"),
                round_sig(w.acceptance_fwhm_geometric_deg, 4),
                command()
            ),
        };
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} N_F = a²/(λH) = {}, λ/a = {}°, {figures}",
            format!("wave at λ = {} nm{dir}", round_sig(w.wavelength_nm, 6)),
            w.regime.as_str(),
            "",
            round_sig(w.fresnel_number, 4),
            round_sig(w.diffraction_half_angle_deg, 4),
        );
    }
    for w in &r.wave_warnings {
        let _ = writeln!(s, "WARNING: {w}");
    }
    for p in &r.pinhole {
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} sqrt(2.44·λ·d), comparison",
            format!(
                "pinhole, λ = {} nm, d = {}",
                round_sig(p.wavelength_nm, 6),
                format_length(p.distance_mm)
            ),
            round_sig(p.diameter_mm, 6),
            "mm"
        );
    }
    s
}
