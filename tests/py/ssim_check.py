"""SSIM by scikit-image for soller's camera test (tests/camera.rs).

Reads a JSON file: a list of {"n": N, "a": [...], "b": [...]} with 16-bit samples (row-major
N x N), and prints a JSON list of
structural_similarity(a/65535, b/65535, gaussian_weights=True, sigma=1.5,
use_sample_covariance=False, data_range=1) — the Wang et al. 2004 definition — and PSNR
(data range 1) for each pair, plus the scikit-image version.
"""

import json
import sys

import numpy as np
import skimage
from skimage.metrics import peak_signal_noise_ratio, structural_similarity


def main():
    with open(sys.argv[1]) as f:
        pairs = json.load(f)
    out = []
    for p in pairs:
        n = p["n"]
        a = np.asarray(p["a"], dtype=np.float64).reshape(n, n) / 65535.0
        b = np.asarray(p["b"], dtype=np.float64).reshape(n, n) / 65535.0
        s = structural_similarity(
            a, b, gaussian_weights=True, sigma=1.5, use_sample_covariance=False, data_range=1.0
        )
        q = peak_signal_noise_ratio(a, b, data_range=1.0)
        out.append({"ssim": float(s), "psnr": float(q)})
    print(json.dumps({"skimage": skimage.__version__, "results": out}))


if __name__ == "__main__":
    main()
