"""The examples in examples/python run and draw their figures (issue 20)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from matplotlib import image as mpimg

ROOT = Path(__file__).resolve().parents[2]


def test_pitch_sweep_saves_its_figures(tmp_path: Path) -> None:
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples/python/pitch_sweep.py"), str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    for name in ("pitch_sweep.png", "psf.png"):
        img = mpimg.imread(tmp_path / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
        # Something is drawn: not a blank page.
        assert img[..., :3].std() > 0.05


def test_dask_sweep_agrees_with_the_local_sweep() -> None:
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples/python/dask_sweep.py")],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "on the Pareto front" in p.stdout
