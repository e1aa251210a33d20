"""Notebook-style session: sweep the pitch of the paper's prototype, plot the light
gathering L against the blur, and draw the PSF of the best point. Saves PNGs.

    python examples/python/pitch_sweep.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np

import soller

ROOT = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "python"
out.mkdir(parents=True, exist_ok=True)

design = soller.Design.load(ROOT / "examples" / "prototype.json")

# The pitch from 1 mm to 3 mm at the prototype's 6 mm height and 0.8 mm walls.
pitches = np.linspace(1.0, 3.0, 9)
light: list[float] = []
blur: list[float] = []
for w in pitches:
    o = design.replace(pitch=float(w)).optics()
    light.append(o["light_gathering"])
    blur.append(o["blur"][0]["diameter_mm"])  # Eq. 3 at the first distance (3 cm)

fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(blur, light, "o-")
for w, b, lg in zip(pitches, blur, light):
    ax.annotate(f"w = {w:.2f} mm", (b, lg), fontsize=7, xytext=(3, 3), textcoords="offset points")
ax.set_xlabel("blur diameter b at 3 cm (mm), Eq. 3")
ax.set_ylabel("light gathering L = NA²·f, Eq. 6")
ax.set_title(f"{design.name}: pitch sweep, H = 6 mm, g = 0.8 mm")
fig.tight_layout()
fig.savefig(out / "pitch_sweep.png", dpi=120)
plt.close(fig)

# The PSF of the prototype at 3 cm: the image, with its extent in mm, and its profile.
psf = design.psf(distance="30 mm", pixels=127)
fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
a1.imshow(psf.image, extent=psf.extent_mm, cmap="gray")
a1.set_xlabel("x (mm)")
a1.set_ylabel("y (mm)")
a1.set_title("PSF at 3 cm (cell average)")
a2.plot(psf.profile[:, 0], psf.profile[:, 1])
a2.set_xlabel("x (mm)")
a2.set_ylabel("irradiance (W/mm² for 1 W/sr)")
a2.set_title(f"support {psf.stats['support_x_mm']:.2f} mm")
fig.tight_layout()
fig.savefig(out / "psf.png", dpi=120)
plt.close(fig)

print(f"wrote {out / 'pitch_sweep.png'} and {out / 'psf.png'}")
