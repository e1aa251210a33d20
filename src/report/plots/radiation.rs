//! The traced PSF of a radiation collimator: geometric against penetrating component.

use crate::radiation::RadiationReport;

use crate::report::svg::{Axis, Chart, Series};

/// The PSF on the detector for a point source at the first distance, per 10⁶ emitted
/// photons and mm², against the distance from the source's projection: the photons through
/// the holes only, those that crossed at least one septum, and their sum.
pub fn radiation_psf(r: &RadiationReport) -> String {
    let psf = &r.penetration.traced.psf;
    let scale = 1e6;
    let rmax = psf.last().map_or(1.0, |b| b.radius_mm);
    let top = psf
        .iter()
        .map(|b| (b.geometric_per_mm2 + b.penetrating_per_mm2) * scale)
        .fold(0.0, f64::max);
    let mut ch = Chart::new(
        "fig-radiation-psf-svg",
        "Traced PSF: geometric against penetrating",
        Axis::nice(0.0, rmax, "distance from the source's projection (mm)"),
        Axis::nice(0.0, top.max(1e-12), "photons per 10⁶ emitted per mm²"),
    );
    let series = |name: &str, colour: usize, dashed: bool, f: &dyn Fn(f64, f64) -> f64| Series {
        name: name.into(),
        points: psf
            .iter()
            .map(|b| {
                (
                    b.radius_mm,
                    f(b.geometric_per_mm2, b.penetrating_per_mm2) * scale,
                )
            })
            .collect(),
        colour,
        dashed,
        data: vec![(
            "component".into(),
            name.split(' ').next().unwrap_or("").into(),
        )],
    };
    ch.series.push(series(
        "geometric (through the holes only)",
        0,
        false,
        &|g, _| g,
    ));
    ch.series.push(series(
        "penetrating (crossed at least one septum)",
        1,
        false,
        &|_, p| p,
    ));
    ch.series.push(series("total", 2, true, &|g, p| g + p));
    ch.render()
}
