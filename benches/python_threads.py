"""Benchmark: two Python threads running two PSFs against the same two one after the other
(issue 20: the extension releases the GIL in every heavy call). Prints the ratio quoted in
the README. Run with the package installed (release build: `pip install .`):

    python benches/python_threads.py [--threads-per-psf 1]

`RAYON_NUM_THREADS=1` makes each PSF single-threaded, as a caller running its own threads
(dask workers, a thread pool) would; without it each PSF already uses every core through
rayon, and the threads can only share them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pixels", type=int, default=255)
    ap.add_argument("--phases", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    import soller

    d = soller.Design.load(ROOT / "examples" / "prototype.json")

    def one() -> None:
        d.psf(distance="30 mm", pixels=args.pixels, phases=args.phases)

    one()  # warm up
    serial, threaded = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        one()
        one()
        serial.append(time.perf_counter() - t)
        t = time.perf_counter()
        ts = [threading.Thread(target=one) for _ in range(2)]
        for th in ts:
            th.start()
        for th in ts:
            th.join()
        threaded.append(time.perf_counter() - t)
    s, p = statistics.median(serial), statistics.median(threaded)
    print(
        f"PSF {args.pixels}² px, {args.phases} phases, RAYON_NUM_THREADS="
        f"{os.environ.get('RAYON_NUM_THREADS', 'all')}, {os.cpu_count()} cores: "
        f"two in sequence {s:.3f} s, two in threads {p:.3f} s, speed-up {s / p:.2f}x"
    )


if __name__ == "__main__":
    main()
