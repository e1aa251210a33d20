"""The camera simulation's linear algebra in numpy/scipy, for benches/camera.rs.

Same math as soller's camera module, from the same inputs (written by the bench):
C = P^T P / n from the training images, S = T^T T from the sparse transport, per configuration
G = H^T S H by batched FFT convolution, the LU of C G + ridge I, and for each test image
p = (C G + ridge I)^-1 C H^T T^T y, scored with scikit-image's SSIM (Wang et al. 2004).
Prints JSON: total seconds (excluding file loading), per-stage seconds, and the largest
difference between its SSIMs and soller's.

With meta.json's "inverse" = "structured", the structured inverse of src/camera/structured.rs
instead: the training set's power spectrum (rfft2 on the 2N torus) gives the autocorrelation
R and the prior's spectrum; per configuration X^T = H^T T^T and C X^T by batched rfft2
filters on the torus, A = (X C) X^T one BLAS product, the Cholesky factor of A + ridge I
(scipy.linalg.cho_factor, LAPACK potrf), and each image is C H^T T^T (A + ridge I)^-1 y.
"""

import json
import os
import sys
import time

import numpy as np
import scipy
import scipy.linalg
import scipy.sparse
from skimage.metrics import structural_similarity


def load(d, name, dtype=np.float64):
    return np.fromfile(os.path.join(d, name), dtype=dtype)


def fft_size(n):
    best = None
    p2 = 1
    while p2 < 2 * max(n, 1):
        p = p2
        while p < n:
            p *= 3
        best = p if best is None else min(best, p)
        p2 *= 2
    return best


def convolver(kernel, radius, n):
    """Returns f(batch of N x N images) = zero-padded linear convolution with the kernel."""
    side = 2 * radius + 1
    f = fft_size(n + 2 * radius)
    k = np.zeros((f, f))
    k[:side, :side] = kernel.reshape(side, side)
    spec = np.fft.rfft2(k)

    def apply(batch, chunk=256):
        out = np.empty(batch.shape)
        for i in range(0, batch.shape[0], chunk):
            z = np.fft.rfft2(batch[i : i + chunk], s=(f, f))
            z *= spec
            full = np.fft.irfft2(z, s=(f, f))
            out[i : i + chunk] = full[..., radius : radius + n, radius : radius + n]
        return out

    return apply


def torus_filter(img, f):
    """The rfft2 spectrum of an f x f torus image."""
    return np.fft.rfft2(img, s=(f, f))


def kernel_on_torus(kern, radius, n, f, flip):
    side = 2 * radius + 1
    k = kern.reshape(side, side)
    reach = min(radius, n - 1)
    img = np.zeros((f, f))
    for v in range(-reach, reach + 1):
        for u in range(-reach, reach + 1):
            r, c = (-v, -u) if flip else (v, u)
            img[r % f, c % f] = k[v + radius, u + radius]
    return torus_filter(img, f)


def through(batch, filters, n, f):
    """N x N images through the torus filters in turn, cropped to the grid after each."""
    z = batch
    for flt in filters:
        z = np.fft.irfft2(np.fft.rfft2(z, s=(f, f)) * flt, s=(f, f))[..., :n, :n]
    return z


def structured(d, meta, truths, T, P, stages):
    n, m, l, train = meta["n"], meta["m"], meta["l"], meta["train"]
    f = 2 * n
    t0 = time.perf_counter()
    power = np.zeros((f, f // 2 + 1))
    for i in range(0, train, 512):
        F = np.fft.rfft2(P[i : i + 512].reshape(-1, n, n), s=(f, f))
        power += (F.real**2 + F.imag**2).sum(axis=0)
    acf = np.fft.irfft2(power, s=(f, f)) / train
    lag = np.abs(np.fft.fftfreq(f, 1.0 / f)).astype(np.int64)
    pairs = np.outer(n - lag, n - lag).astype(np.float64)
    R = np.where(pairs > 0, acf / np.where(pairs > 0, pairs, 1.0), 0.0)
    R[n, :] = 0.0
    R[:, n] = 0.0
    spec = torus_filter(R, f).real
    stages["training_spectrum"] = time.perf_counter() - t0
    Td = T.toarray()
    max_diff = 0.0
    for ci, cfg in enumerate(meta["configs"]):
        r = cfg["radius"]
        kern = load(d, f"kernel{ci}.bin")
        ht = kernel_on_torus(kern, r, n, f, True)
        t0 = time.perf_counter()
        X = np.empty((l, m))
        Z = np.empty((l, m))
        for j in range(0, l, 256):
            x = through(Td[j : j + 256].reshape(-1, n, n), [ht], n, f)
            X[j : j + 256] = x.reshape(-1, m)
            Z[j : j + 256] = through(x, [spec], n, f).reshape(-1, m)
        A = Z @ X.T
        del X, Z
        stages[f"form{ci}"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        A[np.diag_indices(l)] += cfg["ridge"]
        factor = scipy.linalg.cho_factor(A, lower=True, overwrite_a=True, check_finite=False)
        stages[f"cholesky{ci}"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        for ii, truth in enumerate(truths):
            y = load(d, meta.get("prefix", "") + f"y{ci}_{ii}.bin")
            u = scipy.linalg.cho_solve(factor, y, check_finite=False)
            p = through((T.T @ u).reshape(1, n, n), [ht, spec], n, f).reshape(n, n)
            max_diff = max(max_diff, abs(ssim(truth, p) - cfg["ssim"][ii]))
        stages[f"reconstruct{ci}"] = time.perf_counter() - t0
    return max_diff


def ssim(truth, p):
    rec = np.round(np.clip(p.reshape(truth.shape), 0, 1) * 65535) / 65535
    tq = np.round(np.clip(truth, 0, 1) * 65535) / 65535
    return structural_similarity(
        tq, rec, gaussian_weights=True, sigma=1.5, use_sample_covariance=False, data_range=1.0
    )


def main():
    d = sys.argv[1]
    with open(os.path.join(d, sys.argv[2] if len(sys.argv) > 2 else "meta.json")) as fh:
        meta = json.load(fh)
    n, m, l, train = meta["n"], meta["m"], meta["l"], meta["train"]
    val = load(d, "t_val.bin")
    col = load(d, "t_col.bin").astype(np.int64)
    ptr = load(d, "t_ptr.bin").astype(np.int64)
    P = load(d, "train.bin", np.float32).reshape(train, m).astype(np.float64)
    truths = [load(d, f"truth{i}.bin").reshape(n, n) for i in range(meta["images"])]
    stages = {}
    t_all = time.perf_counter()
    cpu_all = time.process_time()

    if meta.get("inverse") == "structured":
        T = scipy.sparse.csr_matrix((val, col, ptr), shape=(l, m))
        max_diff = structured(d, meta, truths, T, P, stages)
        report(t_all, cpu_all, stages, max_diff)
        return
    t0 = time.perf_counter()
    T = scipy.sparse.csr_matrix((val, col, ptr), shape=(l, m))
    S = (T.T @ T).toarray()
    stages["transport_gram"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    C = (P.T @ P) / train
    stages["training_moment"] = time.perf_counter() - t0
    del P

    max_diff = 0.0
    for ci, cfg in enumerate(meta["configs"]):
        r = cfg["radius"]
        kern = load(d, f"kernel{ci}.bin")
        side = 2 * r + 1
        flipped = kern[::-1].copy()
        ht = convolver(flipped, r, n)
        t0 = time.perf_counter()
        # G = H^T S H: H^T on the columns of S, transpose, H^T again.
        a = ht(S.T.reshape(m, n, n)).reshape(m, m).T  # column j = H^T S[:, j]
        g = ht(a.reshape(m, n, n)).reshape(m, m).T  # (H^T (H^T S)^T) columns
        g = g.T  # rows/cols as G (symmetric up to rounding)
        stages[f"gram{ci}"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        M = C @ g
        M[np.diag_indices(m)] += cfg["ridge"]
        lu = scipy.linalg.lu_factor(M, overwrite_a=True, check_finite=False)
        stages[f"factor{ci}"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        for ii, truth in enumerate(truths):
            y = load(d, meta.get("prefix", "") + f"y{ci}_{ii}.bin")
            xty = ht((T.T @ y).reshape(1, n, n)).reshape(m)
            p = scipy.linalg.lu_solve(lu, C @ xty, check_finite=False)
            max_diff = max(max_diff, abs(ssim(truth, p) - cfg["ssim"][ii]))
        stages[f"reconstruct{ci}"] = time.perf_counter() - t0
        _ = side
    report(t_all, cpu_all, stages, max_diff)


def report(t_all, cpu_all, stages, max_diff):
    total = time.perf_counter() - t_all
    cpu = time.process_time() - cpu_all
    print(
        json.dumps(
            {
                "total_s": total,
                "cpu_s": cpu,
                "stages": {k: round(v, 3) for k, v in stages.items()},
                "max_ssim_diff": max_diff,
                "numpy": np.__version__,
                "scipy": scipy.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
