//! The report's context: every table, figure and statistic a template may show, computed
//! from the design, the build's typed [`Summary`] and the LC outputs in memory.
//!
//! [`context`] computes every table and figure in one pass over the design's optics report,
//! PSF simulation, fabrication report and (when given) the build's summary; everything a
//! template sees is a string already formatted with its unit, so templates do no arithmetic.
//!
//! # Files
//!
//! * this file: [`context`], the tables and figures;
//! * `rows`: the serialisable rows and sections a template reads;
//! * `sections`: the mesh section (from the build's summary) and the LC section;
//! * `notes`: the PSF caption's notes and the report's stated assumptions.

mod notes;
mod rows;
mod sections;

use crate::build::{LcFigures, Summary};
use crate::design::Design;
use crate::model::{Lattice, Outline};
use crate::units::{format_length, round_sig};

use super::{ReportError, plots};
pub use notes::assumptions;
use notes::psf_caption_extra;
pub use rows::{
    DesignRow, DiffractionRow, FabCheckRow, FabRow, Figure, FileRow, LcSection, MeshStats,
    OpticsRow, PsfRow, ReportContext,
};
use sections::{lc_section, mesh_stats};

pub(super) fn six_sig(v: f64) -> String {
    crate::units::format_number(v)
}

/// Builds the context of a report.
/// What the report shows of the one evaluation: the build's (its summary carries it) or, for
/// `soller report` alone, the design's figures; the report derives no verdict of its own.
pub fn evaluation_of(
    design: &Design,
    build: Option<&Summary>,
) -> Result<
    (
        crate::optics::OpticsReport,
        crate::fab::FabReport,
        crate::evaluate::Verdicts,
        Option<crate::radiation::RadiationReport>,
    ),
    ReportError,
> {
    Ok(match build {
        Some(s) => (
            s.optics.clone(),
            s.fabrication.clone(),
            s.verdicts.clone(),
            s.radiation.clone(),
        ),
        None => {
            let f = crate::evaluate::figures(design).map_err(ReportError::evaluate)?;
            let v = f.assessment.verdicts();
            (f.optics, f.assessment.fabrication, v, f.radiation)
        }
    })
}

/// The report's rows, figures and sentences for `design` (and its build's summary).
pub fn context(
    design: &Design,
    build: Option<&Summary>,
    lc: Option<&LcFigures>,
) -> Result<ReportContext, ReportError> {
    let c = &design.collimator;
    let (r, fab, verdicts, radiation) = evaluation_of(design, build)?;
    let a = c.hole_width();
    let shape = match c.lattice {
        Lattice::Square => "square holes on a square lattice",
        Lattice::Hexagonal => "hexagonal holes on a hexagonal lattice",
    };
    let outline = match c.outline {
        Outline::Rectangle { width, depth } => {
            format!("{} × {}", format_length(width), format_length(depth))
        }
        Outline::Circle { diameter } => format!("disc Ø {}", format_length(diameter)),
    };
    let bend = c.bend_radius.map_or("flat".to_string(), |r| {
        format!("bent to r = {}", format_length(r))
    });
    let headline = format!(
        "H = {}, w = {}, g = {}, α = {}°; {shape}; {outline}; {bend}",
        format_length(c.height),
        format_length(c.pitch),
        format_length(c.wall),
        round_sig(c.alpha_deg, 5)
    );
    let row = |q: &str, s: &str, v: String, n: &str| DesignRow {
        quantity: q.into(),
        symbol: s.into(),
        value: v,
        note: n.into(),
    };
    let mut design_rows = vec![
        row("plate height", "H", format_length(c.height), ""),
        row("hole pitch", "w", format_length(c.pitch), "hole + wall"),
        row("wall thickness", "g", format_length(c.wall), ""),
        row(
            "hole width",
            "a",
            format_length(a),
            "a = w − g (across flats for hexagons)",
        ),
        row(
            "collimation angle",
            "α",
            format!("{}°", six_sig(c.alpha_deg)),
            "Eq. 1, with curvature when bent",
        ),
        row("lattice", "", shape.into(), ""),
        row(
            "outline",
            "",
            outline,
            "centred on the origin; x is the bend direction",
        ),
        row(
            "border",
            "",
            format_length(c.border),
            "solid rim; holes lie inside the outline shrunk by it",
        ),
        row(
            "bend radius",
            "r",
            c.bend_radius.map_or("— (flat)".into(), format_length),
            "LC side, about the y axis; > 0 convex",
        ),
        row(
            "wavelengths",
            "λ",
            design
                .optics
                .wavelengths
                .iter()
                .map(|&l| format_length(l))
                .collect::<Vec<_>>()
                .join(", "),
            "diffraction check",
        ),
        row(
            "emitter distances",
            "d",
            design
                .optics
                .distances
                .iter()
                .map(|&d| format_length(d))
                .collect::<Vec<_>>()
                .join(", "),
            "from the LC plane",
        ),
        row(
            "resolution target",
            "",
            design
                .optics
                .resolution_target
                .map_or("— (not set)".into(), format_length),
            "largest acceptable b (optics.resolution_target)",
        ),
        row(
            "fabrication process",
            "",
            design
                .process
                .as_ref()
                .map_or("— (not set: every preset is checked)".into(), |p| {
                    p.preset.title().to_string()
                }),
            "process section",
        ),
    ];
    design_rows.push(row(
        "mesh chord tolerance",
        "",
        format_length(design.mesh.chord_tolerance),
        "curved outlines only",
    ));

    let orow = |q: &str, s: &str, v: f64, u: &str, e: &str| OpticsRow {
        quantity: q.into(),
        symbol: s.into(),
        value: six_sig(v),
        unit: u.into(),
        equation: e.into(),
    };
    let mut optics_rows = vec![
        orow(
            "collimation angle",
            "α",
            r.alpha_deg,
            "deg",
            "Eq. 1: 2·arccos(H·√(1 − (aκ/2)²) / √(a² + a²Hκ + H²))",
        ),
        orow(
            "collimation angle, flat",
            "α₀",
            r.alpha_flat_deg,
            "deg",
            "Eq. 1, κ = 0: 2·atan(a/H)",
        ),
        orow("bend angle", "β", r.beta_deg, "deg", "Eq. 2: W·κ"),
        orow("field of view", "FOV", r.fov_deg, "deg", "Eq. 2: α + |β|"),
    ];
    if let Some(corners) = r.alpha_corners_deg {
        // A hexagon a across flats is 2a/√3 across corners: the widest acceptance.
        optics_rows.insert(
            2,
            orow(
                "collimation angle across corners (hexagon)",
                "α_c",
                corners,
                "deg",
                "Eq. 1 with the corner-to-corner width 2a/√3 (α above: across flats)",
            ),
        );
    }
    optics_rows.extend([
        orow(
            "transmitted fraction (1D)",
            "f",
            r.transmission_1d,
            "1",
            "Eq. 5: (w − g)/(2w)",
        ),
        orow(
            "open-area fraction (2D)",
            "",
            r.open_area_fraction,
            "1",
            "hole area / cell area",
        ),
        orow(
            "numerical aperture",
            "NA",
            r.numerical_aperture,
            "1",
            "Eq. 6: η·sin(α/2), η = 1",
        ),
        orow(
            "light-gathering ability",
            "L",
            r.light_gathering,
            "1",
            "Eq. 6: (NA·f)²",
        ),
        orow(
            "light-gathering ability, paper's rounding",
            "L",
            r.light_gathering_paper,
            "1",
            "Eq. 6: round(NA·f, 3)²",
        ),
        orow(
            "light-gathering bound",
            "",
            r.light_gathering_bound,
            "1",
            "Eq. 6: NA²/4 (g → 0)",
        ),
    ]);
    for (b, rc) in r.blur.iter().zip(&r.ray_count) {
        let d = format_length(b.distance_mm);
        optics_rows.push(orow(
            &format!("blur diameter at d = {d}"),
            "b",
            b.diameter_mm,
            "mm",
            "Eq. 3: 2·tan(α/2)·d (PSF base width)",
        ));
        optics_rows.push(orow(
            &format!("blur FWHM at d = {d}"),
            "",
            b.fwhm_mm,
            "mm",
            "≈ b/2",
        ));
        optics_rows.push(orow(
            &format!("ray-count fraction at d = {d}"),
            "f",
            rc.transmission_1d,
            "1",
            "Eq. 4: exact 1D count, emitter over a hole",
        ));
    }
    for p in &r.pinhole {
        optics_rows.push(orow(
            &format!(
                "optimal pinhole, λ = {} nm, d = {}",
                six_sig(p.wavelength_nm),
                format_length(p.distance_mm)
            ),
            "",
            p.diameter_mm,
            "mm",
            "Section 2: √(2.44·λ·d), for comparison",
        ));
    }
    let diffraction_rows: Vec<DiffractionRow> = r
        .diffraction
        .iter()
        .map(|d| DiffractionRow {
            wavelength_nm: six_sig(d.wavelength_nm),
            hole_um: six_sig(d.hole_um),
            paper_cutoff_um: six_sig(d.paper_cutoff_um),
            mode_cutoff_um: six_sig(d.mode_cutoff_um),
            margin: format!(
                "×{}",
                round_sig(d.hole_um / d.paper_cutoff_um.max(d.mode_cutoff_um), 4)
            ),
            verdict: if d.ok { "PASS" } else { "FAIL" },
            pass: d.ok,
        })
        .collect();
    let diffraction_pass = diffraction_rows.iter().all(|d| d.pass);

    // Fabrication (the evaluation's checks).
    // A note every process carries (the bent design's) is said once, under the table, after
    // the wave-optics warnings.
    let mut fab_notes: Vec<String> = fab.wave_warnings.clone();
    fab_notes.extend(
        fab.processes
            .first()
            .map(|p0| {
                p0.notes
                    .iter()
                    .filter(|n| fab.processes.iter().all(|p| p.notes.contains(n)))
                    .cloned()
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default(),
    );
    let fab_rows = fab
        .processes
        .iter()
        .map(|p| FabRow {
            process: p.title.to_string(),
            selected: p.selected,
            verdict: if p.pass { "PASS" } else { "FAIL" },
            pass: p.pass,
            binding: p.binding_field.to_string(),
            summary: p.summary.clone(),
            notes: p
                .notes
                .iter()
                .filter(|n| !fab_notes.contains(n))
                .cloned()
                .collect(),
            checks: p
                .checks
                .iter()
                .map(|k| {
                    let show = |v: f64| {
                        if k.unit == "mm" {
                            format_length(v)
                        } else {
                            six_sig(v)
                        }
                    };
                    FabCheckRow {
                        what: k.what.clone(),
                        value: show(k.value),
                        limit: show(k.limit),
                        source: k.source.label().to_string(),
                        verdict: if k.pass { "PASS" } else { "FAIL" },
                        pass: k.pass,
                        binding: k.id == p.binding,
                    }
                })
                .collect(),
        })
        .collect();
    let fab_feasible = if fab.feasible.is_empty() {
        "none of the presets".to_string()
    } else {
        fab.feasible.join(", ")
    };

    // Figures.
    let (panels, psf_skipped) = plots::simulate_panels(design)?;
    let psf_rows = panels
        .iter()
        .map(|p| {
            let s = &p.average.stats;
            PsfRow {
                distance: format_length(s.distance_mm),
                eq3_b: format_length(s.eq3_blur_diameter_mm),
                support: format_length(s.support_x_mm),
                pixel: format_length(s.pixel_mm),
                fraction: six_sig(s.transmitted_fraction_x),
                eq5_f: six_sig(s.eq5_transmission_1d),
                vs_open_plane: six_sig(s.light_gathered_vs_open_plane),
                vs_open_support: six_sig(s.light_gathered_vs_open_support),
            }
        })
        .collect();
    let mut figures = Vec::new();
    let mut fig = |id: &str, title: &str, caption: String, svg: String| {
        let number = figures.len() + 1;
        figures.push(Figure {
            id: id.into(),
            number,
            title: title.into(),
            caption,
            svg,
            file: format!("figures/{id}.svg"),
        });
    };
    fig(
        "fig-section",
        "Cross-section",
        format!(
            "Three cells through the hole centres, to scale; the half walls at the ends are where the section is cut (dashed). The orange rays are the steepest that pass one hole of the flat plate; they make α₀/2 = atan(a/H) = {}° with the hole axis (α₀ = {}°).{}",
            round_sig(r.alpha_flat_deg / 2.0, 5),
            round_sig(r.alpha_flat_deg, 5),
            match c.bend_radius {
                Some(rad) => format!(
                    " Bent to r = {}, Eq. 1 gives α = {}°.",
                    format_length(rad),
                    round_sig(r.alpha_deg, 5)
                ),
                None => String::new(),
            }
        ),
        plots::cross_section(design),
    );
    fig(
        "fig-light-gathering",
        "Light gathering against collimation angle (cf. the paper's Fig. 8)",
        "L = (sin(α/2)·f)² for f = 1/2 (no walls), 3/8 and 1/4 (wall = hole); this design marked. L is a figure of merit, not a measured throughput.".into(),
        plots::light_gathering(design),
    );
    fig(
        "fig-alpha-curvature",
        "Relative change of α with curvature (as the paper's Fig. 9)",
        format!(
            "α_κ/α₀ − 1 in per cent (Eq. 1) against the convex curvature κ = 1/r. Solid: this design's flat α₀ = {}° at H = {}, H/20 and H/800 (each with a = H·tan(α₀/2)), the curves `soller optics --sweep-bend` tabulates; dashed: the paper's example angles → 0°, 15.19° and 90° at H = {}. The dotted line is κ = π/W, which bends the width W = {} to 180°. The paper reports at most 5 % at H = 6 mm and 0.3 % at 300 µm up to κ = 0.016 1/mm. Curves stop where Eq. 1 is undefined.",
            round_sig(optics_flat_deg(c), 4),
            format_length(c.height),
            format_length(c.height),
            format_length(c.outline.bend_width())
        ),
        plots::alpha_curvature(design),
    );
    fig(
        "fig-blur",
        "Blur against distance",
        match design.optics.resolution_target {
            Some(t) => format!(
                "b grows linearly with the emitter distance; the resolution target {} is met up to d = {}.",
                format_length(t),
                format_length(t / (2.0 * (c.alpha_deg.to_radians() / 2.0).tan()))
            ),
            None => "b grows linearly with the emitter distance. No resolution target is set (optics.resolution_target), so no limit line is drawn.".into(),
        },
        plots::blur(design),
    );
    fig(
        "fig-psf",
        "Simulated point-spread functions (cf. the paper's Fig. 7)",
        format!(
            "Exact visibility through the lattice at {} × {} pixels, linear grey scale (white = each image's peak). Left: averaged over emitter positions across one lattice period (the shift-invariant PSF of the imaging model); middle: one emitter above a hole centre; right: profiles along x (blue: cell average, orange: single emitter), each normalised to its own peak.",
            plots::REPORT_PSF_PIXELS,
            plots::REPORT_PSF_PIXELS
        ) + &psf_caption_extra(&panels),
        plots::psf_figure(&panels)?,
    );
    // A bent plate's PSF depends on where on the film it is measured (psf.json's `field`).
    if let (Some(svg), Some(f)) = (
        plots::psf_field_chart(&panels),
        panels.iter().find_map(|p| p.average.stats.field.as_ref()),
    ) {
        fig(
            "fig-psf-field",
            "Bent plate: the blur diameter across the film",
            format!(
                "The PSF's support along the bend (arc length on the film) and across it, for an emitter on the flat scene plane at lateral position x from the apex to the field's edge ({}, half the plate's width along the bend), at each distance; dashed: Eq. 3's b. Method: {}. Why they differ (d = {}): {}",
                format_length(f.field_edge_mm),
                f.method,
                format_length(f.distance_mm),
                f.why_not_eq3
            ),
            svg,
        );
    }
    // Wave optics: T(θ) against geometry where the design is not geometric.
    let mut wave_notes: Vec<String> = super::wave::geometric_note(design).into_iter().collect();
    let (wave_fig, skipped_notes) = super::wave::figure(design)?;
    wave_notes.extend(skipped_notes);
    if let Some(wf) = wave_fig {
        fig(
            "fig-wave",
            "Angular transmission: wave model against geometry",
            wf.caption,
            wf.svg,
        );
    }
    let (preview, preview_note) = super::preview::preview_svg(c, &design.mesh)?;
    fig(
        "fig-preview",
        "3D preview of the mesh",
        format!(
            "The plate's own mesh (the triangles `soller build` writes{}), rendered by soller: isometric view from (1, −1, 1), flat-shaded, hidden surfaces removed by a z-buffer. Left: the whole plate; right: a close-up of a plate with the same cells, rim, height{} about five pitches across, which shows the cells and the rim the whole view cannot resolve. Scale bars measure along the image's horizontal.{preview_note}",
            if c.bend_radius.is_some() {
                ", bent"
            } else {
                ""
            },
            if c.bend_radius.is_some() {
                " and bend"
            } else {
                ""
            }
        ),
        preview,
    );
    if let Some(rad) = &radiation {
        let z = rad.resolution.first().map_or(0.0, |row| row.distance_mm);
        fig(
            "fig-radiation-psf",
            "Traced PSF with septal penetration",
            format!(
                "The PSF on the detector of a point source at z = {} from the collimator's source-side face, at {} keV, traced through the real lattice (averaged over the source's position against the holes): photons through the holes only (geometric) against those that crossed at least one septum (penetrating), per 10⁶ emitted photons and mm². The penetrating fraction of the detected photons is {}.",
                format_length(z),
                round_sig(rad.energy_kev, 6),
                round_sig(rad.penetration.traced_fraction, 4)
            ),
            plots::radiation_psf(rad),
        );
    }
    // The LC film's cut, shown in the LC section (the last section with a numbered figure,
    // so numbering it last keeps the numbers in document order).
    if let (Some(film), Some(_)) = (&design.lc, lc) {
        let side = film.sensing_side + 2.0 * film.chamber_depth;
        fig(
            "fig-lc-cut",
            "LC film cut layout",
            format!(
                "The film as `lc_cut.svg` and `lc_cut.dxf` cut it, seen from the collimator (x right, y up; axes in mm). The film is {} × {} (blue outline) around the {} × {} sensing area (dashed). Its {} apertures, {} per edge at a pitch of {}, are chambers {} deep between closed slits (red, cut through), each opening onto the sensing area through a neck {} wide (black, right); the slits stop {} short of the film edge, and one slit at each corner joins the last chamber of one edge to the first of the next ({} slits). Left: the whole film; right: its bottom-left corner (the dashed square on the left) enlarged.",
                format_length(side),
                format_length(side),
                format_length(film.sensing_side),
                format_length(film.sensing_side),
                4 * film.apertures_per_edge,
                film.apertures_per_edge,
                format_length(film.pitch()),
                format_length(film.chamber_depth),
                format_length(film.neck_width),
                format_length(film.bridge_width),
                4 * film.apertures_per_edge
            ),
            plots::lc_cut(film),
        );
    }

    let mesh = build.map(mesh_stats).transpose()?;
    let mut assumptions = assumptions(design);
    if !r.is_geometric() {
        // Not geometric: the first assumption (geometric optics throughout) no longer holds
        // for the PSF; say what does.
        let number = |id: &str| {
            figures
                .iter()
                .find(|f| f.id == id)
                .map_or(String::from("?"), |f| f.number.to_string())
        };
        assumptions[0] = format!(
            "Eq. 1–6, the section, Fig. {}–{} and the fabrication checks use geometric optics (opaque, absorbing walls). This design is not in the geometric regime (the wave-optics notes below): its PSFs (Fig. {}) and the camera's H use the scalar wave model's angular response of one hole instead, and the geometric figures overstate how well it collimates.",
            number("fig-light-gathering"),
            number("fig-blur"),
            number("fig-psf")
        );
    }
    assumptions.extend(psf_skipped);
    assumptions.extend(wave_notes);
    assumptions.extend(r.wave_warnings.iter().map(|w| format!("Wave optics: {w}.")));
    let mut design_json = design
        .resolved_json()
        .and_then(|v| serde_json::to_string_pretty(&v))
        .map_err(|e| ReportError::Json(e.to_string()))?;
    design_json.push('\n');
    Ok(ReportContext {
        name: design.name.clone(),
        generator: format!("soller {}", env!("CARGO_PKG_VERSION")),
        headline,
        design_rows,
        optics_rows,
        diffraction_rows,
        diffraction_pass,
        verdict: verdicts.sentence(),
        verdict_pass: verdicts.passes,
        wave_geometric: r.is_geometric(),
        wave_verdicts: if r.wave_warnings.is_empty() {
            vec![format!(
                "the scalar wave model agrees with Eq. 1–6 at every wavelength ({}).",
                r.wave
                    .iter()
                    .map(|w| format!(
                        "λ = {} nm{}: {}, N_F = {}",
                        six_sig(w.wavelength_nm),
                        // Hexagonal holes: one row across flats, one across corners.
                        w.direction.map_or(String::new(), |d| format!(" ({d})")),
                        w.regime.as_str(),
                        round_sig(w.fresnel_number, 3)
                    ))
                    .collect::<Vec<_>>()
                    .join("; ")
            )]
        } else {
            r.wave_warnings.clone()
        },
        psf_rows,
        fab_rows,
        fab_feasible,
        fab_notes,
        fab,
        figures,
        mesh,
        radiation: radiation.as_ref().map(rows::RadiationSection::of),
        lc: match (&design.lc, lc) {
            (Some(_), Some(outputs)) => Some(lc_section(outputs)),
            _ => None,
        },
        camera: None,
        assumptions,
        design_json,
    })
}

/// The flat collimation angle α₀ = 2·atan(a/H), degrees.
fn optics_flat_deg(c: &crate::model::Collimator) -> f64 {
    crate::optics::alpha_flat_rad(c.height, c.hole_width()).to_degrees()
}
