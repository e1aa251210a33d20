//! The report's prose that depends on the design: the notes the PSF figure's caption adds
//! (shared scale, wave approximation, unresolved single-emitter images) and the assumptions
//! and approximations the report states.

use crate::design::Design;
use crate::model::Lattice;
use crate::report::plots;
use crate::units::format_length;

/// What the PSF caption adds: one scale per distance, the wave approximation, and where
/// the single-emitter image is unresolved.
pub(super) fn psf_caption_extra(panels: &[plots::PsfPanel]) -> String {
    let mut s = String::from(" Both images of one distance share one window and one scale bar.");
    // Which method drew each cell average (psf.json's `method`), one sentence per method.
    let mut methods: Vec<(String, Vec<String>)> = Vec::new();
    for p in panels {
        let st = &p.average.stats;
        let d = format_length(st.distance_mm);
        match methods.iter_mut().find(|(m, _)| *m == st.method) {
            Some((_, ds)) => ds.push(d),
            None => methods.push((st.method.clone(), vec![d])),
        }
    }
    for (m, ds) in methods {
        s.push_str(&format!(" Cell average at d = {}: {m}.", ds.join(", ")));
    }
    if let Some(a) = panels
        .iter()
        .find_map(|p| p.average.stats.approximation.clone())
    {
        s.push_str(&format!(
            " Not geometric: the PSFs use the {a}. The dashed lines still mark Eq. 3's ±b/2."
        ));
    }
    if let Some(n) = panels
        .iter()
        .flat_map(|p| p.average.stats.notes.iter())
        .find(|n| n.contains("the geometric PSF is shown"))
    {
        s.push_str(&format!(" Not geometric, yet ray visibility: {n}."));
    }
    let unresolved: Vec<String> = panels
        .iter()
        .filter(|p| p.unresolved())
        .map(|p| format_length(p.average.stats.distance_mm))
        .collect();
    if !unresolved.is_empty() {
        s.push_str(&format!(
            " At d = {} the pixel is larger than half the pitch, so the single-emitter image would be moiré: it is marked \"unresolved at this pixel size\" (averaged over a pixel it equals the cell average).",
            unresolved.join(", ")
        ));
    }
    s
}

/// The assumptions and approximations a report states.
pub fn assumptions(design: &Design) -> Vec<String> {
    let mut v: Vec<String> = vec![
        "Geometric optics: walls are opaque and absorbing (no reflections off the hole walls, no light through them); diffraction enters only through the waveguide cut-off check.".into(),
        "b (Eq. 3) is the full base width of the PSF support, b = 2·tan(α/2)·d; the FWHM of the roughly triangular profile is about b/2.".into(),
        "f (Eq. 5) is the one-dimensional, far-field transmitted fraction; close to the plate the exact ray count (Eq. 4) depends on where the emitter sits. The 2D open-area fraction (a/w)² is a different quantity.".into(),
        "L = (NA·f)² (Eq. 6) is a figure of merit for comparing designs, not a radiometric throughput; NA = sin(α/2) in air (η = 1). The PSF table gives the simulated radiometric fraction.".into(),
        "Emitters are isotropic points of unit intensity; a passing ray deposits cos θ / R² (cos³θ / d² on a flat LC).".into(),
        "The PSF simulation treats the lattice as unbounded (the outline and border are ignored) and places the emitter's foot point over a hole centre.".into(),
        "The diffraction check uses the paper's round-guide cut-off 3.68·λ/(2π) and the hole shape's lowest mode (square: λ/2); absorption and roughness tighten it further.".into(),
        "Fabrication limits are indicative (vendor typical figures, the paper, the literature, or soller defaults, as each row says); docs/fabrication.md cites each. Confirm with the fab before ordering.".into(),
    ];
    if design.collimator.bend_radius.is_some() {
        v.push("The bend is about the y axis: the LC side at radius r, the scene side at r + H, walls radial, the lattice laid out in arc length on the LC side; FOV = α + |β|.".into());
    }
    if design.collimator.lattice == Lattice::Hexagonal {
        v.push("Hexagonal holes: a is the width across flats; α uses it, so rays along the corners see a slightly wider hole.".into());
    }
    v
}
