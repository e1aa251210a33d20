//! Which solver a wave query runs, and the RCWA curve's acceptance figure.
//!
//! `auto` decides by the lattice period over the wavelength: the 2-D RCWA while its default
//! orders fit ([`AUTO_2D_MAX_PERIOD_WAVELENGTHS`]), the 1-D RCWA of the slit lattice above,
//! and the scalar BPM of one hole when no lattice (pitch) is given. The choice and its reason
//! are returned together so that every front end states the same sentence.

use super::WaveError;
use super::rcwa1d::CurvePoint;
use crate::model::Lattice;

/// Largest Λ/λ that `auto` sends to the 2-D RCWA: its default orders per axis,
/// 2·(⌈Λ/λ⌉ + 3) + 1, refined, stay within [`super::MAX_ORDERS_AXIS_2D`].
pub const AUTO_2D_MAX_PERIOD_WAVELENGTHS: f64 = 8.0;

/// The solver of a wave query.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The 2-D RCWA of the lattice of holes (square or hexagonal).
    Rcwa,
    /// The 1-D RCWA of the lattice of slits.
    Rcwa1d,
    /// The scalar split-step model of one hole.
    Bpm,
}

impl Method {
    /// `rcwa`, `rcwa-1d` or `bpm`, as the CLI spells it.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Rcwa => "rcwa",
            Method::Rcwa1d => "rcwa-1d",
            Method::Bpm => "bpm",
        }
    }

    /// The lattice's open fraction in this solver's geometry: (a/Λ)² for the 2-D lattice,
    /// a/Λ for slits (and for the BPM's slit-like hole).
    pub fn open_fraction(self, hole: f64, pitch: f64) -> f64 {
        match self {
            Method::Rcwa => (hole / pitch).powi(2),
            Method::Rcwa1d | Method::Bpm => hole / pitch,
        }
    }
}

const NOTE_2D: &str = "rcwa: rigorous (vector) 2-D solution of the square lattice of square \
                       holes of side a and pitch Λ (crosstalk between holes included)";
const NOTE_HEX: &str = "rcwa: rigorous (vector) 2-D solution of the hexagonal lattice of \
                        hexagonal holes, a across flats, flats facing the neighbours, pitch Λ \
                        (crosstalk between holes included)";
const NOTE_1D: &str =
    "rcwa-1d: rigorous (vector) solution of a lattice of slits of width a and pitch Λ";

/// The RCWA that `auto` picks for a lattice of pitch `pitch` at `wavelength`: the 2-D one
/// while Λ/λ ≤ [`AUTO_2D_MAX_PERIOD_WAVELENGTHS`], else the 1-D slit lattice. [`choose`] and
/// the optics summary's rows both read this rule.
pub fn auto_rcwa(pitch: f64, wavelength: f64) -> Method {
    if pitch / wavelength <= AUTO_2D_MAX_PERIOD_WAVELENGTHS {
        Method::Rcwa
    } else {
        Method::Rcwa1d
    }
}

/// The solver for `requested` (`rcwa`, `rcwa-1d`, `bpm`, or `auto` / none), with the sentence
/// that states the choice; `lattice` picks the 2-D RCWA's geometry (the same Λ/λ rule for
/// both). Errors name `method`: an unknown name, or an RCWA without a pitch.
pub fn choose(
    requested: Option<&str>,
    pitch: Option<f64>,
    wavelength: f64,
    lattice: Lattice,
) -> Result<(Method, String), WaveError> {
    let bad = |v: &str, limit: &str| WaveError::input("method", v, limit);
    let note_2d = match lattice {
        Lattice::Square => NOTE_2D,
        Lattice::Hexagonal => NOTE_HEX,
    };
    match requested.unwrap_or("auto") {
        "auto" => Ok(match pitch {
            Some(p) if auto_rcwa(p, wavelength) == Method::Rcwa => (
                Method::Rcwa,
                format!(
                    "auto: Λ/λ = {} ≤ {AUTO_2D_MAX_PERIOD_WAVELENGTHS}, so {note_2d}",
                    crate::units::round_sig(p / wavelength, 4)
                ),
            ),
            Some(p) => (
                Method::Rcwa1d,
                format!(
                    "auto: Λ/λ = {} > {AUTO_2D_MAX_PERIOD_WAVELENGTHS} (too many 2-D orders), \
                     so {NOTE_1D}",
                    crate::units::round_sig(p / wavelength, 4)
                ),
            ),
            None => (
                Method::Bpm,
                "auto: bpm, scalar single hole (no --pitch given, so no lattice); its error \
                 against RCWA is stated in the caveats"
                    .into(),
            ),
        }),
        "rcwa" if pitch.is_some() => Ok((Method::Rcwa, note_2d.into())),
        "rcwa-1d" if pitch.is_some() => Ok((Method::Rcwa1d, NOTE_1D.into())),
        m @ ("rcwa" | "rcwa-1d") => Err(bad(m, "needs --pitch (the lattice period)")),
        "bpm" => Ok((
            Method::Bpm,
            "bpm: scalar split-step model of one slit-like hole".into(),
        )),
        other => Err(bad(other, "expected rcwa, rcwa-1d, bpm or auto")),
    }
}

/// The acceptance FWHM, degrees, from an RCWA curve's requested angles: twice the first
/// positive angle where T falls below T(0)/2, interpolated linearly between the samples.
/// `None` unless θ = 0 and every point up to the crossing converged, and the crossing is
/// inside the angles.
pub fn acceptance_fwhm_deg(normal: &CurvePoint, points: &[CurvePoint]) -> Option<f64> {
    if !normal.converged {
        return None;
    }
    let half = normal.transmission / 2.0;
    let mut prev = (0.0, normal.transmission);
    let mut sorted: Vec<&CurvePoint> = points.iter().filter(|q| q.theta > 0.0).collect();
    sorted.sort_by(|x, y| x.theta.total_cmp(&y.theta));
    for q in sorted {
        if !q.converged {
            return None;
        }
        if q.transmission < half {
            let (t0, v0) = prev;
            let th = t0 + (v0 - half) / (v0 - q.transmission) * (q.theta - t0);
            return Some(2.0 * th.to_degrees());
        }
        prev = (q.theta, q.transmission);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_picks_by_period_over_wavelength() {
        let um = 1e-3;
        let (m, note) = choose(None, Some(2.0 * um), 0.55 * um, Lattice::Square).unwrap();
        assert_eq!(m, Method::Rcwa);
        assert!(note.contains("Λ/λ = 3.636"), "{note}");
        // 8 periods per wavelength is still 2-D, just above is not.
        assert_eq!(
            choose(Some("auto"), Some(4.4 * um), 0.55 * um, Lattice::Square)
                .unwrap()
                .0,
            Method::Rcwa
        );
        assert_eq!(
            choose(None, Some(4.41 * um), 0.55 * um, Lattice::Square)
                .unwrap()
                .0,
            Method::Rcwa1d
        );
        assert_eq!(
            choose(None, Some(42.0 * um), 0.55 * um, Lattice::Square)
                .unwrap()
                .0,
            Method::Rcwa1d
        );
        assert_eq!(
            choose(None, None, 0.55 * um, Lattice::Square).unwrap().0,
            Method::Bpm
        );
        // The hexagonal lattice by the same rule, its note naming its geometry.
        let (m, note) = choose(None, Some(4.4 * um), 0.55 * um, Lattice::Hexagonal).unwrap();
        assert_eq!(m, Method::Rcwa);
        assert!(
            note.contains("hexagonal lattice of hexagonal holes"),
            "{note}"
        );
        let (m, _) = choose(None, Some(4.41 * um), 0.55 * um, Lattice::Hexagonal).unwrap();
        assert_eq!(m, Method::Rcwa1d);
        assert_eq!(
            choose(Some("bpm"), Some(2.0 * um), 0.55 * um, Lattice::Square)
                .unwrap()
                .0,
            Method::Bpm
        );
    }

    #[test]
    fn rcwa_without_a_pitch_and_unknown_names_are_refused() {
        for (m, needle) in [
            ("rcwa", "needs --pitch"),
            ("rcwa-1d", "needs --pitch"),
            ("fdtd", "expected"),
        ] {
            let e = choose(Some(m), None, 550e-6, Lattice::Square).unwrap_err();
            assert_eq!(e.field(), Some("method"));
            assert!(e.to_string().contains(needle), "{e}");
        }
    }

    #[test]
    fn open_fraction_follows_the_geometry() {
        assert_eq!(Method::Rcwa.open_fraction(1.0, 2.0), 0.25);
        assert_eq!(Method::Rcwa1d.open_fraction(1.0, 2.0), 0.5);
    }

    fn point(deg: f64, t: f64, converged: bool) -> CurvePoint {
        CurvePoint {
            theta: deg.to_radians(),
            transmission: t,
            transmission_s: t,
            transmission_p: t,
            transmission_0th: t,
            delta: 0.0,
            converged,
        }
    }

    /// T = 1 − θ/20° sampled every 3°: half at 10°, so the FWHM is 20° exactly (linear).
    #[test]
    fn fwhm_of_a_triangle_is_exact_and_needs_converged_points() {
        let normal = point(0.0, 1.0, true);
        let pts: Vec<CurvePoint> = [12.0, 3.0, 6.0, 9.0]
            .iter()
            .map(|&d| point(d, 1.0 - d / 20.0, true))
            .collect();
        let f = acceptance_fwhm_deg(&normal, &pts).unwrap();
        assert!((f - 20.0).abs() < 1e-9, "{f}");
        let mut broken = pts.clone();
        broken[2].converged = false;
        assert_eq!(acceptance_fwhm_deg(&normal, &broken), None);
        assert_eq!(acceptance_fwhm_deg(&point(0.0, 1.0, false), &pts), None);
        // The curve never falls to half inside the angles.
        assert_eq!(acceptance_fwhm_deg(&normal, &pts[1..2]), None);
    }
}
