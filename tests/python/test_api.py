"""The Python package against the CLI (issue 20).

Every API result must equal the JSON of the cargo-built ``soller`` binary (``SOLLER_BIN``)
for the same design and options; arrays must have the shapes and sums their files state;
errors must carry the CLI's one-line message. Run by scripts/test-python.sh in a fresh venv
where ``pip install .`` installed the package.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse

import soller

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
BIN = os.environ.get("SOLLER_BIN", str(ROOT / "target" / "debug" / "soller"))
DESIGNS = [
    "prototype.json",
    "honeycomb-disc.json",
    "thin-300um.json",
    "lithography-7p5um.json",
    "gamma-lehr.json",
    "gamma-hegp.json",
]


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    p = subprocess.run([BIN, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"soller {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p


def cli_json(*args: str) -> object:
    return json.loads(cli(*args).stdout)


def cli_error(*args: str) -> str:
    p = cli(*args, check=False)
    assert p.returncode == 2, (p.returncode, p.stderr)
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: ") :]


# ------------------------------------------------------------------ design


def test_design_constructors_agree() -> None:
    path = EXAMPLES / "prototype.json"
    a = soller.Design.load(path)
    b = soller.Design.from_json(path.read_text())
    c = soller.Design.from_dict(json.loads(path.read_text()))
    assert a == b == c
    assert a.to_dict() == json.loads(path.read_text())
    assert soller.Design.from_dict(a.to_dict()) == a
    assert a.name == "prototype-6mm"


def test_replace_recomputes_alpha_by_eq1() -> None:
    d = soller.Design.load(EXAMPLES / "prototype.json").replace(height="8 mm")
    # Eq. 1, flat: α = 2·atan(a/H) with a = w − g = 0.8 mm, H = 8 mm.
    want = 2 * np.degrees(np.arctan(0.8 / 8.0))
    assert d.optics()["alpha_deg"] == pytest.approx(want, rel=1e-9)
    # A float is millimetres.
    assert d.replace(height=8.0).optics() == d.optics()
    # A key path reaches any section.
    e = d.replace(**{"optics.distances": ["5 cm"]})
    assert [b["distance_mm"] for b in e.optics()["blur"]] == [50.0]


@pytest.mark.parametrize("name", DESIGNS)
def test_optics_equals_cli(name: str) -> None:
    path = EXAMPLES / name
    got = soller.Design.load(path).optics()
    want = cli_json("optics", "--design", str(path), "--json")
    assert got == want


def test_resolved_equals_build_output(tmp_path: Path) -> None:
    path = EXAMPLES / "prototype.json"
    cli("build", str(path), "--format", "stl", "--no-report", "--out", str(tmp_path), "--quiet")
    want = json.loads((tmp_path / "design.json").read_text())
    assert soller.Design.load(path).resolved() == want


@pytest.mark.parametrize("name", ["prototype.json", "thin-300um.json"])
def test_evaluate_equals_dry_run(name: str) -> None:
    path = EXAMPLES / name
    d = soller.Design.load(path)
    ev = d.evaluate(formats=["stl", "glb"])
    want = cli_json("build", str(path), "--dry-run", "--json", "--format", "stl,glb")
    assert ev["plan"] == want
    assert ev["verdicts"] == want["verdicts"]
    assert ev["optics"] == d.optics()
    assert ev["refused"] is None
    # The one verdict sentence is the build's.
    table = cli("build", str(path), "--dry-run", "--format", "stl,glb").stdout
    assert f"verdict    {ev['sentence']}" in table


def test_evaluate_refusal_is_the_builds_message() -> None:
    path = EXAMPLES / "prototype.json"
    d = soller.Design.load(path)
    ev = d.evaluate(formats=["stl"], max_output="1 kB")
    msg = cli_error("build", str(path), "--dry-run", "--format", "stl", "--max-output", "1 kB")
    assert ev["refused"] == msg


# ------------------------------------------------------------------ solve


@pytest.mark.parametrize(
    "kwargs,argv",
    [
        (
            {"alpha": "15.19 deg", "pitch": "1.6 mm", "wall": "0.8 mm"},
            ["--alpha", "15.19 deg", "--pitch", "1.6 mm", "--wall", "0.8 mm"],
        ),
        (
            {"alpha": 15.19, "pitch": 1.6, "wall": 0.8},
            ["--alpha", "15.19 deg", "--pitch", "1.6 mm", "--wall", "0.8 mm"],
        ),
        (
            {"alpha": "20 deg", "height": "3 mm", "wall": "0.5 mm", "process": "sla"},
            ["--alpha", "20 deg", "--height", "3 mm", "--wall", "0.5 mm", "--process", "sla"],
        ),
    ],
)
def test_solve_equals_cli(kwargs: dict[str, object], argv: list[str]) -> None:
    assert soller.solve(**kwargs) == cli_json("solve", *argv, "--json")


def test_solve_height_is_eq1() -> None:
    r = soller.solve(alpha="15.19 deg", pitch="1.6 mm", wall="0.8 mm")
    # Eq. 1 inverted: H = a / tan(α/2).
    assert r["height_mm"] == pytest.approx(0.8 / np.tan(np.radians(15.19) / 2), rel=1e-9)


# ------------------------------------------------------------------ psf


def test_psf_arrays_and_stats(tmp_path: Path) -> None:
    path = EXAMPLES / "prototype.json"
    p = soller.Design.load(path).psf(distance="30 mm", pixels=63)
    want = cli_json(
        "psf", str(path), "--distance", "30 mm", "--pixels", "63", "--out", str(tmp_path), "--json"
    )
    assert p.stats == want
    assert p.image.shape == (63, 63) and p.image.dtype == np.float64
    assert p.visibility.shape == (63, 63)
    assert np.all(p.image >= 0) and np.all((p.visibility >= 0) & (p.visibility <= 1))
    # The image integrates to psf.json's gathered power.
    assert p.image.sum() * p.pixel_mm**2 == pytest.approx(want["gathered_w"], rel=1e-12)
    assert p.pixel_mm == pytest.approx(want["pixel_mm"], rel=1e-15)
    assert p.extent_mm[1] - p.extent_mm[0] == pytest.approx(want["window_mm"], rel=1e-12)
    # The profile equals psf-profile.csv.
    csv = np.loadtxt(tmp_path / "psf-profile.csv", delimiter=",", skiprows=2)
    assert p.profile.shape == csv.shape == (2001, 3)
    np.testing.assert_allclose(p.profile, csv, rtol=1e-9, atol=1e-300)
    # The support is Eq. 3's blur diameter b = 2·d·a/H (flat) within a few pixels.
    b = 2 * 30.0 * 0.8 / 6.0
    assert abs(want["support_x_mm"] - b) < 3 * p.pixel_mm


def test_psf_single_emitter_differs_from_average() -> None:
    d = soller.Design.load(EXAMPLES / "prototype.json")
    a = d.psf(distance="30 mm", pixels=31)
    s = d.psf(distance="30 mm", pixels=31, single=True)
    assert s.stats["mode"] == "single emitter" and a.stats["mode"] == "cell average"
    assert not np.allclose(a.image, s.image)


# ------------------------------------------------------------------ lc


def test_lc_transport_equals_mtx(tmp_path: Path) -> None:
    path = EXAMPLES / "lc-camera.json"
    cli("lc", str(path), "--out", str(tmp_path), "--pixels", "32")
    want = scipy.sparse.csr_matrix(scipy.io.mmread(tmp_path / "transport.mtx"))
    got = soller.Design.load(path).lc_transport(pixels=32)
    assert isinstance(got, scipy.sparse.csr_matrix)
    assert got.shape == want.shape and got.shape[1] == 32 * 32
    assert got.nnz == want.nnz
    # The .mtx holds shortest round-trip decimals: the values are the same doubles.
    assert (got != want).nnz == 0
    summary = json.loads((tmp_path / "transport.json").read_text())
    assert got.nnz == summary["nnz"]


# ------------------------------------------------------------------ camera


def test_camera_rows_equal_cli(tmp_path: Path) -> None:
    path = EXAMPLES / "lc-camera.json"
    opts = ["--train", "48", "--pixels", "16", "--distances", "30 mm", "--seed", "7"]
    # An explicit --inverse crosses as the CLI's. Dense: the structured path on the shipped
    # film (l = 6912 measurements) eigendecomposes a 6912² matrix, minutes of a dev build;
    # tests/camera.rs checks it on a small film.
    opts += ["--inverse", "dense"]
    want = json.loads(cli("camera", str(path), *opts, "--out", str(tmp_path), "--json").stdout)
    cam = soller.Design.load(path).camera(
        distances=["30 mm"], train=48, seed=7, pixels=16, inverse="dense"
    )
    assert cam.json == want
    assert want["inverse_method"] == "dense"
    assert len(cam.rows) == len(want["rows"]) > 0
    for row, w in zip(cam.rows, want["rows"]):
        assert row["ssim"] == w["ssim"] and row["psnr_db"] == w["psnr_db"]
        for key in ("truth_image", "sensor_image", "reconstruction_image"):
            img = row[key]
            assert img.shape == (16, 16) and img.dtype == np.float64
            assert np.all(np.isfinite(img))
    # The truth array is the truth PNG (16-bit, white = 1) before quantisation.
    import zlib  # noqa: F401  (PNG decoding below uses matplotlib's reader)
    from matplotlib import image as mpimg

    first = cam.rows[0]
    png = mpimg.imread(tmp_path / "camera" / first["truth"])
    assert np.max(np.abs(png - np.clip(first.truth_image, 0, 1))) <= 1 / 65535 + 1e-7


# ------------------------------------------------------------------ wave


def test_wave_equals_cli() -> None:
    angles = np.arange(0.0, 10.0, 2.0)
    w = soller.wave(hole="4 um", height="20 um", wavelength="550 nm", angles=angles)
    want = cli_json(
        "wave", "--hole", "4 um", "--height", "20 um", "--wavelength", "550 nm",
        "--angles", "0,2,4,6,8", "--json",
    )
    assert w.json == want
    np.testing.assert_array_equal(w.angles_deg, angles)
    assert w.transmission.shape == (5,)
    assert w.fresnel_number == pytest.approx(0.004**2 / (550e-6 * 0.020), rel=1e-5)
    # Geometric T(θ) = max(0, 1 − H·tanθ/a).
    geo = np.maximum(0, 1 - 0.020 * np.tan(np.radians(angles)) / 0.004)
    np.testing.assert_allclose(w.transmission_geometric, geo, rtol=1e-5, atol=1e-6)


def test_wave_rcwa_masks_unconverged_angles() -> None:
    """The 2-D RCWA through Python equals the CLI; the per-polarisation columns are masked
    arrays whose masked entries are exactly the CLI's nulls (an unconverged angle), with no NaN
    anywhere."""
    args = dict(pitch="2 um", hole="1 um", height="3 um", wavelength="550 nm",
                wall_index="1.5+0.05i", method="rcwa", orders=3, angles=[0, 6, 12])
    w = soller.wave(**args)
    want = cli_json(
        "wave", "--pitch", "2 um", "--hole", "1 um", "--height", "3 um", "--wavelength",
        "550 nm", "--wall-index", "1.5+0.05i", "--method", "rcwa", "--orders", "3",
        "--angles", "0,6,12", "--json",
    )
    assert w.json == want
    assert w.method == "rcwa" and w.orders == want["orders"] and w.orders >= 9
    for name in ("transmission", "transmission_s", "transmission_p", "transmission_0th"):
        col = getattr(w, name)
        assert isinstance(col, np.ma.MaskedArray) and col.shape == (3,)
        nulls = [v is None for v in want[name]]
        assert list(np.ma.getmaskarray(col)) == nulls
        assert np.all(np.isfinite(col.data))
        np.testing.assert_allclose(col.compressed(), [v for v in want[name] if v is not None])
    # 3 orders per axis is far from converged at this contrast: at least one angle is masked,
    # and its estimate is kept in the report.
    masked = list(np.ma.getmaskarray(w.transmission))
    assert any(masked)
    est = want["convergence"]["unconverged_estimate"]
    assert [e is not None for e in est] == masked
    assert want["convergence"]["converged_at"] == [not m for m in masked]
    # Unpolarised is the mean of s and p wherever all three converged.
    both = ~np.ma.getmaskarray(w.transmission_s) & ~np.ma.getmaskarray(w.transmission_p)
    np.testing.assert_allclose(
        w.transmission.data[both], (w.transmission_s.data[both] + w.transmission_p.data[both]) / 2,
        rtol=1e-9,
    )


# ------------------------------------------------------------------ explore

VARY = ["pitch=1 mm:2 mm:5", "wall=0.4 mm:0.8 mm:3"]


def explore_cli(tmp_path: Path) -> dict[str, object]:
    argv = ["explore", str(EXAMPLES / "prototype.json")]
    for v in VARY:
        argv += ["--vary", v]
    return json.loads(cli(*argv, "--out", str(tmp_path), "--json").stdout)


def test_explore_equals_cli(tmp_path: Path) -> None:
    rows = soller.Design.load(EXAMPLES / "prototype.json").explore(vary=VARY)
    want = explore_cli(tmp_path)
    assert rows.exploration == want
    assert list(rows) == want["rows"]
    assert len(rows) == 15 and any(r["pareto"] for r in rows)
    df = rows.to_pandas()
    assert df.shape[0] == 15 and "pitch_mm" in df.columns


def test_explore_on_dask_equals_local() -> None:
    from dask.distributed import Client, LocalCluster

    d = soller.Design.load(EXAMPLES / "prototype.json")
    local = d.explore(vary=VARY)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            remote = d.explore(vary=VARY, client=client, parts=4)
            pids = set(client.run(os.getpid).values())
    assert remote.exploration == local.exploration
    assert os.getpid() not in pids and len(pids) == 2


# ------------------------------------------------------------------ build and check


def test_build_summary_and_atomic_files(tmp_path: Path) -> None:
    out = tmp_path / "b"
    s = soller.Design.load(EXAMPLES / "prototype.json").build(out, ["stl"], no_report=True)
    assert s == json.loads((out / "summary.json").read_text())
    assert s["verdicts"] == cli_json(
        "build", str(EXAMPLES / "prototype.json"), "--dry-run", "--json", "--format", "stl"
    )["verdicts"]
    assert (out / "collimator.stl").stat().st_size == 84 + 50 * s["triangles"]
    assert not [p for p in out.rglob("*") if ".part" in p.name or p.name.startswith(".")]
    assert soller.check(out / "collimator.stl") == cli_json(
        "check", str(out / "collimator.stl"), "--json"
    )
    assert soller.check(out / "collimator.stl")["passed"] is True


def test_check_refuses_a_non_mesh(tmp_path: Path) -> None:
    f = tmp_path / "x.stl"
    f.write_text("hello, not a mesh at all, just text long enough to be looked at\n")
    msg = cli_error("check", str(f))
    with pytest.raises(soller.DesignError) as e:
        soller.check(f)
    assert str(e.value) == msg


# ------------------------------------------------------------------ errors


def test_design_error_is_the_cli_message(tmp_path: Path) -> None:
    doc = json.loads((EXAMPLES / "prototype.json").read_text())
    doc["collimator"]["wall"] = "2 mm"
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    msg = cli_error("optics", "--design", str(f), "--json")
    with pytest.raises(soller.DesignError) as e:
        soller.Design.load(f)
    assert str(e.value) == msg
    assert isinstance(e.value, ValueError)
    assert "collimator.wall" in str(e.value)


def test_argument_errors_are_the_cli_message() -> None:
    msg = cli_error("solve", "--alpha", "abc", "--pitch", "1.6 mm", "--wall", "0.8 mm")
    with pytest.raises(soller.DesignError) as e:
        soller.solve(alpha="abc", pitch="1.6 mm", wall="0.8 mm")
    assert str(e.value) == msg
    with pytest.raises(soller.DesignError, match="unexpected argument '--colour'"):
        soller.solve(alpha="15 deg", pitch="1.6 mm", wall="0.8 mm", colour="red")
    with pytest.raises(soller.DesignError, match="finite"):
        soller.solve(alpha=float("nan"), pitch=1.6, wall=0.8)
    with pytest.raises(soller.DesignError, match="not a design field"):
        soller.Design.load(EXAMPLES / "prototype.json").replace(colour="red")


# ------------------------------------------------------------------ GIL and the command


def test_heavy_calls_release_the_gil() -> None:
    d = soller.Design.load(EXAMPLES / "prototype.json")
    window: list[float] = []

    def work() -> None:
        window.append(time.perf_counter())
        d.psf(distance="30 mm", pixels=255, phases=64)
        window.append(time.perf_counter())

    stamps: list[float] = []
    t = threading.Thread(target=work)
    t.start()
    while t.is_alive():
        stamps.append(time.perf_counter())
        for _ in range(200):
            pass
    t.join()
    start, end = window
    assert end - start > 0.05, "the PSF was too quick to show anything"
    # This thread's time stamps inside the call: with the GIL held for the whole call it
    # could not run at all (one gap as long as the call); released, it keeps running.
    inside = [start] + [s for s in stamps if start < s < end] + [end]
    gap = max(b - a for a, b in zip(inside, inside[1:]))
    assert len(inside) > 100, len(inside)
    assert gap < 0.5 * (end - start), (gap, end - start)


def test_wheel_command_prints_the_binarys_bytes() -> None:
    exe = Path(sys.executable).with_name("soller")
    assert exe.exists(), exe
    for argv in (
        ["optics", "--design", str(EXAMPLES / "prototype.json"), "--json"],
        ["optics", "--height", "6 mm", "--pitch", "1.6 mm", "--wall", "0.8 mm"],
        ["solve", "--alpha", "15.19 deg", "--pitch", "1.6 mm", "--wall", "0.8 mm", "--json"],
    ):
        a = subprocess.run([str(exe), *argv], capture_output=True)
        b = subprocess.run([BIN, *argv], capture_output=True)
        assert a.returncode == b.returncode == 0
        assert a.stdout == b.stdout and len(a.stdout) > 100
    bad = ["optics", "--height", "-6 mm", "--pitch", "1.6 mm", "--wall", "0.8 mm"]
    a = subprocess.run([str(exe), *bad], capture_output=True)
    b = subprocess.run([BIN, *bad], capture_output=True)
    assert a.returncode == b.returncode == 2
    assert a.stderr == b.stderr
