"""The camera simulation's linear algebra in numpy/scipy, for benches/camera.rs.

Same math as soller's camera module, from the same inputs (written by the bench):
C = P^T P / n from the training images, S = T^T T from the sparse transport, per configuration
G = H^T S H by batched FFT convolution, the LU of C G + ridge I, and for each test image
p = (C G + ridge I)^-1 C H^T T^T y, scored with scikit-image's SSIM (Wang et al. 2004).
Prints JSON: total seconds (excluding file loading), per-stage seconds, and the largest
difference between its SSIMs and soller's.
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


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "meta.json")) as fh:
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
            y = load(d, f"y{ci}_{ii}.bin")
            xty = ht((T.T @ y).reshape(1, n, n)).reshape(m)
            p = scipy.linalg.lu_solve(lu, C @ xty, check_finite=False)
            rec = np.round(np.clip(p.reshape(n, n), 0, 1) * 65535) / 65535
            tq = np.round(np.clip(truth, 0, 1) * 65535) / 65535
            s = structural_similarity(
                tq, rec, gaussian_weights=True, sigma=1.5, use_sample_covariance=False, data_range=1.0
            )
            max_diff = max(max_diff, abs(s - cfg["ssim"][ii]))
        stages[f"reconstruct{ci}"] = time.perf_counter() - t0
        _ = side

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
