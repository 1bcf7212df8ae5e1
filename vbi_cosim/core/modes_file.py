"""Modes from the engineer's own FE model: the modes-file format and its reader.

A modes file is a CSV with ``#`` comment lines, a header and one row per item::

    # Two-span girder 2 x 20 m, from SAP2000 (lane line of girder G2)
    kind,name,x_m,mode_1,mode_2
    frequency_hz,,,3.2052,5.0077
    damping_ratio,,,0.02,0.02
    modal_mass_kg,,,1.0,1.0
    shape,,0.0,0.0,0.0
    shape,,10.0,0.0079,0.0085
    shape,,20.0,0.0,0.0
    shape,,30.0,-0.0079,0.0085
    shape,,40.0,0.0,0.0
    slope,,0.0,0.00124,0.00135
    ...
    moment,pier_1,20.0,-1.02e5,-3.1e4

- ``frequency_hz``: the natural frequencies [Hz], strictly increasing.
- ``damping_ratio``: the modal damping ratios [-], each in [0, 1).
- ``modal_mass_kg`` (optional): the modal mass phi_n^T M phi_n of each shape as
  given; without it the shapes must be mass-normalised [1/sqrt(kg)]. Given, every
  shape, slope and moment of mode n is divided by sqrt(modal mass).
- ``shape``: phi_n at x [m] along the lane, x strictly increasing from 0 (left end)
  to the deck length (right end); put a sample at every support.
- ``slope`` (optional): d phi_n / dx [1/(m sqrt(kg))] at the same x as the shapes,
  in the same order (FE programs give them as the nodal rotations).
- ``moment`` (optional): the bending moment of mode n [N m / sqrt(kg)], sagging
  positive, at the named output point x (FE programs recover moments better than a
  second derivative of sampled shapes).

Interpolation. Between samples each mode is the cubic Hermite interpolant of its
values and slopes (``beam.hermite``, the shape functions of the beam elements): C1,
so the contact-damping term (which needs phi') is continuous. Without slope rows
the slopes are those of the cubic spline through the values (C2, no wiggles of a
higher polynomial) with the end conditions of the supports: phi'' = 0 at a pinned
end (no moment), phi' = 0 at a fixed end; its Hermite form is the spline exactly.
Our beam written with its nodal slopes is reproduced exactly (the round-trip test).

Checks (each a ValueError naming the file, the line and the problem): the header;
a row of the wrong length, a field that is not a number, NaN or infinity; x not
increasing or not spanning 0 .. deck length; a frequency not increasing or not
positive; a damping ratio outside [0, 1); slopes at other x than the shapes; and,
when the bridge gives ``mass_per_length``, a mode whose integral of m phi^2 along
the deck differs from 1 by more than ``NORMALISATION_TOLERANCE`` (not
mass-normalised and no modal mass given).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.interpolate

from . import beam
from .params import Bridge

__all__ = ["NORMALISATION_TOLERANCE", "ModesData", "read_modes", "write_modes"]

NORMALISATION_TOLERANCE = 0.01
"""Largest |integral of m phi^2 dx - 1| of a mass-normalised mode [-]."""

_KINDS = ("frequency_hz", "damping_ratio", "modal_mass_kg", "shape", "slope", "moment")


@dataclass(frozen=True)
class ModesData:
    """The content of a modes file, mass-normalised, SI units."""

    x: np.ndarray
    """(n_x,) sample positions [m]."""
    omega: np.ndarray
    """(N,) angular frequencies [rad/s]."""
    damping_ratio: np.ndarray
    """(N,) modal damping ratios [-]."""
    shapes: np.ndarray
    """(n_x, N) mass-normalised shapes [1/sqrt(kg)]."""
    slopes: np.ndarray
    """(n_x, N) their slopes [1/(m sqrt(kg))] (given or from the spline)."""
    moments: dict = field(default_factory=dict)
    """name -> (x [m], (N,) modal bending moments [N m/sqrt(kg)])."""


def _fail(path, line: int, problem: str):
    raise ValueError(f"Bridge.modes_file = {path!r}, line {line}: {problem}")


def _numbers(path, line: int, fields, what: str) -> np.ndarray:
    out = []
    for k, text in enumerate(fields):
        try:
            value = float(text)
        except ValueError:
            _fail(path, line, f"{what}: {text!r} (column {k + 1}) is not a number")
        if not math.isfinite(value):
            _fail(path, line, f"{what}: {text!r} (column {k + 1}) is not finite")
        out.append(value)
    return np.array(out)


def _parse(path):
    """(header line, n_modes, {kind: [(line, name, x, values)]})."""
    rows = {k: [] for k in _KINDS}
    n_modes, header_line = None, None
    try:
        handle = open(path, newline="", encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"Bridge.modes_file = {path!r}: cannot be read ({exc})") from None
    with handle:
        for number, fields in enumerate(csv.reader(handle), start=1):
            if not fields or not "".join(fields).strip() or fields[0].lstrip().startswith("#"):
                continue
            fields = [f.strip() for f in fields]
            if n_modes is None:
                if fields[:3] != ["kind", "name", "x_m"] or len(fields) < 4:
                    _fail(path, number, "expected the header kind,name,x_m,mode_1,...")
                n_modes, header_line = len(fields) - 3, number
                continue
            kind = fields[0]
            if kind not in _KINDS:
                _fail(path, number, f"unknown kind {kind!r}; allowed: {', '.join(_KINDS)}")
            if len(fields) != n_modes + 3:
                _fail(path, number, f"{len(fields)} fields, the header has {n_modes + 3}")
            values = _numbers(path, number, fields[3:], kind)
            x = None
            if kind in ("shape", "slope", "moment"):
                x = float(_numbers(path, number, fields[2:3], f"{kind} x_m")[0])
            if kind == "moment" and not fields[1]:
                _fail(path, number, "a moment row needs the name of its output point")
            rows[kind].append((number, fields[1], x, values))
    if n_modes is None:
        raise ValueError(f"Bridge.modes_file = {path!r}: no header kind,name,x_m,mode_1,...")
    return header_line, n_modes, rows


def _single(path, rows, kind, header_line, required=True):
    if len(rows[kind]) > 1:
        _fail(path, rows[kind][1][0], f"a second {kind} row")
    if not rows[kind]:
        if required:
            _fail(path, header_line, f"no {kind} row")
        return None, None
    return rows[kind][0][0], rows[kind][0][3]


def _spline_slopes(x, shapes, end_supports):
    """Slopes at x of the cubic spline through the shapes with phi'' = 0 at a pinned
    end and phi' = 0 at a fixed end."""
    zero = np.zeros(shapes.shape[1])
    bc = tuple((1, zero) if e == "fixed" else (2, zero) for e in end_supports)
    return scipy.interpolate.CubicSpline(x, shapes, axis=0, bc_type=bc)(x, 1)


def _mass_integrals(bridge: Bridge, x, shapes, slopes) -> np.ndarray:
    """(N,) integral of m phi^2 dx of the Hermite interpolant (Gauss, 4 points an
    interval and more where the section changes: exact for piecewise-constant m)."""
    g, w = np.polynomial.legendre.leggauss(4)
    ends = [v for seg in bridge.segments for v in (seg.start, seg.end)]
    breaks = np.union1d(x, np.array(list(bridge.supports) + ends))
    a, b = breaks[:-1], breaks[1:]
    xs = (0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * g).ravel()
    ws = (0.5 * (b - a)[:, None] * w).ravel()
    nodal = np.empty((2 * x.size, shapes.shape[1]))
    nodal[0::2], nodal[1::2] = shapes, slopes
    phi = beam.hermite_interpolate(nodal, xs, bridge.span, x.size - 1, x)
    m = beam.section_at(bridge, xs)[1]
    return (ws * m) @ phi**2


def read_modes(path, bridge: Bridge) -> ModesData:
    """Read and check a modes file for ``bridge`` (its deck length, end supports,
    mode count and, if given, mass per length for the normalisation check)."""
    header_line, n_modes, rows = _parse(path)
    f_line, freq = _single(path, rows, "frequency_hz", header_line)
    z_line, zeta = _single(path, rows, "damping_ratio", header_line)
    m_line, modal_mass = _single(path, rows, "modal_mass_kg", header_line, required=False)
    if freq[0] <= 0.0:
        _fail(path, f_line, f"frequency of mode 1 = {freq[0]:g} Hz: must be > 0")
    bad = np.flatnonzero(np.diff(freq) <= 0.0)
    if bad.size:
        k = bad[0]
        _fail(path, f_line, f"frequency of mode {k + 2} = {freq[k + 1]:g} Hz is not above "
                            f"that of mode {k + 1} = {freq[k]:g} Hz (give modes in "
                            "increasing frequency)")
    bad = np.flatnonzero((zeta < 0.0) | (zeta >= 1.0))
    if bad.size:
        _fail(path, z_line, f"damping ratio of mode {bad[0] + 1} = {zeta[bad[0]]:g}: "
                            "must be in [0, 1)")
    if modal_mass is not None and np.any(modal_mass <= 0.0):
        k = int(np.flatnonzero(modal_mass <= 0.0)[0])
        _fail(path, m_line, f"modal mass of mode {k + 1} = {modal_mass[k]:g}: must be > 0")
    if bridge.modes > n_modes:
        _fail(path, header_line, f"{n_modes} modes, Bridge.modes = {bridge.modes} asks "
                                 "for more")
    shape_rows = rows["shape"]
    if len(shape_rows) < 2:
        _fail(path, header_line, "needs at least two shape rows")
    x = np.array([r[2] for r in shape_rows])
    for (line, *_), x0, x1 in zip(shape_rows[1:], x[:-1], x[1:]):
        if x1 <= x0:
            _fail(path, line, f"x = {x1:g} m is not above the previous x = {x0:g} m")
    tol = 1e-6 * bridge.span
    if abs(x[0]) > tol or abs(x[-1] - bridge.span) > tol:
        _fail(path, shape_rows[0][0] if abs(x[0]) > tol else shape_rows[-1][0],
              f"the shapes span x = {x[0]:g} .. {x[-1]:g} m, the deck 0 .. "
              f"{bridge.span:g} m (Bridge.span)")
    x[0], x[-1] = 0.0, bridge.span
    shapes = np.array([r[3] for r in shape_rows])
    if rows["slope"]:
        slope_rows = rows["slope"]
        if len(slope_rows) != len(shape_rows):
            _fail(path, slope_rows[0][0], f"{len(slope_rows)} slope rows, "
                                          f"{len(shape_rows)} shape rows")
        for (line, _, xs, _), x0 in zip(slope_rows, x):
            if abs(xs - x0) > tol:
                _fail(path, line, f"slope at x = {xs:g} m, the shape row of the same "
                                  f"place is at x = {x0:g} m")
        slopes = np.array([r[3] for r in slope_rows])
    else:
        slopes = _spline_slopes(x, shapes, bridge.end_supports)
    moments = {r[1]: (r[2], r[3]) for r in rows["moment"]}
    if modal_mass is not None:
        scale = 1.0 / np.sqrt(modal_mass)
        shapes, slopes = shapes * scale, slopes * scale
        moments = {k: (xm, v * scale) for k, (xm, v) in moments.items()}
    elif bridge.mass_per_length is not None:
        integral = _mass_integrals(bridge, x, shapes, slopes)
        bad = np.flatnonzero(np.abs(integral - 1.0) > NORMALISATION_TOLERANCE)
        if bad.size:
            k = int(bad[0])
            _fail(path, f_line, f"mode {k + 1} is not mass-normalised: the integral of "
                                f"m phi^2 dx = {integral[k]:.6g}, expected 1 within "
                                f"{NORMALISATION_TOLERANCE:g}; normalise it or give a "
                                "modal_mass_kg row")
    return ModesData(x=x, omega=2.0 * np.pi * freq, damping_ratio=zeta, shapes=shapes,
                     slopes=slopes, moments=moments)


def write_modes(path, x, frequencies_hz, damping_ratio, shapes, slopes=None,
                moments=None, comment: str = "") -> None:
    """Write a modes file (mass-normalised shapes): x (n_x,) [m], frequencies (N,)
    [Hz], damping ratios (N,) or one number, shapes and slopes (n_x, N), moments
    {name: (x, (N,))}."""
    freq = np.asarray(frequencies_hz, dtype=float)
    n = freq.size
    zeta = np.broadcast_to(np.asarray(damping_ratio, dtype=float), (n,))
    with open(path, "w", newline="", encoding="utf-8") as handle:
        for text in comment.splitlines():
            handle.write(f"# {text}\n")
        w = csv.writer(handle, lineterminator="\n")
        w.writerow(["kind", "name", "x_m"] + [f"mode_{k + 1}" for k in range(n)])
        w.writerow(["frequency_hz", "", ""] + [repr(float(v)) for v in freq])
        w.writerow(["damping_ratio", "", ""] + [repr(float(v)) for v in zeta])
        for kind, table in (("shape", shapes), ("slope", slopes)):
            if table is None:
                continue
            for xi, row in zip(x, np.asarray(table)):
                w.writerow([kind, "", repr(float(xi))] + [repr(float(v)) for v in row])
        for name, (xm, values) in (moments or {}).items():
            w.writerow(["moment", name, repr(float(xm))] + [repr(float(v)) for v in values])
