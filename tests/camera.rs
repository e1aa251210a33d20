//! The camera simulation (issue 13): SSIM against scikit-image, the forward operators against
//! independent computations, the learned inverse against direct regression and its closed
//! form, the physics (collimator vs bare film, distance, α), Radon coverage, the film's
//! symmetry, determinism, and the command line's bad-input exits.
//!
//! Small films and grids keep it fast; the paper-size run is in benches/camera.rs.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use faer::Mat;
use serde_json::{Value, json};
use soller::camera::inverse::{Inverse, ridge_regression, training_moment};
use soller::camera::operator::{Blur, Forward, Kernel, Optics, Sparse};
use soller::camera::scene::{self, Image};
use soller::camera::{self, CameraOptions, metrics};
use soller::lc::Lc;
use soller::model::{Collimator, Lattice, Outline};

/// The paper's prototype collimator (H = 6 mm, w = 1.6 mm, g = 0.8 mm, α = 15.19°).
fn prototype() -> Collimator {
    collimator(6.0)
}

fn collimator(height: f64) -> Collimator {
    let (pitch, wall) = (1.6, 0.8);
    Collimator {
        height,
        pitch,
        wall,
        alpha_deg: 2.0 * ((pitch - wall) / height).atan().to_degrees(),
        lattice: Lattice::Square,
        outline: Outline::Rectangle {
            width: 48.0,
            depth: 48.0,
        },
        border: 1.0,
        bend_radius: None,
    }
}

/// A small film: 48 mm sensing side, 6 apertures per edge (pitch 8 mm), 6 fibres of
/// 1.333 mm, two samples each: 288 measurements; chamber depth 3.5 mm < p/2 (full coverage).
fn small_film() -> Lc {
    Lc {
        sensing_side: 48.0,
        apertures_per_edge: 6,
        neck_width: 0.5,
        chamber_depth: 3.5,
        bridge_width: 0.4,
        fibres_per_aperture: 6,
        fibre_diameter: 8.0 / 6.0,
        samples_per_fibre: 2,
        ..Lc::default()
    }
}

const N: usize = 16;

struct Fx {
    lc: Lc,
    t: Sparse,
    s: Mat<f64>,
    c: Mat<f64>,
}

fn fx() -> &'static Fx {
    static F: OnceLock<Fx> = OnceLock::new();
    F.get_or_init(|| {
        let lc = small_film();
        let ms = camera::film_measurements(&lc);
        let t = camera::film_transport(&lc, &ms, N);
        let s = t.gram();
        let c = training_moment(N, 3000, 11);
        Fx { lc, t, s, c }
    })
}

fn delta() -> f64 {
    fx().lc.sensing_side / N as f64
}

/// Dense X (l × m) from the operator applied to unit images.
fn dense_x(fwd: &Forward<'_>) -> Mat<f64> {
    let m = N * N;
    let l = fwd.t.t.rows;
    let mut x = Mat::<f64>::zeros(l, m);
    for j in 0..m {
        let mut e = Image::zeros(N);
        e.data[j] = 1.0;
        let col = fwd.apply(&e);
        for i in 0..l {
            x[(i, j)] = col[i];
        }
    }
    x
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

// ---------------------------------------------------------------------------------------
// SSIM
// ---------------------------------------------------------------------------------------

#[test]
fn ssim_and_psnr_equal_scikit_image() {
    let Ok(py) = std::env::var("SOLLER_PYTHON") else {
        panic!("SOLLER_PYTHON must point at the test venv (scripts/setup-test-env.sh)");
    };
    let mut pairs = Vec::new();
    let mut ours = Vec::new();
    let mut rng = scene::stream(5, 0);
    for (k, n) in [11usize, 16, 23, 64].into_iter().enumerate() {
        for variant in 0..3 {
            // A dead-leaves truth and a distorted copy: noise, blur-like mixing, or unrelated.
            let a = scene::dead_leaves(n, &mut scene::stream(7, (10 * k + variant) as u64));
            let b = Image {
                n,
                data: match variant {
                    0 => a
                        .data
                        .iter()
                        .map(|v| v + 0.1 * scene::gaussian(&mut rng))
                        .collect(),
                    1 => a
                        .data
                        .iter()
                        .enumerate()
                        .map(|(i, v)| 0.5 * v + 0.5 * a.data[(i + 1) % (n * n)] - 0.05)
                        .collect(),
                    _ => scene::dead_leaves(n, &mut scene::stream(8, k as u64)).data,
                },
            };
            let qa = metrics::quantise(&a);
            let qb = metrics::quantise(&b);
            ours.push((
                metrics::ssim(&a, &b).unwrap(),
                metrics::psnr(&a, &b).unwrap().unwrap(),
            ));
            pairs.push(json!({"n": n, "a": qa, "b": qb}));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("pairs.json");
    std::fs::write(&input, serde_json::to_string(&pairs).unwrap()).unwrap();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/py/ssim_check.py");
    let out = Command::new(py).arg(script).arg(&input).output().unwrap();
    assert!(
        out.status.success(),
        "ssim_check.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let res = v["results"].as_array().unwrap();
    assert_eq!(res.len(), ours.len());
    let mut worst = 0.0f64;
    for ((s, p), r) in ours.iter().zip(res) {
        let (rs, rp) = (r["ssim"].as_f64().unwrap(), r["psnr"].as_f64().unwrap());
        worst = worst.max((s - rs).abs());
        assert!((s - rs).abs() < 1e-6, "SSIM {s} vs scikit-image {rs}");
        assert!((p - rp).abs() < 1e-6, "PSNR {p} vs scikit-image {rp}");
    }
    // The pairs span the range, so agreement is not just on trivial values.
    assert!(ours.iter().any(|o| o.0 < 0.3) && ours.iter().any(|o| o.0 > 0.6));
    eprintln!(
        "SSIM: {} pairs, max |soller − scikit-image {}| = {worst:.2e}",
        ours.len(),
        v["skimage"]
    );
}

#[test]
fn ssim_of_identical_images_is_one() {
    let a = scene::siemens_star(32);
    assert_eq!(metrics::ssim(&a, &a).unwrap(), 1.0);
    assert_eq!(metrics::psnr(&a, &a).unwrap(), None);
}

// ---------------------------------------------------------------------------------------
// Forward operators
// ---------------------------------------------------------------------------------------

/// The cell-averaged PSF of a flat square lattice in closed form: a ray from a landing point
/// to an emitter at lateral offset t and height d shifts by t·H/d across the plate; averaged
/// over landing positions in a period it passes with probability (a − |t|·H/d)₊ / w per axis.
fn analytic_psf(c: &Collimator, d: f64, tx: f64, ty: f64) -> f64 {
    let a = c.pitch - c.wall;
    let vis = |t: f64| (a - t.abs() * c.height / d).max(0.0) / c.pitch;
    let r2 = tx * tx + ty * ty + d * d;
    vis(tx) * vis(ty) * d / (r2 * r2.sqrt())
}

/// The weight from a uniform source pixel to a detector pixel offset by (u, v) pixels, by
/// composite 4-point Gauss–Legendre quadrature over both pixels (`panels` per coordinate),
/// independent of the module's triangle formulation.
fn pixel_weight(k: &dyn Fn(f64, f64) -> f64, u: f64, v: f64, delta: f64, panels: usize) -> f64 {
    let gl = [
        (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
        (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
        (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
    ];
    let mut nodes = Vec::new();
    for p in 0..panels {
        let lo = -0.5 + p as f64 / panels as f64;
        let hi = -0.5 + (p + 1) as f64 / panels as f64;
        for &(x, w) in &gl {
            nodes.push((lo + (x + 1.0) / 2.0 * (hi - lo), w / 2.0 * (hi - lo)));
        }
    }
    // ∫∫ over source s and detector q (pixel units) of k((q − s)·Δ), y up = −v.
    let mut acc = 0.0;
    for &(sx, wsx) in &nodes {
        for &(qx, wqx) in &nodes {
            let tx = (u + qx - sx) * delta;
            for &(sy, wsy) in &nodes {
                for &(qy, wqy) in &nodes {
                    let ty = -(v + qy - sy) * delta;
                    acc += wsx * wqx * wsy * wqy * k(tx, ty);
                }
            }
        }
    }
    acc * delta * delta
}

fn direct_convolution(k: &dyn Fn(isize, isize) -> f64, p: &Image, radius: isize) -> Vec<f64> {
    let n = p.n as isize;
    let mut out = vec![0.0; p.data.len()];
    for r in 0..n {
        for c in 0..n {
            let mut acc = 0.0;
            for v in -radius..=radius {
                for u in -radius..=radius {
                    let (rr, cc) = (r - v, c - u);
                    if (0..n).contains(&rr) && (0..n).contains(&cc) {
                        acc += k(u, v) * p.data[(rr * n + cc) as usize];
                    }
                }
            }
            out[(r * n + c) as usize] = acc;
        }
    }
    out
}

#[test]
fn h_equals_an_independent_psf_convolution() {
    let c = prototype();
    let d = 30.0;
    let p = scene::dead_leaves(N, &mut scene::stream(2, 0));
    let delta = delta();
    // Collimator: the closed-form cell-averaged PSF, integrated over both pixels.
    let h = Blur::new(Optics::Collimator, &c, d, delta, N).unwrap();
    let b = 2.0 * (c.alpha_deg.to_radians() / 2.0).tan() * d;
    let radius = (b / 2.0 / delta).ceil() as isize + 1;
    let psf = |tx: f64, ty: f64| analytic_psf(&c, d, tx, ty);
    let side = 2 * radius + 1;
    let table: Vec<f64> = (0..side * side)
        .map(|i| {
            let (v, u) = (i / side - radius, i % side - radius);
            pixel_weight(&psf, u as f64, v as f64, delta, 8)
        })
        .collect();
    let k = |u: isize, v: isize| table[((v + radius) * side + u + radius) as usize];
    let want = direct_convolution(&k, &p, radius);
    let got = h.apply(&p).data;
    let e = rel_err(&got, &want);
    eprintln!("collimator H·p vs closed-form PSF convolution: relative error {e:.2e}");
    assert!(
        e < 2e-3,
        "collimator H·p differs from the closed-form PSF by {e:.2e}"
    );

    // Bare film: cos³θ/d² over every offset.
    let d = 20.0;
    let hb = Blur::new(Optics::BareFilm, &c, d, delta, N).unwrap();
    let bare = |tx: f64, ty: f64| {
        let r2 = tx * tx + ty * ty + d * d;
        d / (r2 * r2.sqrt())
    };
    let r = N as isize - 1;
    let side = 2 * r + 1;
    let table: Vec<f64> = (0..side * side)
        .map(|i| {
            let (v, u) = (i / side - r, i % side - r);
            pixel_weight(&bare, u as f64, v as f64, delta, 2)
        })
        .collect();
    let k = |u: isize, v: isize| table[((v + r) * side + u + r) as usize];
    let want = direct_convolution(&k, &p, r);
    let got = hb.apply(&p).data;
    let e = rel_err(&got, &want);
    eprintln!("bare-film H·p vs quadrature convolution: relative error {e:.2e}");
    assert!(e < 2e-3, "bare-film H·p differs by {e:.2e}");
    // The collimator passes ((w − g)/w)² = 1/4 of the light at normal incidence.
    let k0 = h.kernel.at(0, 0) / hb_kernel_at_distance(&c, 30.0).at(0, 0);
    assert!(k0 < 0.25 && k0 > 0.1, "{k0}");
}

fn hb_kernel_at_distance(c: &Collimator, d: f64) -> Kernel {
    Blur::new(Optics::BareFilm, c, d, delta(), N)
        .unwrap()
        .kernel
}

#[test]
fn x_applies_t_after_h_and_its_gram_is_xtx() {
    let f = fx();
    let c = prototype();
    let fwd = Forward {
        t: &f.t,
        h: Blur::new(Optics::Collimator, &c, 60.0, delta(), N).unwrap(),
    };
    let p = scene::siemens_star(N);
    // T·(H·p) with T applied from its raw CSR rows.
    let hp = fwd.h.apply(&p).data;
    let tt = &f.t.t;
    let want: Vec<f64> = (0..tt.rows)
        .map(|j| {
            let (cols, vals) = tt.row(j);
            cols.iter()
                .zip(vals)
                .map(|(&c, &v)| v * hp[c as usize])
                .sum()
        })
        .collect();
    assert_eq!(fwd.apply(&p), want);
    // G = XᵀX against the dense product.
    let x = dense_x(&fwd);
    let xtx = x.transpose() * &x;
    let g = fwd.gram(&f.s);
    let diff = (&g - &xtx).norm_l2() / xtx.norm_l2();
    assert!(diff < 1e-12, "{diff:.2e}");
    // Xᵀ is the adjoint.
    let y: Vec<f64> = (0..tt.rows).map(|i| (i as f64 * 0.7).sin()).collect();
    let xty = fwd.apply_t(&y);
    let lhs: f64 = fwd.apply(&p).iter().zip(&y).map(|(a, b)| a * b).sum();
    let rhs: f64 = p.data.iter().zip(&xty).map(|(a, b)| a * b).sum();
    assert!((lhs - rhs).abs() < 1e-12 * lhs.abs().max(1.0));
}

// ---------------------------------------------------------------------------------------
// The inverse
// ---------------------------------------------------------------------------------------

#[test]
fn noise_free_identity_reconstructs_the_truth() {
    let f = fx();
    let c = prototype();
    let fwd = Forward {
        t: &f.t,
        h: Blur::new(Optics::Identity, &c, 30.0, delta(), N).unwrap(),
    };
    let g = fwd.gram(&f.s);
    let inv = Inverse::learn(&f.c, &g, f.t.t.rows, f64::INFINITY).unwrap();
    for (name, p) in camera::test_images(N, 3) {
        let y = camera::measure(&fwd, &p, 0.0, 0.0, 1, 0);
        let rec = Image {
            n: N,
            data: inv.reconstruct(&f.c, &fwd, &y),
        };
        let s = metrics::ssim(&p, &rec).unwrap();
        assert!(s > 0.99, "{name}: SSIM {s}");
    }
}

/// Training images as rows of P.
fn training_matrix(count: usize, seed: u64) -> Mat<f64> {
    let imgs: Vec<Image> = (0..count)
        .map(|i| scene::dead_leaves(N, &mut scene::stream(seed, i as u64)))
        .collect();
    Mat::from_fn(count, N * N, |i, j| imgs[i].data[j])
}

#[test]
fn fast_solve_agrees_with_direct_ridge_regression() {
    let f = fx();
    let c = prototype();
    let fwd = Forward {
        t: &f.t,
        h: Blur::new(Optics::Collimator, &c, 30.0, delta(), N).unwrap(),
    };
    let n = 400;
    let seed = 21;
    let p = training_matrix(n, seed);
    let cm = training_moment(N, n, seed);
    let x = dense_x(&fwd);
    let l = &p * x.transpose();
    let g = fwd.gram(&f.s);
    let inv = Inverse::learn(&cm, &g, f.t.t.rows, 30.0).unwrap();
    // Direct: ridge regression on noise-free measurements with λ = n·σ² (n < l: the n-space).
    let y_direct = ridge_regression(p.as_ref(), l.as_ref(), n as f64 * inv.sigma2).unwrap();
    let img = scene::usaf_target(N);
    let meas = fwd.apply(&img);
    let fast = inv.reconstruct(&cm, &fwd, &meas);
    let mv = Mat::from_fn(meas.len(), 1, |i, _| meas[i]);
    let direct = y_direct.transpose() * &mv;
    let direct: Vec<f64> = (0..N * N).map(|i| direct[(i, 0)]).collect();
    let e = rel_err(&fast, &direct);
    eprintln!("fast (m-space) vs direct ridge regression: relative difference {e:.2e}");
    assert!(e < 1e-7, "fast vs direct regression: {e:.2e}");
}

#[test]
fn learned_inverse_converges_to_the_closed_form() {
    let f = fx();
    let c = prototype();
    let fwd = Forward {
        t: &f.t,
        h: Blur::new(Optics::Collimator, &c, 30.0, delta(), N).unwrap(),
    };
    let x = dense_x(&fwd);
    let l = x.nrows();
    let m = N * N;
    // Closed form X⁻¹ = C Xᵀ (X C Xᵀ + σ² I)⁻¹ with C from a large independent set.
    let big = training_moment(N, 30_000, 99);
    let g = fwd.gram(&f.s);
    let sigma2 = Inverse::learn(&big, &g, l, 30.0).unwrap().sigma2;
    let mut a = &x * &big * x.transpose();
    for i in 0..l {
        a[(i, i)] += sigma2;
    }
    let closed = (&big * x.transpose()) * a.partial_piv_lu_solve_identity();
    // The paper's regression: noisy measurements, plain least squares (λ = 0).
    let mut errs = Vec::new();
    for n in [600usize, 2400, 9600] {
        let p = training_matrix(n, 500 + n as u64);
        let mut lm = &p * x.transpose();
        let mut rng = scene::stream(77, n as u64);
        let s = sigma2.sqrt();
        for j in 0..l {
            for i in 0..n {
                lm[(i, j)] += s * scene::gaussian(&mut rng);
            }
        }
        let y = ridge_regression(p.as_ref(), lm.as_ref(), 0.0).unwrap();
        let learned = y.transpose().to_owned();
        assert_eq!((learned.nrows(), learned.ncols()), (m, l));
        errs.push((&learned - &closed).norm_l2() / closed.norm_l2());
    }
    eprintln!("‖X⁻¹(n) − closed form‖/‖closed form‖ for n = 600, 2400, 9600: {errs:?}");
    assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
    // Least squares with l unknowns per pixel converges like √(l/n).
    assert!(errs[2] < 0.5 * errs[0], "{errs:?}");
}

trait InvIdentity {
    fn partial_piv_lu_solve_identity(&self) -> Mat<f64>;
}

impl InvIdentity for Mat<f64> {
    fn partial_piv_lu_solve_identity(&self) -> Mat<f64> {
        use faer::linalg::solvers::Solve;
        self.partial_piv_lu()
            .solve(Mat::<f64>::identity(self.nrows(), self.nrows()))
    }
}

// ---------------------------------------------------------------------------------------
// The structured inverse (stationary prior by FFT, measurement-space eigendecomposition)
// ---------------------------------------------------------------------------------------

#[test]
fn stationary_prior_is_the_diagonal_mean_of_the_dense_moment() {
    // The same images: R(u, v) must be the mean of Ĉ_ij = (PᵀP/n)_ij over every pixel pair
    // at offset (u, v), computed here from the dense moment, pair by pair.
    let (count, seed) = (300, 13);
    let dense = training_moment(N, count, seed);
    let (prior, _, _) = camera::structured::stationary_prior(N, count, seed);
    let n = N as isize;
    let mut worst: f64 = 0.0;
    for v in -(n - 1)..n {
        for u in -(n - 1)..n {
            let (mut sum, mut pairs) = (0.0, 0.0);
            for r in 0..n {
                for c in 0..n {
                    let (r2, c2) = (r + v, c + u);
                    if (0..n).contains(&r2) && (0..n).contains(&c2) {
                        sum += dense[((r2 * n + c2) as usize, (r * n + c) as usize)];
                        pairs += 1.0;
                    }
                }
            }
            let want = sum / pairs;
            worst = worst.max((prior.autocorrelation(u, v) - want).abs() / want);
        }
    }
    eprintln!("stationary R vs the dense moment's diagonal means: worst relative {worst:.2e}");
    assert!(worst < 1e-9, "{worst:.2e}");
}

#[test]
fn structured_solve_equals_the_dense_formula_with_the_same_prior() {
    // With Ĉ the stationary prior itself (as a dense matrix, from Ĉ·e_j), the measurement-space
    // Cholesky solve (A = XĈXᵀ formed from FFT-filtered rows and one product) and the m-space
    // LU of inverse.rs are the same estimator: they must agree to rounding, at two noise levels
    // from one A.
    let f = fx();
    let (prior, _, _) = camera::structured::stationary_prior(N, 500, 17);
    let m = N * N;
    let cols: Vec<Vec<f64>> = (0..m)
        .map(|j| {
            let mut e = vec![0.0; m];
            e[j] = 1.0;
            prior.apply(&e)
        })
        .collect();
    let cs = Mat::from_fn(m, m, |i, j| cols[j][i]);
    for optics in [Optics::BareFilm, Optics::Collimator] {
        let fwd = Forward {
            t: &f.t,
            h: Blur::new(optics, &prototype(), 30.0, delta(), N).unwrap(),
        };
        let s = camera::structured::Structured::new(&prior, &fwd).unwrap();
        let normal = camera::inverse::Normal::new(&cs, &fwd.gram(&f.s), f.t.t.rows).unwrap();
        assert!((s.signal_power / normal.signal_power - 1.0).abs() < 1e-9);
        let y = fwd.apply(&scene::siemens_star(N));
        // Noise-free, the ridge is the floor (10⁻¹² of the signal power): A + ridge·I must still
        // be positive definite for the Cholesky, though at that condition number the two
        // solves agree only to about 10⁻¹, so only success and finiteness are asserted.
        let floor = s.factor(s.ridge(0.0)).unwrap();
        let free = s.reconstruct(&prior, &fwd, &y, &floor).unwrap();
        assert!(free.iter().all(|v| v.is_finite()));
        // Measurements of another film are refused, not padded.
        assert!(s.reconstruct(&prior, &fwd, &y[1..], &floor).is_err());
        // A shift below −λ_max leaves a negative definite matrix: refused, naming --inverse.
        let l = f.t.t.rows as f64;
        match s.factor(-2.0 * s.signal_power * l) {
            Err(e) => assert!(e.to_string().contains("--inverse"), "{e}"),
            Ok(_) => panic!("a negative definite A + ridge·I was factored"),
        }
        for snr in [20.0, 50.0] {
            let sigma2 = normal.sigma2_at_snr(snr);
            let dense = normal.factor(sigma2).reconstruct(&cs, &fwd, &y);
            let factor = s.factor(s.ridge(sigma2)).unwrap();
            let fast = s.reconstruct(&prior, &fwd, &y, &factor).unwrap();
            let e = rel_err(&fast, &dense);
            eprintln!("{optics:?} at {snr} dB: structured vs dense LU, relative {e:.2e}");
            assert!(e < 1e-8, "{optics:?} {snr} dB: {e:.2e}");
        }
    }
}

#[test]
fn structured_and_dense_inverses_agree_in_ssim_on_every_test_image() {
    // The dense sample covariance against the structured path, every test image, both
    // optics, at a small size (16 × 16 on the 288-measurement film, so that l > m as on the
    // paper's film, n = 4000) at the paper's fixed SNR. The bound, 0.01, is for the
    // paper's size (64 × 64, n = 20 000: benches/camera.rs and docs/camera.md). At 16² the border rows, where dead leaves are least stationary,
    // are a large share of the grid; the worst image, the bare film's failed dead-leaves
    // reconstruction (SSIM ≈ 0.06), differs by 0.017, so the bound here is 0.02.
    let lc = small_film();
    let mut worst: f64 = 0.0;
    // (The noise level's part is checked exactly above; one model keeps the test short.)
    for noise in [camera::Noise::FixedSnr(camera::DEFAULT_SNR_DB)] {
        let mut o = CameraOptions::new(vec![30.0]);
        o.pixels = N;
        o.training = 4000;
        o.seed = 9;
        o.noise = noise;
        o.sweep.clear();
        o.inverse = camera::InverseMethod::Dense;
        let dense = camera::run("ref", &prototype(), &lc, &o).unwrap();
        o.inverse = camera::InverseMethod::Structured;
        let fast = camera::run("ref", &prototype(), &lc, &o).unwrap();
        assert_eq!(dense.json["inverse_method"], "dense");
        assert_eq!(fast.json["inverse_method"], "structured");
        assert_eq!(dense.rows.len(), fast.rows.len());
        for (a, b) in dense.rows.iter().zip(&fast.rows) {
            assert_eq!((&a.image, a.collimator), (&b.image, b.collimator));
            let d = (a.ssim - b.ssim).abs();
            eprintln!(
                "{:?} {} collimator {}: SSIM dense {:.4} structured {:.4}",
                o.noise, a.image, a.collimator, a.ssim, b.ssim
            );
            worst = worst.max(d);
        }
    }
    eprintln!("worst SSIM difference {worst:.4}");
    assert!(worst <= 0.02, "worst SSIM difference {worst}");
}

/// The structured path forms its prior with one shift-invariant kernel; a bent plate's H
/// is a patchwork of bands, so the structured inverse refuses it (exit 2, naming `--inverse`)
/// rather than silently inverting the first band's kernel. The dense path takes it.
#[test]
fn the_structured_inverse_refuses_a_bent_plates_patchwork() {
    let lc = small_film();
    let mut bent = prototype();
    bent.bend_radius = Some(150.0);
    let mut o = CameraOptions::new(vec![30.0]);
    o.pixels = N;
    o.training = 500;
    o.sweep.clear();
    o.inverse = camera::InverseMethod::Structured;
    let e = camera::run("bent", &bent, &lc, &o).unwrap_err();
    assert!(e.is_input_error(), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("--inverse") && msg.contains("patchwork"),
        "{msg}"
    );
    o.inverse = camera::InverseMethod::Dense;
    let run = camera::run("bent", &bent, &lc, &o).unwrap();
    assert!(
        run.json["configurations"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["h_approximation"].is_string()),
        "{}",
        run.json
    );
}

#[test]
fn auto_takes_the_structured_inverse_above_64_pixels_and_dense_refuses_above_96() {
    use camera::InverseMethod::*;
    assert_eq!(Auto.resolve(64), Dense);
    assert_eq!(Auto.resolve(65), Structured);
    assert_eq!(Auto.resolve(128), Structured);
    assert_eq!(Dense.resolve(128), Dense);
    let mut o = CameraOptions::new(vec![30.0]);
    o.pixels = 128;
    assert!(camera::check_options(&prototype(), &o).is_ok());
    o.inverse = Dense;
    let e = camera::check_options(&prototype(), &o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--pixels") && e.contains("128") && e.contains("96"),
        "{e}"
    );
    o.pixels = camera::MAX_PIXELS + 1;
    o.inverse = Auto;
    let e = camera::check_options(&prototype(), &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--pixels") && e.contains("257"), "{e}");
    assert!(
        camera::InverseMethod::parse("cg")
            .unwrap_err()
            .to_string()
            .contains("--inverse")
    );
}

// ---------------------------------------------------------------------------------------
// Physics
// ---------------------------------------------------------------------------------------

fn mean_ssim(run: &camera::CameraRun, d: f64, with: bool) -> f64 {
    let v: Vec<f64> = run
        .rows
        .iter()
        .filter(|r| r.distance_mm == d && r.collimator == with)
        .map(|r| r.ssim)
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

fn small_run(c: &Collimator, distances: Vec<f64>, seed: u64) -> camera::CameraRun {
    let mut o = CameraOptions::new(distances);
    o.pixels = N;
    o.training = 3000;
    o.seed = seed;
    // The optics at equal SNR (the old model); the photon budget has its own tests.
    o.noise = camera::Noise::FixedSnr(camera::DEFAULT_SNR_DB);
    o.sweep.clear();
    camera::run("test", c, &small_film(), &o).unwrap()
}

// ---------------------------------------------------------------------------------------
// The photon budget
// ---------------------------------------------------------------------------------------

fn budget_run() -> &'static camera::CameraRun {
    static R: OnceLock<camera::CameraRun> = OnceLock::new();
    R.get_or_init(|| {
        let mut o = CameraOptions::new(vec![30.0]);
        o.pixels = N;
        o.training = 2000;
        o.seed = 5;
        o.noise = camera::Noise::Photons {
            photons: None,
            read_noise: 10.0,
            exposure: camera::Exposure::Paper,
        };
        camera::run("budget", &prototype(), &small_film(), &o).unwrap()
    })
}

#[test]
fn photo_electrons_follow_the_signal_and_the_snr_follows_the_formula() {
    let run = budget_run();
    let cfg = run.json["configurations"].as_array().unwrap();
    let (bare, coll) = (&cfg[0], &cfg[1]);
    assert_eq!(
        (bare["collimator"].as_bool(), coll["collimator"].as_bool()),
        (Some(false), Some(true))
    );
    assert_eq!(
        (bare["exposure"].as_f64(), coll["exposure"].as_f64()),
        (Some(1.0), Some(3.0))
    );
    // The signal means, independently: 0.5 × the row sums of the dense X = T·H, averaged.
    let f = fx();
    let signal = |optics| {
        let h = Blur::new(optics, &prototype(), 30.0, delta(), N).unwrap();
        let x = dense_x(&Forward { t: &f.t, h });
        let total: f64 = (0..x.nrows())
            .map(|i| (0..x.ncols()).map(|j| x[(i, j)]).sum::<f64>())
            .sum();
        0.5 * total / x.nrows() as f64
    };
    let (sb, sc) = (signal(Optics::BareFilm), signal(Optics::Collimator));
    for (c, s) in [(bare, sb), (coll, sc)] {
        let got = c["signal_mean"].as_f64().unwrap();
        assert!((got / s - 1.0).abs() < 1e-9, "signal_mean {got} vs {s}");
    }
    let (nb, nc) = (
        bare["photoelectrons_mean"].as_f64().unwrap(),
        coll["photoelectrons_mean"].as_f64().unwrap(),
    );
    // The default: the bare film at 40 dB with 10 e⁻ read noise, n = 5000 + √(2.6·10⁷).
    assert!((nb - (5000.0 + 26e6f64.sqrt())).abs() < 1e-6, "{nb}");
    // Photo-electron ratio = signal ratio × exposure ratio (3:1).
    let want = 3.0 * sc / sb;
    assert!((nc / nb / want - 1.0).abs() < 0.02, "{} vs {want}", nc / nb);
    assert!(
        nc < nb / 50.0,
        "the collimator gathers far less light: {nc} vs {nb}"
    );
    for c in [bare, coll] {
        let n = c["photoelectrons_mean"].as_f64().unwrap();
        let snr = c["snr_db"].as_f64().unwrap();
        assert!((snr - 10.0 * (n * n / (n + 100.0)).log10()).abs() < 1e-9);
        // The inverse knows its noise: σ² = (n + σ_r²) / gain², gain = n / signal_mean.
        let gain = n / c["signal_mean"].as_f64().unwrap();
        let s2 = (n + 100.0) / (gain * gain);
        let sigma = c["noise_sigma"].as_f64().unwrap();
        assert!(
            (sigma * sigma / s2 - 1.0).abs() < 1e-9,
            "{sigma} vs {}",
            s2.sqrt()
        );
        assert!((c["ridge"].as_f64().unwrap() / s2 - 1.0).abs() < 1e-9);
    }
    assert!(run.json["snr_db"].is_null());
}

#[test]
fn simulated_counts_have_the_budgets_mean_and_variance() {
    let f = fx();
    let h = Blur::new(Optics::Collimator, &prototype(), 30.0, delta(), N).unwrap();
    let fwd = Forward { t: &f.t, h };
    let p = scene::siemens_star(N);
    let clean = fwd.apply(&p);
    let mean = clean.iter().sum::<f64>() / clean.len() as f64;
    // About 30 e⁻ on average: shot noise dominates read noise 3 e⁻, some counts are Poisson.
    let (gain, read) = (30.0 / mean, 3.0);
    let (mut z2, mut z, mut count) = (0.0, 0.0, 0.0);
    for k in 0..200 {
        let y = camera::measure_photons(&fwd, &p, gain, read, 0.0, 7, k);
        for (a, b) in y.iter().zip(&clean) {
            let ne = gain * b;
            let d = gain * (a - b);
            z += d / (ne + read * read).sqrt();
            z2 += d * d / (ne + read * read);
            count += 1.0;
        }
    }
    let (zm, zv) = (z / count, z2 / count);
    assert!(zm.abs() < 0.02, "mean bias {zm}");
    assert!((zv - 1.0).abs() < 0.03, "variance ratio {zv}");
}

#[test]
fn ssim_rises_with_light_and_the_crossover_matches_the_sweep() {
    let run = budget_run();
    let levels = camera::noise::SWEEP_LEVELS;
    assert!(levels.len() >= 6);
    assert!(levels[levels.len() - 1] / levels[0] >= 1e4);
    assert_eq!(run.sweep.len(), 2 * levels.len());
    for with in [false, true] {
        let pts: Vec<_> = run.sweep.iter().filter(|p| p.collimator == with).collect();
        let ssim: Vec<f64> = pts.iter().map(|p| p.ssim).collect();
        eprintln!("collimator {with}: SSIM {ssim:.3?}");
        for w in ssim.windows(2) {
            assert!(w[1] > w[0] - 0.005, "SSIM must rise with light: {ssim:?}");
        }
        assert!(ssim[ssim.len() - 1] > ssim[0] + 0.1, "{ssim:?}");
        for p in &pts {
            let n = p.photoelectrons_mean;
            assert!((p.snr_db - 10.0 * (n * n / (n + 100.0)).log10()).abs() < 1e-9);
        }
    }
    let c = &run.crossovers[0];
    let diff: Vec<f64> = (0..levels.len())
        .map(|i| run.sweep[levels.len() + i].ssim - run.sweep[i].ssim)
        .collect();
    eprintln!("crossover {c:?}, SSIM collimator − bare {diff:.3?}");
    match c.status.as_str() {
        "never" => assert!(diff.iter().all(|d| *d <= 0.0)),
        "always" => assert!(diff.iter().all(|d| *d > 0.0)),
        "crossover" => {
            let l = c.photons.unwrap();
            let i = levels.iter().position(|&v| v > l).unwrap();
            assert!(diff[i - 1] <= 0.0 && diff[i] > 0.0, "{l} {diff:?}");
        }
        other => panic!("{other}: {diff:?}"),
    }
    // The written file carries the same sweep.
    let sweep = run.json["exposure_sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), run.sweep.len());
    for k in ["collimator", "photoelectrons_mean", "ssim", "psnr_db"] {
        assert!(!sweep[0][k].is_null(), "{k}");
    }
}

#[test]
fn crossover_reads_the_sign_change() {
    let pt = |with: bool, photons: f64, ssim: f64| camera::SweepPoint {
        distance_mm: 30.0,
        collimator: with,
        photons,
        exposure: 1.0,
        photoelectrons_mean: photons,
        snr_db: 0.0,
        ssim,
        psnr_db: None,
    };
    let mk = |coll: [f64; 3]| {
        let mut v: Vec<_> = [10.0, 100.0, 1000.0]
            .iter()
            .map(|&l| pt(false, l, 0.5))
            .collect();
        v.extend(
            [10.0, 100.0, 1000.0]
                .iter()
                .zip(coll)
                .map(|(&l, s)| pt(true, l, s)),
        );
        v
    };
    // Equal SSIMs a quarter of the way between 100 and 1000 in log: 10^2.25.
    let c = camera::crossover(&mk([0.1, 0.3, 1.1]), 30.0);
    assert_eq!(c.status, "crossover");
    assert!((c.photons.unwrap() - 10f64.powf(2.25)).abs() < 1e-9);
    assert_eq!(
        camera::crossover(&mk([0.1, 0.3, 0.4]), 30.0).status,
        "never"
    );
    assert_eq!(
        camera::crossover(&mk([0.6, 0.7, 0.8]), 30.0).status,
        "always"
    );
    assert_eq!(
        camera::crossover(&mk([0.1, 0.7, 0.2]), 30.0).status,
        "mixed"
    );
}

#[test]
fn collimator_beats_the_bare_film_and_ssim_falls_with_distance() {
    let c = prototype();
    let ds = vec![7.0, 30.0, 80.0, 130.0];
    let run = small_run(&c, ds.clone(), 4);
    let mut last = f64::INFINITY;
    for &d in &ds {
        let (with, bare) = (mean_ssim(&run, d, true), mean_ssim(&run, d, false));
        eprintln!("d = {d} mm: SSIM collimator {with:.4}, bare {bare:.4}");
        assert!(with > bare, "d = {d}: {with} vs bare {bare}");
        assert!(
            with < last,
            "SSIM must fall with distance: {with} at {d} mm after {last}"
        );
        last = with;
    }
}

#[test]
fn a_smaller_alpha_gives_a_higher_ssim_at_13_cm() {
    // Same pitch and wall, twice the height: α 15.19° → 7.63°.
    let wide = prototype();
    let narrow = collimator(12.0);
    assert!(narrow.alpha_deg < wide.alpha_deg);
    let a = mean_ssim(&small_run(&wide, vec![130.0], 6), 130.0, true);
    let b = mean_ssim(&small_run(&narrow, vec![130.0], 6), 130.0, true);
    eprintln!(
        "SSIM at 130 mm: α = {:.2}° {a:.4}, α = {:.2}° {b:.4}",
        wide.alpha_deg, narrow.alpha_deg
    );
    assert!(b > a, "{b} vs {a}");
}

// ---------------------------------------------------------------------------------------
// Coverage and symmetry
// ---------------------------------------------------------------------------------------

#[test]
fn default_film_covers_every_radon_angle_and_the_old_default_does_not() {
    let lc = Lc::default();
    let cov = camera::radon_coverage(&camera::film_measurements(&lc));
    assert!(cov >= 0.99, "{cov}");
    // The old default, h = p = 6.75 mm: each edge's widest wedge line runs from a sample-face
    // end p/2 off axis through the far neck end (w_p/2 the other way), so each pair of
    // opposite edges covers ±atan((p/2 + w_p/2)/h) about its normal.
    let old = Lc {
        chamber_depth: 6.75,
        ..Lc::default()
    };
    let cov = camera::radon_coverage(&camera::film_measurements(&old));
    let half = ((3.375f64 + 0.125) / 6.75).atan().to_degrees();
    let want = 2.0 * 2.0 * half / 180.0;
    assert!((cov - want).abs() < 2e-4, "{cov} vs {want}");
}

#[test]
fn rotating_the_scene_by_90_degrees_shifts_the_measurements_by_one_edge() {
    let f = fx();
    let c = prototype();
    let fwd = Forward {
        t: &f.t,
        h: Blur::new(Optics::Collimator, &c, 30.0, delta(), N).unwrap(),
    };
    let p = scene::dead_leaves(N, &mut scene::stream(9, 9));
    let a = fwd.apply(&p);
    let b = fwd.apply(&p.rotated_90());
    let lc = &f.lc;
    let q = lc.apertures_per_edge * lc.fibres_per_aperture * lc.samples_per_fibre;
    let total = a.len();
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for j in 0..total {
        let d = (b[(j + q) % total] - a[j]).abs();
        assert!(
            d < 1e-9 * scale,
            "measurement {j}: {} vs {}",
            b[(j + q) % total],
            a[j]
        );
    }
    // And not trivially: the unrotated scene does not match under the shift.
    let mismatch = (0..total).filter(|&j| (a[(j + q) % total] - a[j]).abs() > 1e-6 * scale);
    assert!(mismatch.count() > total / 2);
}

// ---------------------------------------------------------------------------------------
// Determinism and the command line
// ---------------------------------------------------------------------------------------

#[test]
fn same_seed_same_files_other_seed_other_images() {
    let c = prototype();
    let mut o = CameraOptions::new(vec![30.0]);
    o.pixels = 12;
    o.training = 300;
    o.seed = 3;
    let lc = small_film();
    let a = camera::run("det", &c, &lc, &o).unwrap();
    let b = camera::run("det", &c, &lc, &o).unwrap();
    assert_eq!(a.files.len(), b.files.len());
    // Every file, camera.json included, is the same bytes: the timings stay out of it.
    for (fa, fb) in a.files.iter().zip(&b.files) {
        assert_eq!(fa.0, fb.0);
        assert!(fa.1 == fb.1, "{} differs between runs", fa.0);
    }
    let written: Value = serde_json::from_slice(&a.files[0].1).unwrap();
    assert_eq!(a.files[0].0, "camera.json");
    assert!(written.get("timings").is_none());
    assert!(a.timings.total_s >= 0.0);
    // Asked for, the timings are written.
    let mut ot = o.clone();
    ot.timings = true;
    let t = camera::run("det", &c, &lc, &ot).unwrap();
    let written: Value = serde_json::from_slice(&t.files[0].1).unwrap();
    assert!(written["timings"]["total_s"].as_f64().unwrap() >= 0.0);
    assert!(written["configurations"][0]["timings_s"]["gram"].is_number());
    o.seed = 4;
    let d = camera::run("det", &c, &lc, &o).unwrap();
    let rec = |r: &camera::CameraRun| {
        r.files
            .iter()
            .find(|f| f.0 == "recon-usaf-30mm-collimator.png")
            .unwrap()
            .1
            .clone()
    };
    assert_ne!(rec(&a), rec(&d));
    // Every row's PNGs are among the files, paths relative to camera.json.
    let json: Value = serde_json::from_slice(&a.files[0].1).unwrap();
    for r in json["rows"].as_array().unwrap() {
        for k in ["truth", "reconstruction", "sensor"] {
            let p = r[k].as_str().unwrap();
            assert!(a.files.iter().any(|f| f.0 == p), "{p}");
        }
        let s = r["ssim"].as_f64().unwrap();
        assert!(s.is_finite() && s <= 1.0);
    }
}

fn design_file(dir: &std::path::Path, with_lc: bool) -> PathBuf {
    let mut d = json!({
        "name": "cam",
        "collimator": {"alpha": "15.19 deg", "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                       "outline": {"rectangle": {"width": "48 mm", "depth": "48 mm"}}, "border": "1 mm"},
    });
    if with_lc {
        d["lc"] = json!({"sensing_side": "48 mm", "apertures_per_edge": 6, "neck_width": "0.5 mm",
                         "chamber_depth": "3.5 mm", "bridge_width": "0.4 mm",
                         "fibres_per_aperture": 6, "fibre_diameter": "1.3 mm"});
    }
    let p = dir.join(if with_lc { "cam.json" } else { "nolc.json" });
    std::fs::write(&p, d.to_string()).unwrap();
    p
}

fn soller(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn cli_writes_camera_folder_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let design = design_file(dir.path(), true);
    let out = dir.path().join("out");
    let png = dir.path().join("user.png");
    std::fs::write(&png, metrics::png16(&scene::siemens_star(20)).unwrap()).unwrap();
    let ok = soller(&[
        "camera",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--pixels",
        "12",
        "--train",
        "200",
        "--distances",
        "30 mm,130 mm",
        "--image",
        png.to_str().unwrap(),
        "--exposure",
        "collimator=3,bare=1",
        "--json",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let v: Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 4 * 2 * 2);
    assert_eq!(v["training_images"], 200);
    for c in v["configurations"].as_array().unwrap() {
        let want = if c["collimator"] == true { 3.0 } else { 1.0 };
        assert_eq!(c["exposure"].as_f64(), Some(want));
    }
    assert!(v["exposure_sweep"].as_array().unwrap().len() >= 2 * 2 * 6);
    assert_eq!(v["crossover"].as_array().unwrap().len(), 2);
    // The old model, on request.
    let fixed = soller(&[
        "camera",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--pixels",
        "12",
        "--train",
        "50",
        "--distances",
        "30 mm",
        "--noise",
        "fixed-snr",
        "35",
        "--json",
    ]);
    assert!(
        fixed.status.success(),
        "{}",
        String::from_utf8_lossy(&fixed.stderr)
    );
    let fv: Value = serde_json::from_slice(&fixed.stdout).unwrap();
    assert_eq!(fv["snr_db"], 35.0);
    assert_eq!(fv["configurations"][1]["snr_db"], 35.0);
    let cam = out.join("camera");
    for r in v["rows"].as_array().unwrap() {
        let p = cam.join(r["reconstruction"].as_str().unwrap());
        let bytes = std::fs::read(&p).unwrap();
        // A 16-bit grey PNG: IHDR bit depth 16, colour type 0.
        assert_eq!(&bytes[1..4], b"PNG");
        assert_eq!((bytes[24], bytes[25]), (16, 0), "{}", p.display());
    }
    let svg = std::fs::read_to_string(cam.join("fig-camera.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert!(svg.contains("SSIM"));

    let nolc = design_file(dir.path(), false);
    let bad_png = dir.path().join("bad.png");
    std::fs::write(&bad_png, b"not a png").unwrap();
    let d = design.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--distances", "6 mm"], "--distances"),
        (vec!["--distances", "3 mm"], "--distances"),
        (vec!["--train", "0"], "--train"),
        (vec!["--photons", "-1"], "--photons"),
        (vec!["--read-noise", "nan"], "--read-noise"),
        (vec!["--exposure", "fast"], "--exposure"),
        (vec!["--exposure", "collimator=0,bare=1"], "--exposure"),
        (vec!["--noise", "loud"], "--noise"),
        (vec!["--noise", "fixed-snr", "x"], "--noise"),
        (vec!["--image", bad_png.to_str().unwrap()], "--image"),
        (vec!["--image", "/nonexistent/x.png"], "--image"),
    ];
    for (extra, field) in cases {
        let mut args = vec![
            "camera",
            d,
            "--out",
            out.to_str().unwrap(),
            "--pixels",
            "12",
        ];
        args.extend(extra.iter());
        let r = soller(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.starts_with(&format!("error: {field} = ")),
            "{extra:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let r = soller(&[
        "camera",
        nolc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).starts_with("error: lc = "));
}
