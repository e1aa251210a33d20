//! The camera's noise: a photon budget (photo-electrons with shot and read noise), or the old
//! fixed SNR per configuration.
//!
//! # The photon budget
//!
//! Measurement i of a configuration holds n_i = k·t·(T·H·p)_i photo-electrons on average:
//! k converts the noise-free measurement (T·H·p, in the truth's units) to photo-electrons per
//! unit exposure, t is the configuration's exposure. k is fixed by `--photons N`, the mean
//! photo-electrons per measurement of the **bare film at exposure 1** on a uniform grey scene
//! of 0.5 (the training images' mean level), at each distance: the same scene and sensor, so
//! the collimated film, which passes about 1/1250 of the light at 30 mm, gets that much fewer
//! electrons at equal exposure. The count is then drawn with Poisson shot noise (exactly for
//! means under [`POISSON_EXACT_BELOW`] e⁻, as a Gaussian of variance n_i above) plus Gaussian
//! read noise σ_r, and divided by k·t again.
//!
//! The configuration's SNR is 10·log10(n̄² / (n̄ + σ_r²)), n̄ its mean photo-electrons per
//! measurement ([`snr_db`]). The default `--photons` makes the bare film 40 dB
//! ([`photons_for_snr`]), the old default SNR.
//!
//! The learned inverse is told the noise it runs at: its ridge is the mean noise variance
//! per measurement in signal units, (n̄ + σ_r²)/(k·t)² (the noise is heteroscedastic; the
//! linear inverse uses its mean, the usual LMMSE approximation).

use rand_chacha::ChaCha8Rng;

use super::scene;
use crate::model::InputError;

/// Default read noise σ_r, e⁻ RMS.
pub const DEFAULT_READ_NOISE: f64 = 10.0;
/// The bare film's SNR at exposure 1 that the default `--photons` gives, dB.
pub const DEFAULT_BARE_SNR_DB: f64 = 40.0;
/// Shot noise is drawn exactly (Poisson) below this mean, e⁻; a Gaussian above.
pub const POISSON_EXACT_BELOW: f64 = 20.0;
/// The exposure sweep's light levels: the bare film's mean photo-electrons per measurement
/// at exposure 1 (seven levels over six decades).
pub const SWEEP_LEVELS: [f64; 7] = [1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];

/// Exposure times of the two configurations (relative; the bare film's unit is `--photons`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exposure {
    /// Both at 1 (the default).
    Equal,
    /// The paper's 3:1 (collimator 300 ms, bare film 100 ms; see docs/camera.md).
    Paper,
    /// Given times.
    Custom {
        /// Exposure of the collimated film.
        collimator: f64,
        /// Exposure of the bare film.
        bare: f64,
    },
}

impl Exposure {
    /// (bare film, collimator) exposures.
    pub fn times(&self) -> (f64, f64) {
        match *self {
            Exposure::Equal => (1.0, 1.0),
            Exposure::Paper => (1.0, 3.0),
            Exposure::Custom { collimator, bare } => (bare, collimator),
        }
    }

    /// The exposure of one configuration.
    pub fn of(&self, collimator: bool) -> f64 {
        let (b, c) = self.times();
        if collimator { c } else { b }
    }

    /// The flag's value as written back (`equal`, `paper`, `collimator=3,bare=1`).
    pub fn label(&self) -> String {
        match *self {
            Exposure::Equal => "equal".into(),
            Exposure::Paper => "paper".into(),
            Exposure::Custom { collimator, bare } => format!("collimator={collimator},bare={bare}"),
        }
    }

    /// Parses `--exposure`: `equal`, `paper` or `collimator=A,bare=B` (both positive).
    pub fn parse(s: &str) -> Result<Exposure, InputError> {
        let t = s.trim();
        let bad = |why: &str| InputError::new("--exposure", t, why);
        match t {
            "equal" => return Ok(Exposure::Equal),
            "paper" => return Ok(Exposure::Paper),
            _ => {}
        }
        let (mut c, mut b) = (None, None);
        for part in t.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad("must be equal, paper or collimator=A,bare=B"))?;
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| bad("exposures must be numbers"))?;
            if !(x.is_finite() && x > 0.0) {
                return Err(bad("exposures must be finite and > 0"));
            }
            match k.trim() {
                "collimator" => c = Some(x),
                "bare" => b = Some(x),
                _ => return Err(bad("the keys are collimator and bare")),
            }
        }
        match (c, b) {
            (Some(collimator), Some(bare)) => Ok(Exposure::Custom { collimator, bare }),
            _ => Err(bad("give both collimator=A and bare=B")),
        }
    }
}

/// The noise model of a camera run.
#[derive(Debug, Clone, PartialEq)]
pub enum Noise {
    /// The photon budget (the default).
    Photons {
        /// Mean photo-electrons per measurement of the bare film at exposure 1 (`None`: the
        /// count that makes it [`DEFAULT_BARE_SNR_DB`]).
        photons: Option<f64>,
        /// Read noise σ_r, e⁻ RMS.
        read_noise: f64,
        /// The two configurations' exposures.
        exposure: Exposure,
    },
    /// The old model: Gaussian noise at this SNR (dB, ∞ for noise-free) per configuration,
    /// relative to that configuration's own signal power.
    FixedSnr(f64),
}

impl Default for Noise {
    fn default() -> Noise {
        Noise::Photons {
            photons: None,
            read_noise: DEFAULT_READ_NOISE,
            exposure: Exposure::Equal,
        }
    }
}

impl Noise {
    /// The photon-budget parameters the exposure sweep uses: this model's, or the defaults
    /// for a fixed-SNR run. (read noise, exposure).
    pub fn sweep_parameters(&self) -> (f64, Exposure) {
        match self {
            Noise::Photons {
                read_noise,
                exposure,
                ..
            } => (*read_noise, *exposure),
            Noise::FixedSnr(_) => (DEFAULT_READ_NOISE, Exposure::Equal),
        }
    }

    /// Checks the parameters; errors name the flag.
    pub fn check(&self) -> Result<(), InputError> {
        match self {
            Noise::FixedSnr(db) => {
                if db.is_nan() || *db == f64::NEG_INFINITY {
                    return Err(InputError::new(
                        "--snr",
                        format!("{db}"),
                        "must be a number of dB (inf for noise-free)",
                    ));
                }
            }
            Noise::Photons {
                photons,
                read_noise,
                exposure,
            } => {
                if let Some(p) = photons
                    && !(p.is_finite() && *p > 0.0)
                {
                    return Err(InputError::new(
                        "--photons",
                        format!("{p}"),
                        "must be a finite number of photo-electrons > 0",
                    ));
                }
                if !(read_noise.is_finite() && *read_noise >= 0.0) {
                    return Err(InputError::new(
                        "--read-noise",
                        format!("{read_noise}"),
                        "must be a finite number of electrons ≥ 0",
                    ));
                }
                let (b, c) = exposure.times();
                if !(b.is_finite() && b > 0.0 && c.is_finite() && c > 0.0) {
                    return Err(InputError::new(
                        "--exposure",
                        exposure.label(),
                        "exposures must be finite and > 0",
                    ));
                }
            }
        }
        Ok(())
    }

    /// In words, for camera.json and the report.
    pub fn describe(&self) -> String {
        match self {
            Noise::FixedSnr(db) if db.is_infinite() => "noise-free".into(),
            Noise::FixedSnr(db) => format!("fixed SNR {db} dB per configuration"),
            Noise::Photons {
                photons,
                read_noise,
                exposure,
            } => {
                let n =
                    photons.unwrap_or_else(|| photons_for_snr(DEFAULT_BARE_SNR_DB, *read_noise));
                format!(
                    "photon budget: {n:.0} e- per measurement for the bare film at exposure 1 ({} dB), read noise {read_noise} e-, exposure {}",
                    crate::units::round_sig(snr_db(n, *read_noise), 4),
                    exposure.label()
                )
            }
        }
    }
}

/// SNR of a measurement holding `electrons` photo-electrons on average with read noise
/// `read_noise` e⁻: 10·log10(n̄² / (n̄ + σ_r²)), dB.
pub fn snr_db(electrons: f64, read_noise: f64) -> f64 {
    10.0 * (electrons * electrons / (electrons + read_noise * read_noise)).log10()
}

/// The mean photo-electrons that give `snr_db` at read noise σ_r: the positive root of
/// n² − s·n − s·σ_r² = 0, s = 10^(SNR/10).
pub fn photons_for_snr(snr_db: f64, read_noise: f64) -> f64 {
    let s = 10f64.powf(snr_db / 10.0);
    0.5 * (s + (s * s + 4.0 * s * read_noise * read_noise).sqrt())
}

/// One photo-electron count of mean `mean` e⁻ plus read noise: Poisson shot noise (exact
/// below [`POISSON_EXACT_BELOW`], Gaussian above) and Gaussian read noise σ_r.
pub fn electrons(rng: &mut ChaCha8Rng, mean: f64, read_noise: f64) -> f64 {
    let mean = mean.max(0.0);
    let shot = if mean < POISSON_EXACT_BELOW {
        poisson(rng, mean)
    } else {
        mean + mean.sqrt() * scene::gaussian(rng)
    };
    shot + read_noise * scene::gaussian(rng)
}

/// A Poisson deviate of small mean `lambda` (Knuth's product of uniforms).
fn poisson(rng: &mut ChaCha8Rng, lambda: f64) -> f64 {
    use rand::Rng;
    let limit = (-lambda).exp();
    let mut k = 0.0;
    let mut p = 1.0;
    loop {
        p *= rng.r#gen::<f64>();
        if p <= limit {
            return k;
        }
        k += 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_photons_give_40_db() {
        let n = photons_for_snr(40.0, 10.0);
        assert!((snr_db(n, 10.0) - 40.0).abs() < 1e-9);
        // Independent: n² = 1e4 (n + 100) → n = 5000 + √(2.5e7 + 1e6).
        assert!((n - (5000.0 + 26e6f64.sqrt())).abs() < 1e-6, "{n}");
        // Without read noise it is the shot-noise limit √n = 100.
        assert!((photons_for_snr(40.0, 0.0) - 1e4).abs() < 1e-6);
    }

    #[test]
    fn poisson_and_gaussian_counts_have_the_right_mean_and_variance() {
        for &(mean, read) in &[(3.0, 0.0), (15.0, 2.0), (400.0, 10.0)] {
            let mut rng = scene::stream(9, 0);
            let k = 40_000;
            let v: Vec<f64> = (0..k).map(|_| electrons(&mut rng, mean, read)).collect();
            let m = v.iter().sum::<f64>() / k as f64;
            let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1) as f64;
            let want = mean + read * read;
            assert!(
                (m - mean).abs() < 4.0 * (want / k as f64).sqrt(),
                "{mean}: {m}"
            );
            assert!(
                (var / want - 1.0).abs() < 0.05,
                "{mean}: var {var} vs {want}"
            );
        }
    }

    #[test]
    fn exposure_parses_and_refuses() {
        assert_eq!(Exposure::parse("paper").unwrap().times(), (1.0, 3.0));
        assert_eq!(
            Exposure::parse("collimator=3, bare=1").unwrap().times(),
            (1.0, 3.0)
        );
        for bad in [
            "",
            "fast",
            "collimator=3",
            "collimator=0,bare=1",
            "bare=x,collimator=1",
        ] {
            let e = Exposure::parse(bad).unwrap_err();
            assert_eq!(e.field, "--exposure", "{bad}");
        }
    }
}
