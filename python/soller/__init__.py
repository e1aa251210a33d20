"""soller: CAD for optical Söller collimators, from Python.

The same engine as the ``soller`` command, with results as numpy and scipy objects. Every
call goes through the library's one evaluation, so the numbers and verdicts here are the
CLI's: ``Design.optics()`` equals ``soller optics --design F --json`` key for key, and
``solve(...)`` equals ``soller solve ... --json``.

Conventions
-----------
* Quantities are strings with units (``"6 mm"``, ``"800 um"``, ``"550 nm"``,
  ``"15.19 deg"``) or plain numbers: lengths in millimetres, angles in degrees.
* Keyword arguments are the CLI's flags (``wall_index=`` is ``--wall-index``), parsed by the
  CLI's own parser, so defaults, ranges and messages are the CLI's.
* Results carry their units in their key names, as the JSON does (``alpha_deg``,
  ``blur_mm``); angles are in degrees.
* Bad input raises :class:`DesignError` (a ``ValueError``) with the CLI's one-line message,
  naming the field, the value and the limit.

>>> import soller
>>> d = soller.Design.from_dict({"name": "demo", "collimator": {
...     "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
...     "outline": {"rectangle": {"width": "60 mm", "depth": "60 mm"}}}})
>>> round(d.optics()["alpha_deg"], 4)
15.1893
"""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence, Union, cast

import numpy as np

from . import _soller
from ._soller import DesignError, SollerError

__all__ = [
    "Camera",
    "CameraRow",
    "Design",
    "DesignError",
    "ExploreRows",
    "Psf",
    "SollerError",
    "Wave",
    "check",
    "schema",
    "solve",
    "wave",
]

__version__: str = _soller.__version__

#: A quantity: a string with its unit, or a number (millimetres, or degrees for angles).
Quantity = Union[str, float, int]

# Flags whose plain numbers are angles (degrees) rather than lengths (millimetres).
_ANGLES = frozenset({"alpha", "angles", "fov", "max_angle"})
# Flags whose values are counts, seeds or plain numbers: passed as they are, without a unit.
_PLAIN = frozenset(
    {
        "pixels",
        "train",
        "seed",
        "phases",
        "profile_samples",
        "camera_train",
        "camera_pixels",
        "snr",
        "photons",
        "read_noise",
        "ambient",
        "max_output",
        "format",
        "process",
        "hole",
        "solve",
        "vary",
        "wall_index",
        "template",
        "out",
        "expect_genus",
        "expect_volume",
        "volume_tol",
        "lattice",
        "image",
        "images",
        "orders",
    }
)
# The collimator's own fields, which Design.replace(...) sets without a section prefix.
_COLLIMATOR = ("alpha", "height", "pitch", "wall", "lattice", "outline", "border", "bend_radius")
_DIMENSIONS = ("height", "pitch", "wall")


def _number(name: str, v: float) -> str:
    if not math.isfinite(v):
        raise DesignError(f"{name} = {v}: must be a finite number")
    return repr(float(v))


def _quantity(name: str, v: Any) -> str:
    """One value as the CLI reads it: a string as it is, a number with its unit."""
    if isinstance(v, bool):
        raise DesignError(f"{name} = {v}: must be a quantity, not a boolean")
    if isinstance(v, str):
        return v
    if isinstance(v, complex):
        return f"{_number(name, v.real)}{'+' if v.imag >= 0 else '-'}{_number(name, abs(v.imag))}i"
    if isinstance(v, (int, float, np.integer, np.floating)):
        if name in _PLAIN:
            return str(v) if isinstance(v, (int, np.integer)) else _number(name, float(v))
        unit = "deg" if name in _ANGLES else "mm"
        return f"{_number(name, float(v))} {unit}"
    if isinstance(v, os.PathLike):
        return str(os.fspath(v))
    raise DesignError(f"{name} = {v!r}: must be a string with a unit or a number")


def _argv(command: str, positional: Sequence[str], options: Mapping[str, Any]) -> list[str]:
    """The CLI command line for keyword arguments (``wall_index=`` → ``--wall-index``)."""
    argv = [command, *positional]
    for name, v in options.items():
        if v is None or v is False:
            continue
        flag = "--" + name.replace("_", "-")
        if v is True:
            argv.append(flag)
        elif name == "angles" and not isinstance(v, str):
            values = np.asarray(v, dtype=float).ravel()
            argv += [flag, ",".join(_number(name, float(x)) for x in values)]
        elif name == "format" and not isinstance(v, str):
            argv += [flag, ",".join(str(f) for f in v)]
        elif isinstance(v, (list, tuple, np.ndarray)):
            for item in v:
                argv += [flag, _quantity(name, item)]
        else:
            argv += [flag, _quantity(name, v)]
    return argv


def _loads(text: str) -> dict[str, Any]:
    """A JSON object the library printed."""
    v = json.loads(text)
    if not isinstance(v, dict):
        raise SollerError(f"expected a JSON object from soller, got {type(v).__name__}")
    return v


class Design:
    """A collimator design: the design file's document, validated by soller.

    Create one with :meth:`load`, :meth:`from_dict` or :meth:`from_json`; every method
    evaluates it with the library the CLI uses.

    >>> d = Design.from_dict({"name": "demo", "collimator": {
    ...     "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
    ...     "outline": {"rectangle": {"width": "20 mm", "depth": "20 mm"}}}})
    >>> d.name
    'demo'
    """

    __slots__ = ("_doc", "_text", "_source")

    def __init__(self, text: str, source: str = "<design>") -> None:
        """Validates the design JSON ``text``; ``source`` names it in messages.

        >>> Design('{"name": "x", "collimator": {"height": "6 mm"}}')
        Traceback (most recent call last):
        ...
        soller.DesignError: <design>: collimator: missing field `outline` ...
        """
        _soller.resolved(text, source)
        self._text = text
        self._source = source
        self._doc: dict[str, Any] = json.loads(text)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Design:
        """Reads a design file.

        >>> Design.load("examples/prototype.json").name  # doctest: +SKIP
        'prototype-6mm'
        """
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as e:
            raise DesignError(f"design = {p}: cannot be read: {e.strerror}") from e
        return cls(text, str(p))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Design:
        """A design from a dict shaped like the design file.

        >>> Design.from_dict({"name": "demo", "collimator": {"alpha": "15 deg",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"rectangle": {"width": "20 mm", "depth": "20 mm"}}}}).name
        'demo'
        """
        return cls(json.dumps(d), "<dict>")

    @classmethod
    def from_json(cls, text: str) -> Design:
        """A design from JSON text.

        >>> Design.from_json('{"name": "j", "collimator": {"height": "6 mm", "pitch": "1.6 mm",'
        ...     ' "wall": "0.8 mm", "outline": {"circle": {"diameter": "20 mm"}}}}').name
        'j'
        """
        return cls(text, "<json>")

    @property
    def name(self) -> str:
        """The design's name."""
        return str(self._doc.get("name", ""))

    def to_dict(self) -> dict[str, Any]:
        """The document as written (a copy): ``Design.from_dict(d.to_dict())`` is ``d``.

        >>> Design.from_dict({"name": "n", "collimator": {"height": "6 mm", "pitch": "1.6 mm",
        ...     "wall": "0.8 mm", "outline": {"circle": {"diameter": "20 mm"}}}}
        ...     ).to_dict()["collimator"]["height"]
        '6 mm'
        """
        return copy.deepcopy(self._doc)

    def to_json(self) -> str:
        """The document as JSON text."""
        return json.dumps(self._doc, indent=2)

    def resolved(self) -> dict[str, Any]:
        """The resolved design (every quantity solved, with its unit), as ``build`` writes
        ``design.json``.

        >>> Design.from_dict({"name": "r", "collimator": {"alpha": "15.19 deg",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"circle": {"diameter": "20 mm"}}}}).resolved()["collimator"]["height"]
        '5.9997... mm'
        """
        return _loads(_soller.resolved(self._text, self._source))

    def replace(self, **changes: Any) -> Design:
        """A copy with fields changed. A collimator field is named alone
        (``height="8 mm"``); any other by its key path (``**{"optics.distances": ["5 cm"]}``)
        or its section (``optics={...}``). Numbers are millimetres (degrees for ``alpha``).

        Changing H, w or g of a design that also gives α drops α, so that α follows Eq. 1
        (as ``soller optics --design F --height ...`` recomputes it).

        >>> d = Design.from_dict({"name": "p", "collimator": {"alpha": "15.19 deg",
        ...     "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"circle": {"diameter": "20 mm"}}}})
        >>> round(d.replace(height="8 mm").optics()["alpha_deg"], 3)
        11.421
        """
        doc = copy.deepcopy(self._doc)
        col = doc.setdefault("collimator", {})
        for key, value in changes.items():
            if "." in key:
                *parents, leaf = key.split(".")
                node = doc
                for part in parents:
                    nxt = node.setdefault(part, {})
                    if not isinstance(nxt, dict):
                        raise DesignError(f"{key} = {value!r}: {part} is not a section")
                    node = nxt
                node[leaf] = value
                continue
            if key in _COLLIMATOR:
                col[key] = _quantity(key, value) if key not in ("lattice", "outline") else value
            elif key in ("name", "optics", "mesh", "process", "lc", "litho", "two_photon"):
                doc[key] = value
            else:
                raise DesignError(
                    f"{key} = {value!r}: not a design field; name a collimator field "
                    f"({', '.join(_COLLIMATOR)}) or a key path such as optics.distances"
                )
        changed = set(changes)
        if (
            "alpha" in col
            and "alpha" not in changed
            and changed & set(_DIMENSIONS)
            and all(k in col for k in _DIMENSIONS)
        ):
            del col["alpha"]
        return Design(json.dumps(doc), self._source)

    def optics(self) -> dict[str, Any]:
        """Every optical figure (Eq. 1–6, diffraction, wave rows, pinhole comparison): equal to
        ``soller optics --design F --json``.

        >>> d = Design.from_dict({"name": "o", "collimator": {"height": "6 mm",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"circle": {"diameter": "20 mm"}}}})
        >>> d.optics()["light_gathering"]  # Eq. 6
        0.0010917...
        """
        return _loads(_soller.optics(self._text, self._source))

    def evaluate(self, formats: Sequence[str] | str | None = None, **options: Any) -> dict[str, Any]:
        """The whole evaluation, as ``soller build`` computes it before writing: ``optics``,
        ``fabrication`` (every process with its binding limit), ``verdicts`` (the one
        verdict) and its ``sentence``, ``warnings``, and ``plan``, equal to
        ``soller build --dry-run --json`` for the same ``formats`` and options. ``refused`` is
        the message a build would exit with (or ``None``).

        >>> d = Design.from_dict({"name": "e", "collimator": {"height": "6 mm",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}})
        >>> ev = d.evaluate(formats=["stl"])
        >>> ev["plan"]["holes"], ev["refused"]
        (25, None)
        """
        opts = dict(options)
        if formats is not None:
            opts["format"] = formats
        return _loads(_soller.evaluate(self._text, self._source, _argv("build", ["<design>"], opts)))

    def psf(
        self,
        distance: Quantity | None = None,
        pixels: int = 255,
        single: bool = False,
        **options: Any,
    ) -> Psf:
        """The point-spread function (``soller psf``): the image of a point source at
        ``distance`` from the LC plane (default: the design's first distance).

        Options are ``soller psf``'s flags: ``window``, ``phases``, ``offset_x``,
        ``offset_y``, ``profile_samples``.

        >>> d = Design.from_dict({"name": "p", "collimator": {"height": "6 mm",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"circle": {"diameter": "20 mm"}}}})
        >>> p = d.psf(distance="30 mm", pixels=63)
        >>> p.image.shape, p.stats["pixels"]
        ((63, 63), 63)
        """
        opts = {"distance": distance, "pixels": pixels, "single": single, **options}
        image, visibility, pixel, profile, stats = _soller.psf(
            self._text, self._source, _argv("psf", ["<design>"], opts)
        )
        return Psf(image, visibility, pixel, profile, _loads(stats))

    def lc_transport(self, pixels: int | None = None) -> Any:
        """The LC film's light-transport matrix T (measurements × pixels) as a
        ``scipy.sparse.csr_matrix``, equal to ``transport.mtx`` of ``soller lc``.

        >>> d = Design.from_dict({"name": "lc", "lc": {}, "collimator": {"height": "6 mm",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"rectangle": {"width": "20 mm", "depth": "20 mm"}}}})
        >>> T = d.lc_transport(pixels=16)
        >>> T.shape[1]
        256
        """
        import scipy.sparse

        n = 64 if pixels is None else int(pixels)
        indptr, indices, data, rows, cols = _soller.lc_transport(self._text, self._source, n)
        return scipy.sparse.csr_matrix((data, indices, indptr), shape=(rows, cols))

    def camera(
        self,
        distances: Sequence[Quantity] | None = None,
        train: int | None = None,
        seed: int | None = None,
        **options: Any,
    ) -> Camera:
        """The camera simulation (``soller camera``): reconstructions with and without the
        collimator, scored by SSIM and PSNR. Options are its flags: ``pixels`` (up to 256),
        ``inverse`` (``"auto"``, ``"dense"``, ``"structured"``), ``photons``, ``read_noise``,
        ``exposure`` (``"equal"``, ``"paper"``, ``"collimator=3,bare=1"``), ``snr`` (the old
        fixed SNR), ``ambient``, ``image`` (PNG paths).

        >>> d = Design.load("examples/lc-camera.json")  # doctest: +SKIP
        >>> rows = d.camera(train=64, pixels=16).rows  # doctest: +SKIP
        """
        opts = {"distances": distances, "train": train, "seed": seed, **options}
        text, images = _soller.camera(self._text, self._source, _argv("camera", ["<design>"], opts))
        return Camera(_loads(text), dict(images))

    def explore(
        self,
        vary: Sequence[str] | str,
        solve: str | None = None,
        client: Any = None,
        parts: int | None = None,
    ) -> ExploreRows:
        """A grid sweep (``soller explore``): one row per point with its figures, verdicts and
        Pareto flag, as ``explore.json``'s ``rows``.

        ``vary`` takes ``soller explore --vary`` ranges (``"pitch=1 mm:3 mm:11"``). With a
        ``dask.distributed.Client``, the grid's rows are finished in ``parts`` pieces on its
        workers and put together here; the rows equal the local sweep's.

        >>> d = Design.from_dict({"name": "x", "collimator": {"alpha": "15 deg",
        ...     "pitch": "1.6 mm", "wall": "0.8 mm",
        ...     "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}})
        >>> rows = d.explore(vary=["pitch=1 mm:2 mm:3"])
        >>> [r["pitch_mm"] for r in rows]
        [1.0, 1.5, 2.0]
        """
        ranges = [vary] if isinstance(vary, str) else list(vary)
        argv = _argv("explore", ["<design>"], {"vary": ranges, "solve": solve})
        if client is None:
            e = _loads(_soller.explore(self._text, self._source, argv))
        else:
            e = _explore_distributed(self._text, self._source, argv, client, parts)
        return ExploreRows(e["rows"], e)

    def build(
        self,
        out: str | os.PathLike[str],
        formats: Sequence[str] | str | None = None,
        **options: Any,
    ) -> dict[str, Any]:
        """Builds the design into the folder ``out`` as ``soller build`` does (every file
        staged, then renamed into place) and returns ``summary.json`` as a dict. Options are
        its flags (``no_report=True``, ``no_camera=True``, ``allow_large=True``,
        ``max_output="1 GB"``).

        >>> s = Design.load("examples/prototype.json").build("out/p", ["stl"])  # doctest: +SKIP
        """
        opts: dict[str, Any] = {"out": os.fspath(out), **options}
        if formats is not None:
            opts["format"] = formats
        return _loads(_soller.build(self._text, self._source, _argv("build", ["<design>"], opts)))

    def __repr__(self) -> str:
        return f"Design({self.name!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Design) and self._doc == other._doc

    __hash__ = None  # type: ignore[assignment]


def _explore_part(text: str, source: str, argv: list[str], start: int, end: int) -> str:
    """One part of a distributed sweep (run on a dask worker)."""
    return _soller.explore_part(text, source, argv, start, end)


def _explore_distributed(
    text: str, source: str, argv: list[str], client: Any, parts: int | None
) -> dict[str, Any]:
    n = _soller.explore_rows(text, source, argv)
    if parts is None:
        workers = len(client.scheduler_info().get("workers", {})) or 1
        parts = max(1, 4 * workers)
    parts = max(1, min(int(parts), max(n, 1)))
    bounds = [(n * i // parts, n * (i + 1) // parts) for i in range(parts)]
    futures = [
        client.submit(_explore_part, text, source, argv, a, b, pure=False) for a, b in bounds
    ]
    results = client.gather(futures)
    return _loads(_soller.explore_assemble(text, source, argv, list(results)))


class Psf:
    """A point-spread function (``Design.psf``).

    Attributes:
        image: irradiance, a 2-D float64 array (row 0 at +y, the top), W/mm².
        visibility: the fraction of emitter positions whose ray passes, same shape.
        pixel_mm: the pixel size on the film, mm.
        extent_mm: (left, right, bottom, top) of the image, mm, for ``imshow(extent=...)``.
        profile: the line profile through the foot point, an (M, 3) array of
            (x mm, irradiance W/mm², visibility).
        stats: ``psf.json``'s figures, as the CLI writes them; for a bent plate
            ``stats["field"]`` is the field-dependent PSF (apex, field edge and the blur
            map across the film, with ``why_not_eq3``).
    """

    __slots__ = ("image", "visibility", "pixel_mm", "extent_mm", "profile", "stats")

    def __init__(
        self,
        image: np.ndarray,
        visibility: np.ndarray,
        pixel_mm: float,
        profile: np.ndarray,
        stats: dict[str, Any],
    ) -> None:
        self.image = image
        self.visibility = visibility
        self.pixel_mm = float(pixel_mm)
        half = image.shape[0] * self.pixel_mm / 2.0
        self.extent_mm = (-half, half, -half, half)
        self.profile = profile
        self.stats = stats

    def __repr__(self) -> str:
        return f"Psf({self.image.shape[0]}x{self.image.shape[1]}, pixel {self.pixel_mm:g} mm)"


class CameraRow(dict):  # type: ignore[type-arg]
    """One scored reconstruction of :class:`Camera`: camera.json's row (``image``,
    ``distance_mm``, ``collimator``, ``ssim``, ``psnr_db``, ``sensor_ssim``), with the
    ``truth_image``, ``sensor_image`` and ``reconstruction_image`` as 2-D float64 arrays."""

    @property
    def truth_image(self) -> np.ndarray:
        """The test image."""
        return cast(np.ndarray, self["truth_image"])

    @property
    def sensor_image(self) -> np.ndarray:
        """The sensor-plane image, mean-matched to the truth."""
        return cast(np.ndarray, self["sensor_image"])

    @property
    def reconstruction_image(self) -> np.ndarray:
        """The reconstruction."""
        return cast(np.ndarray, self["reconstruction_image"])


class Camera:
    """The result of ``Design.camera``: ``json`` is camera.json; ``rows`` are its scored
    rows as :class:`CameraRow` with the images attached."""

    __slots__ = ("json", "rows")

    def __init__(self, doc: dict[str, Any], images: dict[str, np.ndarray]) -> None:
        self.json = doc
        rows = []
        for r in doc.get("rows", []):
            row = CameraRow(r)
            row["truth_image"] = images[r["truth"]]
            row["sensor_image"] = images[r["sensor"]]
            row["reconstruction_image"] = images[r["reconstruction"]]
            rows.append(row)
        self.rows: list[CameraRow] = rows

    def __repr__(self) -> str:
        return f"Camera({len(self.rows)} rows)"


class ExploreRows(list):  # type: ignore[type-arg]
    """The rows of a sweep (a list of dicts, as ``explore.json``'s ``rows``); ``exploration``
    is the whole ``explore.json``."""

    def __init__(self, rows: Iterable[dict[str, Any]], exploration: dict[str, Any]) -> None:
        super().__init__(rows)
        self.exploration = exploration

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (needs pandas), nested values flattened with
        ``pandas.json_normalize``."""
        import pandas

        return pandas.json_normalize(list(self))


def _masked(values: Any) -> Any:
    """A float array with ``null`` entries (an unconverged RCWA angle) masked, never NaN."""
    items = list(values)
    mask = [v is None for v in items]
    data = [0.0 if v is None else float(v) for v in items]
    return np.ma.MaskedArray(np.asarray(data, dtype=float), mask=np.asarray(mask, dtype=bool))


def _masked_or_none(values: Any) -> Any:
    """:func:`_masked` of an RCWA-only column, ``None`` where the solver has none (BPM)."""
    return None if values is None else _masked(values)


class Wave:
    """The wave optics of the lattice (``soller wave``): ``angles_deg`` and the transmissions
    as numpy arrays, the acceptance figures, and ``json``, the CLI's whole report.

    The transmissions are ``numpy.ma.MaskedArray``: an angle whose RCWA value did not converge
    to the stated rule (``convergence``) is masked, its estimate kept only in
    ``json["convergence"]["unconverged_estimate"]``. ``transmission_s``, ``transmission_p`` and
    ``transmission_0th`` are ``None`` for the scalar BPM, which has no polarisation."""

    __slots__ = (
        "json",
        "method",
        "orders",
        "angles_deg",
        "transmission",
        "transmission_s",
        "transmission_p",
        "transmission_0th",
        "transmission_geometric",
        "transmission_normal",
        "acceptance_fwhm_deg",
        "acceptance_fwhm_geometric_deg",
        "fresnel_number",
        "regime",
    )

    def __init__(self, doc: dict[str, Any]) -> None:
        self.json = doc
        self.method: str = doc["method"]
        self.orders: int | None = doc.get("orders")
        self.angles_deg = np.asarray(doc["angles_deg"], dtype=float)
        self.transmission = _masked(doc["transmission"])
        self.transmission_s = _masked_or_none(doc.get("transmission_s"))
        self.transmission_p = _masked_or_none(doc.get("transmission_p"))
        self.transmission_0th = _masked_or_none(doc.get("transmission_0th"))
        self.transmission_geometric = np.asarray(doc["transmission_geometric"], dtype=float)
        self.transmission_normal: float | None = doc["transmission_normal"]
        self.acceptance_fwhm_deg: float | None = doc["acceptance_fwhm_deg"]
        self.acceptance_fwhm_geometric_deg: float = doc["acceptance_fwhm_geometric_deg"]
        self.fresnel_number: float = doc["fresnel_number"]
        self.regime: str = doc["regime"]

    def __repr__(self) -> str:
        return f"Wave({self.method}, N_F = {self.fresnel_number:g}, {self.regime})"


def solve(**options: Any) -> dict[str, Any]:
    """Inverse design (``soller solve``): the missing dimensions for a target α, equal to
    ``soller solve ... --json``. Options are its flags: ``alpha``, ``height``, ``pitch``,
    ``wall``, ``process``, ``bend_radius``, ``width``, ``design``, ...

    >>> r = solve(alpha="15.19 deg", pitch="1.6 mm", wall="0.8 mm")
    >>> round(r["height_mm"], 4)  # Eq. 1: H = a / tan(α/2)
    5.9997
    """
    return _loads(_soller.solve(_argv("solve", [], options)))


def wave(
    hole: Quantity,
    height: Quantity,
    wavelength: Quantity | None = None,
    wall_index: str | complex | None = None,
    angles: Any = None,
    pitch: Quantity | None = None,
    method: str | None = None,
    orders: int | None = None,
) -> Wave:
    """The wave optics of the lattice (``soller wave``): the scalar BPM of one hole, or with a
    ``pitch`` the rigorous RCWA of the lattice (``method`` ``"rcwa"``, ``"rcwa-1d"``, ``"bpm"``
    or ``"auto"``; ``orders`` per axis). ``angles`` is an array of degrees (or the CLI's
    ``"0:20:2"``).

    >>> w = wave(hole="4 um", height="20 um", wavelength="550 nm", angles=[0, 2, 4])
    >>> w.transmission.shape
    (3,)
    >>> r = wave(pitch="2 um", hole="1 um", height="2 um", wavelength="550 nm", angles=[0, 4],
    ...          method="rcwa", orders=5)
    >>> r.method, r.orders, r.transmission_s.shape
    ('rcwa', 49, (2,))
    """
    opts = {"hole": hole, "height": height, "wavelength": wavelength, "wall_index": wall_index,
            "angles": angles, "pitch": pitch, "method": method, "orders": orders}
    return Wave(_loads(_soller.wave(_argv("wave", [], opts))))


def check(path: str | os.PathLike[str], **options: Any) -> dict[str, Any]:
    """Checks a mesh file (STL, GLB, 3MF, OBJ, PLY) as ``soller check --json`` does:
    watertight, oriented, manifold, genus, volume. The report's ``passed`` says whether
    every check passed. Options: ``expect_genus``, ``expect_volume``, ``volume_tol``,
    ``no_weld``.

    >>> check("out/prototype-6mm/collimator.stl")["passed"]  # doctest: +SKIP
    True
    """
    text, _passed = _soller.check(_argv("check", [os.fspath(path)], {**options, "json": True}))
    return _loads(text)


def schema() -> dict[str, Any]:
    """The JSON Schema of the design format (``soller schema``).

    >>> schema()["title"]
    'soller design'
    """
    return _loads(_soller.schema())

