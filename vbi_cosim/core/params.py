"""Model parameters as frozen dataclasses, SI units throughout.

Every field is validated on construction; a bad value raises ``ValueError`` with a
message that names the field, its value and the allowed range. Variants are made
with ``dataclasses.replace``, which validates again.

Sign convention (``docs/physics.md``, section 2): vertical displacements positive
upward, pitch positive nose-up, contact forces positive when they push the deck
down.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Union

__all__ = ["CONTACTS", "DIRECTIONS", "EI_RANGE", "GRAVITY", "KMH", "LENGTH_RANGE", "MASS_RANGE",
           "MAX_DENSE_WORK",
           "MAX_ELEMENTS", "MAX_PROFILE_SAMPLES", "MAX_SPEED", "MAX_STEPS",
           "MAX_STEP_MODES", "METHODS", "ROAD_CLASSES", "STATIC_LOADS",
           "STIFFNESS_RANGE", "SUPPORTS", "VEHICLE_MODELS", "Axle", "Body", "Bridge",
           "Girder", "Girders", "HalfCar", "Lane", "PlanarVehicle", "Road", "Run", "Scenario", "Segment",
           "SprungMass", "TrafficVehicle", "Vehicle", "field_names",
           "travel_distance"]

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2] used for the static axle loads."""

KMH = 1.0 / 3.6
"""One km/h in m/s: the CLI and reports speak km/h, the code m/s."""

# Limits that keep a run finite in time, memory and floating point. They are far
# outside any road bridge or vehicle (Teesta: 50 m, EI 7e10 N m^2, 6.8 t/m, 4700
# steps), so they only stop input that is a typo or a unit error.
MAX_STEPS = 1_000_000
"""Most time steps a crossing may take (a few minutes of the monolithic solver)."""
MAX_STEP_MODES = 20_000_000
"""Most (time steps x modes) of a crossing: the mode shapes under the wheels are
stored for every step (16 bytes x wheels per entry)."""
MAX_DENSE_WORK = 1e11
"""Most (time steps x (modes + vehicle DOFs)^3): the coupled Newmark step solves a dense system
of the vehicle DOFs and the modes (about a minute of a laptop's arithmetic)."""
MAX_ELEMENTS = 1000
"""Most beam elements (the FE matrices are dense)."""
MAX_PROFILE_SAMPLES = 2**24
"""Most samples of one period of a random road profile, 1/(wavenumber_min
sample_spacing)."""
LENGTH_RANGE = (1e-3, 1e4)
"""Allowed lengths [m]: spans, axle distances, approach."""
MASS_RANGE = (1e-3, 1e8)
"""Allowed masses [kg], and masses per length [kg/m]."""
STIFFNESS_RANGE = (1e-3, 1e13)
"""Allowed spring stiffnesses [N/m] (upper bound also for dampings [N s/m])."""
EI_RANGE = (1.0, 1e16)
"""Allowed flexural rigidity [N m^2]."""
MAX_SPEED = 300.0
"""Highest vehicle speed [m/s] (1080 km/h)."""


def _check(cls_name: str, name: str, value, *, low=None, high=None,
           low_open=True, high_open=True, integer=False) -> None:
    """Raise ValueError naming ``cls_name.name`` if ``value`` is outside the range."""
    qualified = f"{cls_name}.{name}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{qualified} = {value!r}: expected a number")
    if integer and (not float(value).is_integer()):
        raise ValueError(f"{qualified} = {value!r}: expected a whole number")
    if not math.isfinite(value):
        raise ValueError(f"{qualified} = {value!r}: expected a finite number")
    lo_txt = "" if low is None else (f"{'>' if low_open else '>='} {low:g}")
    hi_txt = "" if high is None else (f"{'<' if high_open else '<='} {high:g}")
    allowed = " and ".join(t for t in (lo_txt, hi_txt) if t)
    if low is not None and (value <= low if low_open else value < low):
        raise ValueError(f"{qualified} = {value!r}: must be {allowed}")
    if high is not None and (value >= high if high_open else value > high):
        raise ValueError(f"{qualified} = {value!r}: must be {allowed}")


def _positive(obj, *names: str) -> None:
    for name in names:
        _check(type(obj).__name__, name, getattr(obj, name), low=0.0)


def _non_negative(obj, *names: str, high=None) -> None:
    for name in names:
        _check(type(obj).__name__, name, getattr(obj, name), low=0.0, low_open=False,
               high=high, high_open=False)


def _within(obj, bounds, *names: str) -> None:
    """Each field in the closed range ``bounds`` = (low, high)."""
    for name in names:
        _check(type(obj).__name__, name, getattr(obj, name), low=bounds[0],
               high=bounds[1], low_open=False, high_open=False)


SUPPORTS = ("pinned", "fixed")
"""End support conditions of a beam bridge: ``pinned`` fixes the deflection, ``fixed``
the deflection and the rotation. Interior supports always fix the deflection only."""


@dataclass(frozen=True)
class Segment:
    """A stretch of the girder with its own section (e.g. a haunch over a pier)."""

    start: float
    """Start x0 of the stretch [m] from the left end (``from`` in a config)."""
    end: float
    """End x1 > x0 of the stretch [m] (``to`` in a config)."""
    flexural_rigidity: float
    """EI on [x0, x1] [N m^2]."""
    mass_per_length: float
    """m on [x0, x1] [kg/m]."""

    def __post_init__(self):
        _positive(self, "flexural_rigidity", "mass_per_length")
        _within(self, EI_RANGE, "flexural_rigidity")
        _within(self, MASS_RANGE, "mass_per_length")
        _non_negative(self, "start", high=LENGTH_RANGE[1])
        _positive(self, "end")
        if self.end <= self.start:
            raise ValueError(f"Segment.end = {self.end!r}: must be > start = {self.start!r}")

    @classmethod
    def from_mapping(cls, value) -> "Segment":
        """A Segment from a mapping with keys ``from``, ``to``, ``flexural_rigidity``,
        ``mass_per_length`` (or ``start``/``end``); unknown keys are an error."""
        if not isinstance(value, Mapping):
            raise ValueError(f"Bridge.segments: {value!r} is not a table "
                             "{from, to, flexural_rigidity, mass_per_length}")
        allowed = {"from": "start", "to": "end", "start": "start", "end": "end",
                   "flexural_rigidity": "flexural_rigidity",
                   "mass_per_length": "mass_per_length"}
        unknown = sorted(set(value) - set(allowed))
        if unknown:
            raise ValueError(f"Bridge.segments: unknown key(s) {', '.join(unknown)}; "
                             "allowed: from, to, flexural_rigidity, mass_per_length")
        kwargs = {allowed[k]: v for k, v in value.items()}
        missing = [k for k in ("start", "end", "flexural_rigidity", "mass_per_length")
                   if k not in kwargs]
        if missing:
            raise ValueError(f"Bridge.segments: {dict(value)!r} lacks "
                             f"{', '.join({'start': 'from', 'end': 'to'}.get(k, k) for k in missing)}")
        return cls(**kwargs)


@dataclass(frozen=True)
class Girders:
    """The cross-section of a girder-and-slab deck (``Girder.girders``; the grillage
    of ``vbi_cosim.core.grillage``): ``count`` equal girders at ``spacing`` under a
    slab. Girder g (1 .. count) lies on y_g = (g - (count + 1)/2) spacing from the
    deck axis, girder 1 at the smallest y."""

    count: int
    """Number of girders n >= 2."""
    spacing: float
    """Distance between adjacent girders [m]."""
    flexural_rigidity: float
    """EI of one girder, composite with its share of the slab [N m^2]."""
    mass_per_length: float
    """Mass per length of one girder with its share of the slab [kg/m]."""
    torsional_rigidity: float = 0.0
    """St-Venant GJ of one girder [N m^2] (0: none)."""
    torsional_inertia: float = 0.0
    """Mass moment of inertia per length about the girder axis [kg m] (0: none)."""
    slab_flexural_rigidity: float = 0.0
    """Transverse bending stiffness of the slab per unit length of deck [N m^2/m]
    (E t^3 / 12 of a slab t thick; 0: no transverse members)."""
    slab_torsional_rigidity: float = 0.0
    """Torsional stiffness of the slab strips per unit length of deck [N m^2/m]
    (G t^3 / 6 in the grillage analogy; 0: none)."""
    transverse_every: int = 1
    """A transverse strip on every k-th node line (and on the support lines)."""
    twist_fixed_at_supports: bool = False
    """True: each bearing also holds its girder's rotation about x (twin bearings or
    an end diaphragm); needed when no strips tie the girders."""
    citation: str = ""
    """Where the values come from, and which are assumed."""

    def __post_init__(self):
        if isinstance(self.count, bool) or not isinstance(self.count, int) \
                or not 2 <= self.count <= 100:
            raise ValueError(f"Girders.count = {self.count!r}: expected a whole number "
                             "from 2 to 100")
        _within(self, LENGTH_RANGE, "spacing")
        _within(self, EI_RANGE, "flexural_rigidity")
        _within(self, MASS_RANGE, "mass_per_length")
        _non_negative(self, "torsional_rigidity", high=EI_RANGE[1])
        _non_negative(self, "torsional_inertia", high=MASS_RANGE[1])
        _non_negative(self, "slab_flexural_rigidity", "slab_torsional_rigidity", high=1e20)
        _check("Girders", "transverse_every", self.transverse_every, low=1, low_open=False,
               high=MAX_ELEMENTS, high_open=False, integer=True)
        object.__setattr__(self, "transverse_every", int(self.transverse_every))
        if not isinstance(self.twist_fixed_at_supports, bool):
            raise ValueError(f"Girders.twist_fixed_at_supports = "
                             f"{self.twist_fixed_at_supports!r}: expected true or false")
        if not isinstance(self.citation, str):
            raise ValueError(f"Girders.citation = {self.citation!r}: expected a text")

    @property
    def lines(self) -> tuple:
        """y of each girder line [m], girder 1 first."""
        return tuple((g - 0.5 * (self.count - 1)) * self.spacing for g in range(self.count))

    @classmethod
    def from_mapping(cls, value) -> "Girders":
        """Girders from a mapping of its field names; unknown keys are an error."""
        if isinstance(value, Girders):
            return value
        if not isinstance(value, Mapping):
            raise ValueError(f"Bridge.girders = {value!r}: expected a table "
                             "{count, spacing, flexural_rigidity, mass_per_length, ...}")
        allowed = field_names(cls)
        unknown = sorted(set(value) - set(allowed))
        if unknown:
            raise ValueError(f"Bridge.girders: unknown key(s) {', '.join(unknown)}; "
                             f"allowed: {', '.join(allowed)}")
        missing = [k for k in ("count", "spacing", "flexural_rigidity", "mass_per_length")
                   if k not in value]
        if missing:
            raise ValueError(f"Bridge.girders: lacks {', '.join(missing)}")
        return cls(**value)


@dataclass(frozen=True)
class Lane:
    """A lane line of a deck: where the wheels of its vehicles run across it."""

    y: float
    """Transverse position [m] from the deck axis (within the outer girders)."""

    def __post_init__(self):
        _check("Lane", "y", self.y, low=-LENGTH_RANGE[1], high=LENGTH_RANGE[1])

    @classmethod
    def from_mapping(cls, value) -> "Lane":
        if isinstance(value, Lane):
            return value
        if not isinstance(value, Mapping) or set(value) != {"y"}:
            raise ValueError(f"Bridge.lanes: {value!r} is not a table {{y = <m from the "
                             "deck axis>}}")
        return cls(y=value["y"])


def _check_deck(bridge, ends) -> None:
    """Convert and check ``girders`` and ``lanes`` of a Girder (in place)."""
    if bridge.girders is not None:
        object.__setattr__(bridge, "girders", Girders.from_mapping(bridge.girders))
        if bridge.modes_file is not None:
            raise ValueError("Bridge.girders: give girders (a built-in grillage) or "
                             "modes_file, not both")
        if bridge.segments or tuple(ends) != ("pinned", "pinned"):
            raise ValueError("Bridge.girders: the grillage has pinned bearings and one "
                             "section; segments and fixed end_supports are not available")
        if bridge.flexural_rigidity is not None or bridge.mass_per_length is not None:
            raise ValueError("Bridge.girders: the section is the girders'; leave "
                             "flexural_rigidity and mass_per_length out")
        if len(bridge.span_lengths) == 1 and bridge.elements % 2:
            raise ValueError(f"Bridge.elements = {bridge.elements}: a deck of one span "
                             "needs an even number (a node at midspan)")
        if bridge.elements < 2 * len(bridge.span_lengths):
            raise ValueError(f"Bridge.elements = {bridge.elements}: a deck needs at least "
                             f"two elements a span ({2 * len(bridge.span_lengths)})")
    if not isinstance(bridge.lanes, (tuple, list)):
        raise ValueError(f"Bridge.lanes = {bridge.lanes!r}: expected a list of {{y = ...}}")
    lanes = tuple(Lane.from_mapping(v) for v in bridge.lanes)
    object.__setattr__(bridge, "lanes", lanes)
    if lanes and bridge.girders is None:
        raise ValueError("Bridge.lanes: lanes across the deck need a deck model "
                         "(Bridge.girders); a line bridge has one line")
    if bridge.girders is not None:
        lines = bridge.girders.lines
        for k, lane in enumerate(lanes):
            if not lines[0] - 1e-9 <= lane.y <= lines[-1] + 1e-9:
                raise ValueError(f"Bridge.lanes[{k}].y = {lane.y!r}: outside the outer "
                                 f"girders, y = {lines[0]:g} .. {lines[-1]:g} m")


def _per_span(name: str, value, n_spans: int, bounds) -> tuple:
    """One number, or one per span, as a tuple of n_spans floats (validated)."""
    values = tuple(value) if isinstance(value, (tuple, list)) else (value,) * n_spans
    if len(values) != n_spans:
        raise ValueError(f"Bridge.{name} = {value!r}: give one number or one per span "
                         f"({n_spans} spans)")
    for v in values:
        _check("Bridge", name, v, low=bounds[0], high=bounds[1], low_open=False,
               high_open=False)
    return tuple(float(v) for v in values)


@dataclass(frozen=True)
class Bridge:
    """Simply supported Euler-Bernoulli beam of constant section, reduced to
    ``modes`` modal equations. ``Girder`` (a Bridge) adds continuous spans, sections
    per span or segment, fixed ends and imported modes; every method below serves
    both."""

    span: float
    """Span length L [m] (of a ``Girder``: the deck length, the sum of its spans)."""
    flexural_rigidity: float
    """Flexural rigidity EI [N m^2]."""
    mass_per_length: float
    """Mass per unit length m [kg/m]."""
    damping_ratio: float = 0.05
    """Modal damping ratio zeta, the same for every mode [-], in [0, 1)."""
    elements: int = 40
    """Number of two-node Hermite beam elements [-]."""
    modes: int = 10
    """Number of modes kept in the modal reduction [-]."""
    condense_rotations: bool = False
    """Take the modes from the statically condensed (translational) eigenproblem of
    the paper's eqs. 15-17 instead of the full consistent-mass one."""

    # A simple span's values of the fields a Girder adds (class attributes here, so
    # a Bridge's fields, its TOML and its FMU parameters are what they always were).
    spans = ()
    segments = ()
    end_supports = ("pinned", "pinned")
    modes_file = None
    girders = None
    lanes = ()

    def __post_init__(self):
        spans = self.spans
        if isinstance(spans, (int, float)) and not isinstance(spans, bool):
            spans = (spans,)
        if not isinstance(spans, (tuple, list)):
            raise ValueError(f"Bridge.spans = {self.spans!r}: expected a list of span "
                             "lengths [m]")
        for s in spans:
            _check("Bridge", "spans", s, low=LENGTH_RANGE[0], high=LENGTH_RANGE[1],
                   low_open=False, high_open=False)
        if not spans:                                   # one span: ``span`` alone
            if self.span is None:
                raise ValueError("Bridge.span = None: give span or spans")
            _positive(self, "span")
        elif self.span is None:
            object.__setattr__(self, "span", float(math.fsum(spans)))
        else:
            _positive(self, "span")
            total = math.fsum(spans)
            if abs(self.span - total) > 1e-9 * total:
                raise ValueError(f"Bridge.span = {self.span!r}: must equal the sum of "
                                 f"Bridge.spans = {tuple(spans)!r}, {total:g} m (give "
                                 "span = None with new spans)")
        _within(self, LENGTH_RANGE, "span")
        # ``spans`` keeps what was given (empty for one span), so that
        # replace(girder, span=...) of a single span works as it always has
        girder = "spans" in self.__dataclass_fields__
        if girder:
            object.__setattr__(self, "spans", tuple(float(s) for s in spans))
        if self.modes_file is not None and not isinstance(self.modes_file, str):
            raise ValueError(f"Bridge.modes_file = {self.modes_file!r}: expected a file path")
        n_spans = len(self.span_lengths)
        for name, bounds in (("flexural_rigidity", EI_RANGE),
                             ("mass_per_length", MASS_RANGE)):
            value = getattr(self, name)
            if value is None:
                if self.modes_file is None and self.girders is None:
                    raise ValueError(f"Bridge.{name} = None: required for a beam bridge "
                                     "(without modes_file or girders)")
                continue
            if isinstance(value, (tuple, list)) and girder:
                object.__setattr__(self, name, _per_span(name, value, n_spans, bounds))
            else:
                _check("Bridge", name, value, low=0.0)
                _within(self, bounds, name)
        ends = (self.end_supports,) * 2 if isinstance(self.end_supports, str) \
            else self.end_supports
        if not isinstance(ends, (tuple, list)) or len(ends) != 2 \
                or any(not isinstance(e, str) or e not in SUPPORTS for e in ends):
            raise ValueError(f"Bridge.end_supports = {self.end_supports!r}: expected "
                             f"{' or '.join(SUPPORTS)}, or a pair (left, right) of them")
        if girder:
            object.__setattr__(self, "end_supports", tuple(ends))
        if not isinstance(self.segments, (tuple, list)):
            raise ValueError(f"Bridge.segments = {self.segments!r}: expected a list of "
                             "{from, to, flexural_rigidity, mass_per_length}")
        segments = tuple(s if isinstance(s, Segment) else Segment.from_mapping(s)
                         for s in self.segments)
        for a, b in zip(segments, segments[1:]):
            if b.start < a.end:
                raise ValueError(f"Bridge.segments: the segment from {b.start:g} m starts "
                                 f"before the previous one ends ({a.end:g} m); give them "
                                 "left to right, not overlapping")
        if segments and segments[-1].end > self.span * (1 + 1e-12):
            raise ValueError(f"Bridge.segments: the segment to {segments[-1].end:g} m "
                             f"ends beyond the deck (span = {self.span:g} m)")
        if girder:
            object.__setattr__(self, "segments", segments)
        _check("Bridge", "damping_ratio", self.damping_ratio, low=0.0, high=1.0,
               low_open=False)
        _check("Bridge", "elements", self.elements, low=1, low_open=False, integer=True)
        _check("Bridge", "elements", self.elements, high=MAX_ELEMENTS, high_open=False)
        _check("Bridge", "modes", self.modes, low=1, low_open=False, integer=True)
        if not isinstance(self.condense_rotations, bool):
            raise ValueError(f"Bridge.condense_rotations = {self.condense_rotations!r}: "
                             "expected true or false")
        object.__setattr__(self, "elements", int(self.elements))
        object.__setattr__(self, "modes", int(self.modes))
        if girder:
            _check_deck(self, ends)
        if self.modes_file is not None or self.girders is not None:
            return                      # the file, or the grillage, bounds the modes
        stretches = len(self.node_breaks) - 1
        if self.elements < stretches:
            raise ValueError(f"Bridge.elements = {self.elements}: the girder has "
                             f"{stretches} stretches between supports, midspans and "
                             f"segment ends, each needs an element; use elements >= {stretches}")
        # 2 (elements + 1) DOFs less one deflection per support and the rotation of
        # each fixed end; the condensed problem keeps only the free deflections.
        restrained = n_spans + 1 + sum(e == "fixed" for e in ends)
        if self.condense_rotations:
            available = self.elements + 1 - (n_spans + 1)
        else:
            available = 2 * (self.elements + 1) - restrained
        if self.modes > available:
            raise ValueError(
                f"Bridge.modes = {self.modes}: the mesh of {self.elements} elements has "
                f"only {available} free DOFs{' (condensed)' if self.condense_rotations else ''}; "
                f"use modes <= {available} or more elements")

    @property
    def span_lengths(self) -> tuple:
        """The span lengths [m], left to right: ``spans``, or (span,)."""
        return self.spans if self.spans else (float(self.span),)

    @property
    def supports(self) -> tuple:
        """Positions of the supports [m]: 0, the interior supports, span."""
        edges = [0.0]
        for s in self.span_lengths[:-1]:
            edges.append(edges[-1] + s)
        return tuple(edges) + (float(self.span),)

    @property
    def midspans(self) -> tuple:
        """Position of the middle of each span [m]."""
        sup = self.supports
        return tuple(0.5 * (a + b) for a, b in zip(sup[:-1], sup[1:]))

    @property
    def lane_lines(self) -> tuple:
        """y [m] of each lane line of a deck (``lanes``; one on the axis if none are
        given); () for a line bridge."""
        if self.girders is None:
            return ()
        return tuple(float(lane.y) for lane in self.lanes) or (0.0,)

    @property
    def reference_midspan(self) -> float:
        """Where ``midspan_displacement`` is taken [m]: the middle of the longest span
        (the first of equal longest spans); span / 2 for one span."""
        lengths = self.span_lengths
        i = max(range(len(lengths)), key=lambda k: (lengths[k], -k))
        return self.midspans[i]

    @property
    def node_breaks(self) -> tuple:
        """Sorted x [m] where the mesh must have a node: supports, midspans (several
        spans, segments or fixed ends only) and segment ends."""
        if self.is_simple:
            return (0.0, float(self.span))
        xs = set(self.supports) | set(self.midspans)
        for seg in self.segments:
            xs |= {float(seg.start), float(seg.end)}
        xs = sorted(xs)
        merged = [xs[0]]
        for x in xs[1:]:                                 # drop round-off duplicates
            if x - merged[-1] > 1e-9 * self.span:
                merged.append(x)
        return tuple(merged)

    @property
    def is_simple(self) -> bool:
        """One simply supported span of constant section (the closed-form case)."""
        return (len(self.span_lengths) == 1 and not self.segments and self.modes_file is None
                and self.girders is None
                and self.end_supports == ("pinned", "pinned")
                and not isinstance(self.flexural_rigidity, tuple)
                and not isinstance(self.mass_per_length, tuple))

    @property
    def first_frequency_hz(self) -> float:
        """Analytic first bending frequency f1 = (pi/L)^2 sqrt(EI/m) / (2 pi) [Hz] of
        the simply supported span of constant section. Other bridges have no such
        closed form: raises ValueError (use ``modal.modal_basis(bridge)``)."""
        if not self.is_simple:
            raise ValueError("Bridge.first_frequency_hz: no closed form for this bridge "
                             f"(spans = {self.span_lengths!r}); use modal_basis(bridge).frequencies_hz")
        return (math.pi / self.span) ** 2 * math.sqrt(
            self.flexural_rigidity / self.mass_per_length) / (2 * math.pi)


@dataclass(frozen=True)
class Girder(Bridge):
    """A beam bridge beyond one simple span: continuous over interior supports,
    sections per span or per segment, pinned or fixed ends; or the modes of the
    engineer's own FE model read from ``modes_file``.

    ``Girder(spans=(30, 40, 30), flexural_rigidity=..., mass_per_length=...)``: the
    deck length ``span`` is their sum (derived when not given); EI and m are one
    number or one per span, and ``segments`` override them on stretches (e.g. a
    haunch over a pier). The mesh has a node at every support, span midpoint and
    segment end; interior supports fix the deflection, a fixed end the rotation
    too. With new ``spans`` in ``dataclasses.replace`` give ``span=None``.
    """

    span: float | None = None
    """Deck length [m]: the sum of ``spans`` (derived when None)."""
    flexural_rigidity: float | tuple | None = None
    """EI [N m^2]: one number or one per span (not needed with ``modes_file``)."""
    mass_per_length: float | tuple | None = None
    """m [kg/m]: one number or one per span (with ``modes_file`` optional, used only
    to check that the file's modes are mass-normalised)."""
    spans: tuple = ()
    """Span lengths [m], left to right; empty: one span of length ``span``."""
    segments: tuple = ()
    """Stretches with their own section (``Segment`` or mappings with keys from, to,
    flexural_rigidity, mass_per_length), left to right, not overlapping."""
    end_supports: tuple | str = ("pinned", "pinned")
    """Left and right end supports, each ``pinned`` or ``fixed`` (one word: both)."""
    modes_file: str | None = None
    """Optional CSV of imported modes (``vbi_cosim.core.modes_file``); the spans still
    give the support positions."""
    girders: Girders | None = None
    """A girder-and-slab deck (``Girders`` or a mapping of its fields): the bridge
    is the grillage of ``vbi_cosim.core.grillage`` over ``spans`` with ``elements``
    girder elements, ``modes`` modes and ``damping_ratio``; leave
    flexural_rigidity and mass_per_length out."""
    lanes: tuple = ()
    """Lane lines across a deck (``Lane`` or mappings {y}); vehicle lane k runs on
    ``lanes[k]``. Empty: one lane on the deck axis y = 0."""


@dataclass(frozen=True)
class HalfCar:
    """Half-car (4 DOF: body bounce y_s, pitch theta, axle hops y_t1, y_t2).

    The front axle is ``front_axle_distance`` (a1) ahead of the centre of gravity,
    the rear axle ``rear_axle_distance`` (a2) behind it.
    """

    body_mass: float
    """Sprung (body) mass m_s [kg]."""
    pitch_inertia: float
    """Body pitch moment of inertia J [kg m^2]."""
    front_axle_mass: float
    """Front unsprung mass m_t1 [kg]."""
    rear_axle_mass: float
    """Rear unsprung mass m_t2 [kg]."""
    front_suspension_stiffness: float
    """k_s1 [N/m]."""
    rear_suspension_stiffness: float
    """k_s2 [N/m]."""
    front_suspension_damping: float
    """c_s1 [N s/m]."""
    rear_suspension_damping: float
    """c_s2 [N s/m]."""
    front_tyre_stiffness: float
    """k_t1 [N/m]."""
    rear_tyre_stiffness: float
    """k_t2 [N/m]."""
    front_axle_distance: float
    """a1, centre of gravity to front axle [m]."""
    rear_axle_distance: float
    """a2, centre of gravity to rear axle [m]."""

    model = "half-car"

    def __post_init__(self):
        _positive(self, "body_mass", "pitch_inertia", "front_axle_mass", "rear_axle_mass",
                  "front_suspension_stiffness", "rear_suspension_stiffness",
                  "front_tyre_stiffness", "rear_tyre_stiffness",
                  "front_axle_distance", "rear_axle_distance")
        _non_negative(self, "front_suspension_damping", "rear_suspension_damping",
                      high=STIFFNESS_RANGE[1])
        _within(self, MASS_RANGE, "body_mass", "front_axle_mass", "rear_axle_mass")
        _within(self, (MASS_RANGE[0], MASS_RANGE[1] * 1e3), "pitch_inertia")
        _within(self, STIFFNESS_RANGE, "front_suspension_stiffness",
                "rear_suspension_stiffness", "front_tyre_stiffness", "rear_tyre_stiffness")
        _within(self, LENGTH_RANGE, "front_axle_distance", "rear_axle_distance")

    @property
    def wheelbase(self) -> float:
        """Axle spacing a = a1 + a2 [m]."""
        return self.front_axle_distance + self.rear_axle_distance

    n_dof = 4
    """y_s, theta, y_t1, y_t2."""

    def as_planar(self) -> "PlanarVehicle":
        """The same vehicle as a ``PlanarVehicle``: one body, the front axle at
        +a1 and the rear axle at -a2 from the centre of gravity, no tyre damping."""
        front = Axle(position=self.front_axle_distance, mass=self.front_axle_mass,
                     suspension_stiffness=self.front_suspension_stiffness,
                     suspension_damping=self.front_suspension_damping,
                     tyre_stiffness=self.front_tyre_stiffness)
        rear = Axle(position=-self.rear_axle_distance, mass=self.rear_axle_mass,
                    suspension_stiffness=self.rear_suspension_stiffness,
                    suspension_damping=self.rear_suspension_damping,
                    tyre_stiffness=self.rear_tyre_stiffness)
        return PlanarVehicle(bodies=(Body(mass=self.body_mass,
                                          pitch_inertia=self.pitch_inertia,
                                          axles=(front, rear)),),
                             name="half-car")


@dataclass(frozen=True)
class SprungMass:
    """A single mass on a spring-damper whose foot follows the deck (1 DOF)."""

    mass: float
    """Vehicle mass [kg]."""
    stiffness: float
    """Spring stiffness between mass and contact point [N/m]."""
    damping: float = 0.0
    """Damper between mass and contact point [N s/m]."""

    model = "sprung-mass"

    def __post_init__(self):
        _positive(self, "mass", "stiffness")
        _non_negative(self, "damping", high=STIFFNESS_RANGE[1])
        _within(self, MASS_RANGE, "mass")
        _within(self, STIFFNESS_RANGE, "stiffness")

    @property
    def wheelbase(self) -> float:
        return 0.0

    n_dof = 1
    """y_v."""


@dataclass(frozen=True)
class Axle:
    """One axle of a planar vehicle: an unsprung mass (hop y_t) on a tyre spring and
    dashpot to the road, hung from its body by a suspension spring and dashpot.

    The suspension elongation is y_b + position theta_b - y_t (y_b, theta_b the bounce
    and nose-up pitch of the body, docs/physics.md, section 3)."""

    position: float
    """Distance of the axle ahead (+) of the centre of mass of its body [m]
    (behind it: negative)."""
    mass: float
    """Unsprung mass (axle, wheels, brakes) [kg]."""
    suspension_stiffness: float
    """Suspension spring k_s between body and axle [N/m]."""
    suspension_damping: float
    """Suspension dashpot c_s [N s/m]."""
    tyre_stiffness: float
    """Tyre spring k_t between axle and road [N/m]."""
    tyre_damping: float = 0.0
    """Tyre dashpot c_t [N s/m]."""

    def __post_init__(self):
        _check("Axle", "position", self.position, low=-LENGTH_RANGE[1],
               high=LENGTH_RANGE[1], low_open=False, high_open=False)
        _positive(self, "mass", "suspension_stiffness", "tyre_stiffness")
        _within(self, MASS_RANGE, "mass")
        _within(self, STIFFNESS_RANGE, "suspension_stiffness", "tyre_stiffness")
        _non_negative(self, "suspension_damping", "tyre_damping", high=STIFFNESS_RANGE[1])


@dataclass(frozen=True)
class Body:
    """A rigid body of a planar vehicle (bounce and pitch about its centre of mass)
    and the axles hung from it, listed front to rear."""

    mass: float
    """Sprung mass [kg]."""
    pitch_inertia: float
    """Pitch moment of inertia about the centre of mass [kg m^2]."""
    axles: tuple
    """The body's axles (``Axle``), front to rear (decreasing ``position``)."""

    def __post_init__(self):
        _positive(self, "mass", "pitch_inertia")
        _within(self, MASS_RANGE, "mass")
        _within(self, (MASS_RANGE[0], MASS_RANGE[1] * 1e3), "pitch_inertia")
        axles = tuple(self.axles) if isinstance(self.axles, (tuple, list)) else None
        if not axles or not all(isinstance(a, Axle) for a in axles):
            raise ValueError(f"Body.axles = {self.axles!r}: expected a non-empty list of Axle")
        object.__setattr__(self, "axles", axles)
        for i in range(1, len(axles)):
            if not axles[i].position < axles[i - 1].position:
                raise ValueError(f"Body.axles[{i}].position = {axles[i].position!r}: axles "
                                 "must be listed front to rear (strictly decreasing "
                                 f"position; axles[{i - 1}].position = "
                                 f"{axles[i - 1].position!r})")


@dataclass(frozen=True)
class PlanarVehicle:
    """A general planar vehicle: one rigid body with any number of axles (one
    axle, under the centre of mass: a quarter-car without pitch), or a
    tractor (``bodies[0]``) and a semitrailer (``bodies[1]``) joined at a
    fifth-wheel pin that carries a vertical force and no moment.

    The pin is ``pin_tractor`` ahead (+) of the tractor's centre of mass and
    ``pin_trailer`` ahead of the trailer's, so the constraint is
    y_1 + pin_tractor theta_1 = y_2 + pin_trailer theta_2 (docs/physics.md, section 3).
    ``name`` and ``citation`` say where the numbers come from (presets fill them)."""

    bodies: tuple
    """One ``Body``, or two (tractor, trailer)."""
    pin_tractor: float | None = None
    """Pin position ahead (+) of the tractor's centre of mass [m]; two bodies only."""
    pin_trailer: float | None = None
    """Pin position ahead (+) of the trailer's centre of mass [m]; two bodies only."""
    name: str = ""
    """A short name (the preset's)."""
    citation: str = ""
    """The published source(s) of the numbers, and what was assumed."""

    model = "planar"

    def __post_init__(self):
        bodies = tuple(self.bodies) if isinstance(self.bodies, (tuple, list)) else None
        if not bodies or len(bodies) > 2 or not all(isinstance(b, Body) for b in bodies):
            raise ValueError(f"PlanarVehicle.bodies = {self.bodies!r}: expected one Body, "
                             "or two (tractor, trailer)")
        object.__setattr__(self, "bodies", bodies)
        for name in ("name", "citation"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"PlanarVehicle.{name} = {getattr(self, name)!r}: "
                                 "expected a string")
        if len(bodies) == 1:
            for name in ("pin_tractor", "pin_trailer"):
                if getattr(self, name) is not None:
                    raise ValueError(f"PlanarVehicle.{name} = {getattr(self, name)!r}: "
                                     "only a vehicle of two bodies has a pin")
            axles = bodies[0].axles
            if len(axles) == 1 and axles[0].position != 0.0:
                raise ValueError(f"PlanarVehicle.bodies[0].axles[0].position = "
                                 f"{axles[0].position!r}: a single body on one axle (a "
                                 "quarter-car, no pitch) needs the axle under its centre "
                                 "of mass (position 0); else give it two axles")
        else:
            for name in ("pin_tractor", "pin_trailer"):
                value = getattr(self, name)
                if value is None:
                    raise ValueError(f"PlanarVehicle.{name} = None: a tractor-semitrailer "
                                     "needs the pin position on both bodies")
                _check("PlanarVehicle", name, value, low=-LENGTH_RANGE[1],
                       high=LENGTH_RANGE[1], low_open=False, high_open=False)
            # With one axle, a body's pitch is held by the axle and the pin only if
            # they are at different places.
            for b, pin in ((0, self.pin_tractor), (1, self.pin_trailer)):
                axles = bodies[b].axles
                if len(axles) == 1 and axles[0].position == pin:
                    raise ValueError(f"PlanarVehicle.bodies[{b}].axles[0].position = "
                                     f"{axles[0].position!r}: the only axle of a body "
                                     "cannot sit at the pin")
            if len(bodies[0].axles) + len(bodies[1].axles) < 3:
                raise ValueError("PlanarVehicle.bodies: a tractor-semitrailer needs at "
                                 "least three axles in all (its three rigid DOFs)")
        offsets = self.axle_offsets
        for i in range(1, len(offsets)):
            if not offsets[i] > offsets[i - 1]:
                raise ValueError(f"PlanarVehicle: axle {i + 1} is {offsets[i]:g} m behind "
                                 f"the front axle, not behind axle {i} ({offsets[i - 1]:g} m):"
                                 " the axles must run front to rear")
        if len(offsets) > 1:
            _within(self, LENGTH_RANGE, "wheelbase")

    def body_origins(self) -> tuple:
        """Position [m] of each body's centre of mass along the vehicle, forward
        positive, from the tractor's: (0,) or (0, pin_tractor - pin_trailer)."""
        if len(self.bodies) == 1:
            return (0.0,)
        return (0.0, self.pin_tractor - self.pin_trailer)

    @property
    def axles(self) -> tuple:
        """All axles, front to rear (the tractor's, then the trailer's)."""
        return tuple(a for b in self.bodies for a in b.axles)

    @property
    def axle_offsets(self) -> tuple:
        """Distance [m] of each axle behind the front axle (0 for the front axle)."""
        front = self.bodies[0].axles[0].position
        return tuple(front - (x0 + a.position)
                     for x0, b in zip(self.body_origins(), self.bodies) for a in b.axles)

    @property
    def wheelbase(self) -> float:
        """Front axle to rear axle [m]."""
        return self.axle_offsets[-1]

    @property
    def quarter_car(self) -> bool:
        """One body on one axle: bounce and hop only (no pitch)."""
        return len(self.bodies) == 1 and len(self.bodies[0].axles) == 1

    @property
    def n_dof(self) -> int:
        """Bounce and pitch per body, less one for the pin (or for the pitch of a
        quarter-car), plus one hop per axle."""
        return 2 * len(self.bodies) - (len(self.bodies) - 1) - int(self.quarter_car) \
            + len(self.axles)


Vehicle = Union[HalfCar, SprungMass, PlanarVehicle]
VEHICLE_MODELS = {"half-car": HalfCar, "sprung-mass": SprungMass}
"""The vehicle models a configuration file can give field by field. A
``PlanarVehicle`` (nested bodies and axles) comes from a preset (``presets``)."""

ROAD_CLASSES = ("none",) + tuple("ABCDEFGH") + tuple(
    f"{a}-{b}" for a, b in zip("ABCDEFG", "BCDEFGH"))
"""Road classes: ``none`` (smooth deck), ISO 8608 classes A..H at their geometric
means, and the paper's class boundaries A-B .. G-H (k = 3 .. 9 in its eq. 30)."""


@dataclass(frozen=True)
class Road:
    """Deck roughness: an ISO 8608 random profile or a measured one.

    The front axle starts ``approach`` metres before the span (x = -approach) so the
    start-up transient on the rough approach has decayed when it enters.
    """

    road_class: str = "none"
    """``none``, ``A``..``H`` (geometric mean) or ``A-B``..``G-H`` (boundary)."""
    seed: int = 0
    """Seed of the numpy Generator that draws the phases [-]."""
    approach: float = 50.0
    """Approach length run on the profile before the front axle enters the span [m]."""
    wavenumber_min: float = 0.01
    """Lowest spatial frequency of the harmonic sum [cycle/m]."""
    wavenumber_max: float = 3.0
    """Highest spatial frequency of the harmonic sum [cycle/m]."""
    sample_spacing: float = 0.02
    """Spacing of the sampled profile, linearly interpolated between samples [m];
    its Nyquist limit 1/(2 spacing) must exceed ``wavenumber_max``."""
    profile: str | None = None
    """Optional CSV file of a measured profile (columns x [m], elevation [m]);
    replaces the random profile when given."""

    def __post_init__(self):
        if self.road_class not in ROAD_CLASSES:
            raise ValueError(f"Road.road_class = {self.road_class!r}: unknown class; "
                             f"allowed: {', '.join(ROAD_CLASSES)}")
        _check("Road", "seed", self.seed, low=0, low_open=False, integer=True)
        object.__setattr__(self, "seed", int(self.seed))
        _non_negative(self, "approach", high=LENGTH_RANGE[1])
        _positive(self, "wavenumber_min", "wavenumber_max", "sample_spacing")
        if self.wavenumber_max <= self.wavenumber_min:
            raise ValueError(f"Road.wavenumber_max = {self.wavenumber_max!r}: must be > "
                             f"wavenumber_min = {self.wavenumber_min!r}")
        nyquist = 0.5 / self.sample_spacing
        if self.wavenumber_max >= nyquist:
            raise ValueError(f"Road.wavenumber_max = {self.wavenumber_max!r}: must be below "
                             f"the Nyquist limit 1/(2 sample_spacing) = {nyquist:g} cycle/m")
        if self.wavenumber_min * self.sample_spacing * MAX_PROFILE_SAMPLES < 1.0:
            samples = 1.0 / max(self.wavenumber_min * self.sample_spacing, 1e-300)
            raise ValueError(f"Road.wavenumber_min = {self.wavenumber_min!r}: one period "
                             f"1/wavenumber_min sampled at sample_spacing = "
                             f"{self.sample_spacing!r} m needs {samples:.3g} samples, more "
                             f"than {MAX_PROFILE_SAMPLES}; raise wavenumber_min or "
                             "sample_spacing")
        if self.profile is not None and not isinstance(self.profile, str):
            raise ValueError(f"Road.profile = {self.profile!r}: expected a file path")

    @property
    def smooth(self) -> bool:
        return self.road_class == "none" and self.profile is None


STATIC_LOADS = ("full", "sprung-only")
"""Static reference loads: ``full`` = W_i with the axle masses (correct);
``sprung-only`` = body weight only, as the paper's 6.1 mm implies."""

METHODS = ("monolithic", "cosim")

CONTACTS = ("linear", "unilateral")
"""Tyre contact models: ``linear`` (the paper's: the tyre spring stays attached and
may pull the deck up) and ``unilateral`` (a tyre only pushes: a wheel whose
contact force reaches zero leaves the road and flies until it touches down)."""


@dataclass(frozen=True)
class Run:
    """How the crossing is run."""

    speed: float
    """Vehicle speed v [m/s] (km/h only at the edges: ``speed_kmh``)."""
    time_step: float = 1e-3
    """Time step dt [s] (for the co-simulation, the communication step)."""
    method: str = "monolithic"
    """``monolithic`` (Newmark on the coupled system) or ``cosim`` (FMUs + master)."""
    vbi: bool = True
    """With vehicle-bridge interaction; False = moving constant axle forces."""
    extra_time: float = 0.0
    """Time simulated after the last axle has left the span [s]."""
    beta: float = 0.25
    """Newmark beta [-] in [0.01, 0.5]; 1/4 with gamma = 1/2 is the average
    acceleration rule; 2 beta < gamma is only conditionally stable (checked against
    the time step when the crossing is set up)."""
    gamma: float = 0.5
    """Newmark gamma [-]."""
    static_loads: str = "full"
    """Static reference: ``full`` or ``sprung-only`` (see STATIC_LOADS)."""
    contact: str = "unilateral"
    """Tyre contact of a VBI run: ``unilateral`` (wheels may lift off) or
    ``linear`` (the paper's), see CONTACTS; moving loads (``vbi`` False) have no
    tyre and ignore it."""

    def __post_init__(self):
        _positive(self, "speed", "time_step")
        _check("Run", "speed", self.speed, high=MAX_SPEED, high_open=False)
        _non_negative(self, "extra_time")
        # beta -> 0 drowns K in M / (beta dt^2) (and overflows): the displacement
        # form of Newmark used here is not the explicit central-difference scheme.
        _check("Run", "beta", self.beta, low=0.01, high=0.5, low_open=False,
               high_open=False)
        _check("Run", "gamma", self.gamma, low=0.5, high=1.0, low_open=False,
               high_open=False)
        if self.method not in METHODS:
            raise ValueError(f"Run.method = {self.method!r}: allowed: {', '.join(METHODS)}")
        if not isinstance(self.vbi, bool):
            raise ValueError(f"Run.vbi = {self.vbi!r}: expected true or false")
        if self.static_loads not in STATIC_LOADS:
            raise ValueError(f"Run.static_loads = {self.static_loads!r}: allowed: "
                             f"{', '.join(STATIC_LOADS)}")
        if not isinstance(self.contact, str) or self.contact not in CONTACTS:
            raise ValueError(f"Run.contact = {self.contact!r}: allowed: {', '.join(CONTACTS)}")

    @property
    def speed_kmh(self) -> float:
        return self.speed / KMH


DIRECTIONS = (1, -1)
"""Travel directions: +1 toward +x (enters at the left support), -1 toward -x."""


@dataclass(frozen=True)
class TrafficVehicle:
    """One vehicle of the traffic on the deck (``Scenario.traffic``).

    Its front axle is at ``start`` at t = 0 and moves at ``speed`` in ``direction``:
    x_front(t) = start + direction speed t, and axle i is ``axle_offset[i]`` behind
    the front axle in the direction of travel, x_i(t) = x_front(t) - direction
    offset_i. Vehicles in one ``lane`` run over the same roughness realisation
    (``road.lane_road``). Give ``start`` or ``headway``, not both (neither: the
    first vehicle of its lane and direction starts ``Road.approach`` before the
    deck, see ``Scenario.vehicles``)."""

    vehicle: Vehicle
    """The vehicle (``HalfCar``, ``PlanarVehicle`` or ``SprungMass``)."""
    speed: float | None = None
    """Speed [m/s] > 0; None: ``Run.speed``."""
    direction: int = 1
    """+1 travels toward +x, -1 toward -x."""
    lane: int = 0
    """Lane number >= 0 (lane 0 is the scenario's ``Road``)."""
    start: float | None = None
    """Front-axle position at t = 0 [m] (x = 0 at the left support)."""
    headway: float | None = None
    """Distance [m] of the front axle behind the front axle of the previous vehicle
    of the same lane and direction in ``Scenario.traffic``; must exceed that
    vehicle's wheelbase (the axles do not overlap)."""

    def __post_init__(self):
        if not isinstance(self.vehicle, (HalfCar, SprungMass, PlanarVehicle)):
            raise ValueError(f"TrafficVehicle.vehicle = {self.vehicle!r}: expected a "
                             "HalfCar, PlanarVehicle or SprungMass")
        if self.speed is not None:
            _positive(self, "speed")
            _check("TrafficVehicle", "speed", self.speed, high=MAX_SPEED, high_open=False)
        if isinstance(self.direction, bool) or self.direction not in DIRECTIONS:
            raise ValueError(f"TrafficVehicle.direction = {self.direction!r}: must be +1 "
                             "(toward +x) or -1 (toward -x)")
        object.__setattr__(self, "direction", int(self.direction))
        if isinstance(self.lane, bool) or not isinstance(self.lane, int) or self.lane < 0:
            raise ValueError(f"TrafficVehicle.lane = {self.lane!r}: must be a non-negative "
                             "integer")
        if self.start is not None and self.headway is not None:
            raise ValueError(f"TrafficVehicle.start = {self.start!r}, headway = "
                             f"{self.headway!r}: give start or headway, not both")
        if self.start is not None:
            _check("TrafficVehicle", "start", self.start, low=-LENGTH_RANGE[1],
                   high=LENGTH_RANGE[1], low_open=False, high_open=False)
        if self.headway is not None:
            _positive(self, "headway")
            _within(self, LENGTH_RANGE, "headway")


def _resolve_traffic(traffic: tuple, bridge: "Bridge", road: "Road", run: "Run") -> tuple:
    """The traffic with every speed and start filled in (``Scenario.vehicles``)."""
    resolved, last = [], {}                          # (lane, direction) -> previous
    for k, tv in enumerate(traffic):
        key = (tv.lane, tv.direction)
        previous = last.get(key)
        if tv.start is not None:
            start = float(tv.start)
        elif tv.headway is not None:
            if previous is None:
                raise ValueError(f"Scenario.traffic[{k}].headway = {tv.headway!r}: no "
                                 f"previous vehicle in lane {tv.lane}, direction "
                                 f"{tv.direction:+d}; give start")
            if not tv.headway > previous.vehicle.wheelbase:
                raise ValueError(f"Scenario.traffic[{k}].headway = {tv.headway!r}: must "
                                 "exceed the wheelbase of the vehicle ahead, "
                                 f"{previous.vehicle.wheelbase:g} m (the axles would overlap)")
            start = previous.start - tv.direction * tv.headway
        elif previous is None:
            start = -road.approach if tv.direction == 1 else bridge.span + road.approach
        else:
            raise ValueError(f"Scenario.traffic[{k}]: vehicle {k + 1} follows another in "
                             f"lane {tv.lane}, direction {tv.direction:+d}; give its start "
                             "or headway")
        speed = run.speed if tv.speed is None else tv.speed
        last[key] = TrafficVehicle(tv.vehicle, speed=speed, direction=tv.direction,
                                   lane=tv.lane, start=start)
        resolved.append(last[key])
    return tuple(resolved)


def travel_distance(tv: TrafficVehicle, span: float) -> float:
    """Distance [m] a resolved vehicle travels until its last axle leaves the deck
    [0, span]: span + wheelbase - start toward +x, start + wheelbase toward -x."""
    if tv.direction == 1:
        return -tv.start + span + tv.vehicle.wheelbase
    return tv.start + tv.vehicle.wheelbase


@dataclass(frozen=True)
class Scenario:
    """One crossing: bridge, vehicle(s), road and run settings.

    ``traffic`` empty: one vehicle, ``vehicle``, at ``Run.speed`` toward +x from
    x = -approach. Otherwise the vehicles of ``traffic`` (``TrafficVehicle``), and
    ``vehicle`` must be ``traffic[0].vehicle``."""

    bridge: Bridge
    vehicle: Vehicle
    road: Road
    run: Run
    traffic: tuple = ()
    """Several vehicles (``TrafficVehicle``); empty: ``vehicle`` alone."""

    def __post_init__(self):
        if not isinstance(self.traffic, (tuple, list)) or not all(
                isinstance(tv, TrafficVehicle) for tv in self.traffic):
            raise ValueError(f"Scenario.traffic = {self.traffic!r}: expected a list of "
                             "TrafficVehicle")
        object.__setattr__(self, "traffic", tuple(self.traffic))
        if self.traffic and self.traffic[0].vehicle != self.vehicle:
            raise ValueError("Scenario.vehicle: must be traffic[0].vehicle, the first "
                             "vehicle of Scenario.traffic")
        vehicles = self.vehicles
        for k, tv in enumerate(vehicles):
            if tv.vehicle.wheelbase >= self.bridge.span:
                name = "vehicle" if not self.traffic else f"traffic[{k}].vehicle"
                raise ValueError(f"{name} wheelbase = {tv.vehicle.wheelbase:g} m: must be "
                                 f"shorter than Bridge.span = {self.bridge.span:g} m")
            if travel_distance(tv, self.bridge.span) <= 0.0:
                raise ValueError(f"Scenario.traffic[{k}].start = {tv.start!r}: the vehicle "
                                 "has left the deck at t = 0 (travelling "
                                 f"{'+x' if tv.direction == 1 else '-x'})")
        # the longest crossing time sets the run; the fastest vehicle the time a
        # wheel spends on the span
        times = [travel_distance(tv, self.bridge.span) / tv.speed for tv in vehicles]
        duration = max(times)
        if self.run.time_step > duration / 10:
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: must be at most a "
                             f"tenth of the crossing time {duration:g} s")
        fastest = max(tv.speed for tv in vehicles)
        on_span = self.bridge.span / fastest
        if self.run.time_step > on_span / 10:
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: must be at most a "
                             f"tenth of the time a wheel spends on Bridge.span, "
                             f"{on_span:g} s (span / speed)")
        steps = (duration + self.run.extra_time) / self.run.time_step
        if steps > MAX_STEPS:
            what = (f"approach + span + wheelbase at {self.run.speed:.6g} m/s" if not
                    self.traffic else "the longest crossing of Scenario.traffic")
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: the run of "
                             f"{duration + self.run.extra_time:.6g} s ({what}, + extra_time) "
                             f"would take {steps:.3g} steps, more than {MAX_STEPS}; use a "
                             "larger time_step, a higher speed or less extra_time")
        if steps * self.bridge.modes > MAX_STEP_MODES:
            raise ValueError(f"Bridge.modes = {self.bridge.modes}: {steps:.3g} steps x "
                             f"{self.bridge.modes} modes exceeds {MAX_STEP_MODES:.3g}; use "
                             "fewer modes or a larger Run.time_step")
        dofs = self.bridge.modes + sum(tv.vehicle.n_dof for tv in vehicles)
        work = steps * dofs ** 3
        if work > MAX_DENSE_WORK:
            raise ValueError(f"Bridge.modes = {self.bridge.modes}: {steps:.3g} steps of a "
                             f"dense {dofs}-DOF system cost {work:.3g} > "
                             f"{MAX_DENSE_WORK:.3g}; use fewer modes or a larger "
                             "Run.time_step")
        lines = self.bridge.lane_lines
        for k, tv in enumerate(vehicles):
            if lines and tv.lane >= len(lines):
                name = "vehicle" if not self.traffic else f"traffic[{k}]"
                raise ValueError(f"Scenario.{name}.lane = {tv.lane}: the deck has "
                                 f"{len(lines)} lane(s) (Bridge.lanes), numbered from 0")
        if self.run.method == "cosim" and self.bridge.girders is not None:
            raise ValueError("Run.method = 'cosim': the bridge FMUs model line bridges; a "
                             "deck (Bridge.girders) runs monolithic only")
        if self.run.method == "cosim" and any(isinstance(tv.vehicle, SprungMass)
                                              for tv in vehicles):
            raise ValueError("Run.method = 'cosim': the vehicle FMUs model planar vehicles "
                             "and the half-car; a sprung mass runs monolithic only")

    @property
    def vehicles(self) -> tuple:
        """The vehicles with speed [m/s] and start [m] resolved (``TrafficVehicle``,
        ``headway`` None): ``vehicle`` at ``Run.speed`` from x = -approach when
        ``traffic`` is empty. A vehicle without start or headway is the first of its
        lane and direction and starts ``Road.approach`` before the deck: at
        -approach toward +x, at span + approach toward -x; a headway puts its front
        axle that far behind the previous one's of the same lane and direction."""
        traffic = self.traffic or (TrafficVehicle(self.vehicle),)
        return _resolve_traffic(traffic, self.bridge, self.road, self.run)


def field_names(cls) -> list[str]:
    return [f.name for f in fields(cls)]
