"""ISO 8608 road profiles by harmonic superposition, and measured profiles.

Displacement PSD Gd(n) = Gd(n0) (n / n0)^-2 with n0 = 0.1 cycle/m (one-sided,
m^3). The random profile is

    r(x) = sum_i A_i cos(2 pi n_i x + phi_i),   A_i = sqrt(2 Gd(n_i) dn),

over the harmonics n_i = i dn of the band [wavenumber_min, wavenumber_max], with
dn = wavenumber_min (the paper's dn = 1/L for a profile of length L = 1/n_min), so
the profile is periodic with period 1/n_min and is defined for every x; phases are
uniform on [0, 2 pi) from ``numpy.random.default_rng(seed)``. It is sampled at a
spacing <= ``sample_spacing`` (an inverse FFT, exact at the samples) and linearly
interpolated between samples. Elevation is positive upward; x is measured along the
road from the left support of the bridge.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .params import Road

__all__ = ["N0", "GridPoints", "RoadProfile", "SampleGrid", "gd_n0", "harmonics",
           "interpolate", "lane_road", "lane_seed", "measured_profile", "paper_amplitude",
           "psd", "random_phases", "random_profile", "random_profiles", "realisation_seed",
           "realisation_seeds", "road_profile", "smooth_profile", "synthesise"]

N0 = 0.1
"""Reference spatial frequency n0 of ISO 8608 [cycle/m]."""

_CLASS_ORDER = "ABCDEFGH"


def gd_n0(road_class: str) -> float:
    """Gd(n0) [m^3] of a class: the geometric mean (16e-6 * 4^i for A, B, ...), or for
    a boundary class "X-Y" the lower limit of Y (32e-6 * 4^i for A-B, B-C, ...),
    which is the paper's 2^(2k-1) 1e-6 with k = 3 for A-B."""
    if road_class == "none":
        return 0.0
    if len(road_class) == 1 and road_class in _CLASS_ORDER:
        return 16e-6 * 4.0 ** _CLASS_ORDER.index(road_class)
    if len(road_class) == 3 and road_class[1] == "-" and road_class[0] in _CLASS_ORDER \
            and _CLASS_ORDER.index(road_class[2]) == _CLASS_ORDER.index(road_class[0]) + 1:
        return 32e-6 * 4.0 ** _CLASS_ORDER.index(road_class[0])
    raise ValueError(f"road class {road_class!r}: unknown")


def psd(n, road_class: str) -> np.ndarray:
    """Displacement PSD Gd(n) [m^3] of a class at spatial frequencies n [cycle/m]."""
    return gd_n0(road_class) * (np.asarray(n, dtype=float) / N0) ** -2


def paper_amplitude(n, dn: float, k: float) -> np.ndarray:
    """The paper's eq. 30 amplitude sqrt(dn) 2^k 1e-3 n0 / n [m]."""
    return math.sqrt(dn) * 2.0**k * 1e-3 * N0 / np.asarray(n, dtype=float)


@dataclass(frozen=True)
class GridPoints:
    """Where points x fall on a sample grid (``SampleGrid.locate``): the interval
    ``index`` i with xs[i] <= x < xs[i+1], its ``width`` xs[i+1] - xs[i] [m] and the
    ``offset`` x - xs[i] [m]; arrays of the shape of x."""

    index: np.ndarray
    width: np.ndarray
    offset: np.ndarray

    def rows(self, start: int, stop: int) -> "GridPoints":
        """The points of rows start .. stop - 1 (the first axis of x)."""
        return GridPoints(self.index[start:stop], self.width[start:stop],
                          self.offset[start:stop])


class SampleGrid:
    """The sample positions of a profile, extended by one point so that every x has
    an interval: the start of the next period (a periodic profile repeats), or a
    point 1 m past the last sample (a measured profile is constant beyond its ends).
    Samples on this grid come from ``extend``."""

    def __init__(self, x, period: float | None):
        x = np.asarray(x, dtype=float)
        self.period = period
        end = x[0] + period if period is not None else x[-1] + 1.0
        self.x = np.append(x, end)

    def wrap(self, x) -> np.ndarray:
        """The points x [m] (any shape) brought into one period of a periodic
        profile, [xs[0], xs[0] + period] (the end only where the modulo of a tiny
        negative rounds to the period; that point carries the first sample), or x
        itself for a measured profile."""
        x = np.asarray(x, dtype=float)
        if self.period is None:
            return x
        x0 = self.x[0]
        return np.mod(x, self.period) if x0 == 0.0 else x0 + np.mod(x - x0, self.period)

    def locate(self, x) -> GridPoints:
        """The intervals of the points x [m] (any shape). A periodic profile takes x
        modulo its period from its first sample; a measured one clamps x to its
        samples (the offset is 0 outside)."""
        xs = self.x
        x = self.wrap(x)
        if self.period is not None:
            x = np.where(x >= xs[-1], xs[0], x)    # mod of a tiny negative rounds to period
        else:
            x = np.minimum(np.maximum(x, xs[0]), xs[-2])
        i = np.searchsorted(xs, x, side="right") - 1
        i = np.minimum(np.maximum(i, 0), xs.size - 2)
        return GridPoints(i, xs[i + 1] - xs[i], x - xs[i])

    def extend(self, samples) -> np.ndarray:
        """Samples (n, ...) on this grid: (n + 1, ...), the added row the value at the
        added point (the first sample, or the last)."""
        samples = np.asarray(samples, dtype=float)
        last = samples[:1] if self.period is not None else samples[-1:]
        return np.concatenate([samples, last])


def interpolate(samples: np.ndarray, points: GridPoints) -> tuple[np.ndarray, np.ndarray]:
    """(value, slope) of the piecewise linear interpolation at located points.

    ``samples`` (n + 1,) or (n + 1, R) from ``SampleGrid.extend`` (R profiles on one
    grid); results of shape x.shape or x.shape + (R,). value = lo + s (x - x_i) with
    s = (hi - lo) / (x_{i+1} - x_i), the operations of ``np.interp``, so the values
    equal it bit for bit (constant beyond the ends of a measured profile). The slope
    is that of the interval right of x clamped into the profile: the first
    interval's before a measured profile, 0 from its last sample on.
    """
    extra = (1,) * (np.ndim(samples) - 1)
    lo = np.take(samples, points.index, axis=0)
    slope = np.take(samples, points.index + 1, axis=0)
    slope -= lo
    slope /= points.width.reshape(points.width.shape + extra)
    value = slope * points.offset.reshape(points.offset.shape + extra)
    value += lo
    return value, slope


@dataclass(frozen=True)
class RoadProfile:
    """A road elevation r(x) [m, up positive] sampled on a grid.

    ``period`` is the profile's period [m] (None for a measured profile, which is
    defined on [x[0], x[-1]] and constant beyond).
    """

    x: np.ndarray
    elevation_samples: np.ndarray
    period: float | None = None

    @cached_property
    def grid(self) -> SampleGrid:
        """The sample grid, prepared once for ``locate``."""
        return SampleGrid(self.x, self.period)

    @cached_property
    def _extended_samples(self) -> np.ndarray:
        return self.grid.extend(self.elevation_samples)

    def elevation(self, x) -> np.ndarray:
        """r(x) [m], linear between samples: ``np.interp`` on the extended grid of
        the wrapped points, the values of ``interpolate`` bit for bit (which is
        ``np.interp``'s arithmetic for many profiles at once, with the slope)."""
        grid = self.grid
        return np.interp(grid.wrap(x), grid.x, self._extended_samples)

    def slope(self, x) -> np.ndarray:
        """dr/dx [-], piecewise constant between samples (``interpolate``)."""
        return interpolate(self._extended_samples, self.grid.locate(x))[1]

    def covers(self, x_min: float, x_max: float) -> bool:
        """Whether the profile is defined on [x_min, x_max] [m] without clamping."""
        return self.period is not None or (self.x[0] <= x_min and self.x[-1] >= x_max)


def smooth_profile() -> RoadProfile:
    """r(x) = 0 everywhere (periodic)."""
    # two samples inside one period: x = 1 would repeat x = 0 (a zero-length interval)
    return RoadProfile(x=np.array([0.0, 0.5]), elevation_samples=np.zeros(2), period=1.0)


def harmonics(road: Road) -> np.ndarray:
    """Spatial frequencies n_i = i dn [cycle/m] of the band, dn = wavenumber_min."""
    dn = road.wavenumber_min
    i = np.arange(1, int(math.floor(road.wavenumber_max / dn * (1 + 1e-12))) + 1)
    return i * dn


def random_phases(road: Road, rng: np.random.Generator) -> np.ndarray:
    """Phases phi_i [rad] of the harmonics, uniform on [0, 2 pi), from ``rng``."""
    return rng.uniform(0.0, 2.0 * np.pi, size=harmonics(road).size)


def synthesise(road: Road, phases: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(x, samples, period) of the ISO 8608 profiles of ``road.road_class`` with the
    given phases, (R, n_harmonics) -> samples (R, n_x) on x (n_x,) [m], one period.

    One inverse real FFT over the R rows: X_k = N/2 A_k e^{i phi_k} at k = n_k / dn
    gives irfft(X)[j] = sum_k A_k cos(2 pi n_k x_j + phi_k) exactly at the samples.
    """
    dn = road.wavenumber_min
    n = harmonics(road)
    amplitudes = np.sqrt(2.0 * psd(n, road.road_class) * dn)
    period = 1.0 / dn
    samples = 2 * int(math.ceil(period / road.sample_spacing / 2))
    spectrum = np.zeros((phases.shape[0], samples // 2 + 1), dtype=complex)
    index = np.rint(n / dn).astype(int)
    # irfft(X)[j] = (1/N) sum_k X_k e^{2 pi i k j / N} (+ conj): X_k = N/2 A e^{i phi}
    spectrum[:, index] = 0.5 * samples * amplitudes * np.exp(1j * phases)
    values = np.fft.irfft(spectrum, n=samples, axis=-1)
    x = np.arange(samples) * (period / samples)
    return x, values, period


def random_profile(road: Road, rng: np.random.Generator | None = None) -> RoadProfile:
    """ISO 8608 profile of ``road.road_class`` (phases from ``rng`` or the seed)."""
    if road.road_class == "none":
        return smooth_profile()
    rng = np.random.default_rng(road.seed) if rng is None else rng
    x, values, period = synthesise(road, random_phases(road, rng)[None])
    return RoadProfile(x=x, elevation_samples=values[0], period=period)


def random_profiles(road: Road, seeds) -> list[RoadProfile]:
    """``random_profile`` of ``road`` for each seed (the same arrays, bit for bit),
    synthesised together; the profiles share one x array."""
    seeds = [int(s) for s in seeds]
    if road.road_class == "none" or not seeds:
        return [smooth_profile() for _ in seeds]
    phases = np.stack([random_phases(road, np.random.default_rng(s)) for s in seeds])
    x, values, period = synthesise(road, phases)
    return [RoadProfile(x=x, elevation_samples=v, period=period) for v in values]


def measured_profile(path: str) -> RoadProfile:
    """A measured profile from a CSV file with columns x [m] and elevation [m]
    (one header line allowed, ``#`` comments and blank lines ignored); x must be
    finite, strictly increasing. Any other content raises ValueError naming the
    file and the offending line."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise FileNotFoundError(f"road profile {path!r}: not found") from None
    except IsADirectoryError:
        raise ValueError(f"road profile {path!r}: is a directory") from None
    except OSError as exc:
        raise ValueError(f"road profile {path!r}: cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"road profile {path!r}: not UTF-8 text") from None
    rows, first = [], True
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if first:                                      # one header line
                first = False
                continue
            raise ValueError(f"road profile {path!r}: line {number}: not a number "
                             f"in {line[:40]!r}") from None
        first = False
        if len(values) != 2:
            raise ValueError(f"road profile {path!r}: line {number}: expected two columns "
                             f"x [m], elevation [m], found {len(values)}")
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"road profile {path!r}: line {number}: non-finite value "
                             f"in {line[:40]!r}")
        rows.append((number, values[0], values[1]))
    if len(rows) < 2:
        raise ValueError(f"road profile {path!r}: needs at least two data rows of "
                         f"x [m], elevation [m], found {len(rows)}")
    lines = np.array([r[0] for r in rows])
    x = np.array([r[1] for r in rows])
    r = np.array([r[2] for r in rows])
    bad = np.flatnonzero(np.diff(x) <= 0)
    if bad.size:
        i = bad[0] + 1
        raise ValueError(f"road profile {path!r}: x must be strictly increasing "
                         f"(line {lines[i]}: x = {float(x[i])!r} after {float(x[i - 1])!r})")
    return RoadProfile(x=x, elevation_samples=r, period=None)


def road_profile(road: Road) -> RoadProfile:
    """The profile a ``Road`` describes: measured if ``road.profile``, else random."""
    if road.profile is not None:
        return measured_profile(road.profile)
    return random_profile(road)


def realisation_seed(base_seed: int, i: int) -> int:
    """The road seed of roughness realisation ``i`` of a Monte Carlo run with base
    seed ``base_seed``: ``int(numpy.random.SeedSequence([base_seed, i])
    .generate_state(1)[0])``, a function of (base_seed, i) only, so a realisation's
    road is the same however the runs are split or ordered."""
    return int(np.random.SeedSequence([int(base_seed), int(i)]).generate_state(1)[0])


def realisation_seeds(base_seed: int, n: int) -> tuple:
    """``realisation_seed(base_seed, i)`` for i = 0 .. n - 1."""
    return tuple(realisation_seed(base_seed, i) for i in range(n))


def lane_seed(seed: int, lane: int) -> int:
    """The road seed of traffic lane ``lane`` of a road seeded ``seed``: ``seed`` for
    lane 0, else ``int(numpy.random.SeedSequence([seed, lane]).generate_state(1)[0])
    >> 1`` (a function of (seed, lane) only; 31 bits, so that it fits the Integer
    seed parameter of a RoadProfile FMU, FMI's signed 32-bit type). Raises
    ValueError for a bad lane."""
    if isinstance(lane, bool) or not isinstance(lane, (int, np.integer)) or lane < 0:
        raise ValueError(f"lane = {lane!r}: must be a non-negative integer")
    if lane == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(lane)]).generate_state(1)[0]) >> 1


def lane_road(road: Road, lane: int) -> Road:
    """The road of traffic lane ``lane`` (a non-negative integer): lane 0 is ``road``
    itself; lane k > 0 is the same Road with the seed ``lane_seed(road.seed, k)``, an
    independent realisation of the same class, so every path that draws the lane's
    profile from a Road (monolithic, batched, FMU RoadProfile, master) draws the
    same one. A measured profile (``road.profile``) ignores the seed: all lanes
    share it. Raises ValueError for a bad lane."""
    seed = lane_seed(road.seed, lane)
    return road if lane == 0 else replace(road, seed=seed)
