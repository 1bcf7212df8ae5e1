"""The bridge: a simply supported beam (``Bridge``) or any beam girder (``Girder``)."""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from .checks import (EI_RANGE, LENGTH_RANGE, MASS_RANGE, MAX_ELEMENTS, check,
                     non_negative, positive, within)
from .deck import Girders, Lane, normalise_deck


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
        positive(self, "flexural_rigidity", "mass_per_length")
        within(self, EI_RANGE, "flexural_rigidity")
        within(self, MASS_RANGE, "mass_per_length")
        non_negative(self, "start", high=LENGTH_RANGE[1])
        positive(self, "end")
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


def per_span(name: str, value, n_spans: int, bounds) -> tuple:
    """One number, or one per span, as a tuple of n_spans floats (validated)."""
    values = tuple(value) if isinstance(value, (tuple, list)) else (value,) * n_spans
    if len(values) != n_spans:
        raise ValueError(f"Bridge.{name} = {value!r}: give one number or one per span "
                         f"({n_spans} spans)")
    for v in values:
        check("Bridge", name, v, low=bounds[0], high=bounds[1], low_open=False,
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

    # What a Girder adds, at the values of one simple span: class attributes, not
    # fields, so that a Bridge's fields (its TOML keys, its FMU parameters) are its
    # own and every property below serves both.
    spans = ()
    segments = ()
    end_supports = ("pinned", "pinned")
    modes_file = None
    girders = None
    lanes = ()

    def __post_init__(self):
        if self.span is None:
            raise ValueError("Bridge.span: missing; give the span length [m]")
        positive(self, "span")
        within(self, LENGTH_RANGE, "span")
        self._check_sections()
        self._check_discretisation()

    def _check_sections(self) -> None:
        """EI and m: one number each, in range."""
        for name, bounds in (("flexural_rigidity", EI_RANGE), ("mass_per_length", MASS_RANGE)):
            if getattr(self, name) is None:
                raise ValueError(f"Bridge.{name}: missing; required for a beam bridge "
                                 "(without modes_file)")
            check("Bridge", name, getattr(self, name), low=0.0)
            within(self, bounds, name)

    def _check_discretisation(self) -> None:
        """Damping, elements and modes; a beam mesh must resolve every stretch
        between supports, midspans and segment ends and have at least ``modes`` free
        DOFs (imported modes bring their own)."""
        check("Bridge", "damping_ratio", self.damping_ratio, low=0.0, high=1.0,
              low_open=False)
        check("Bridge", "elements", self.elements, low=1, low_open=False, integer=True)
        check("Bridge", "elements", self.elements, high=MAX_ELEMENTS, high_open=False)
        check("Bridge", "modes", self.modes, low=1, low_open=False, integer=True)
        if not isinstance(self.condense_rotations, bool):
            raise ValueError(f"Bridge.condense_rotations = {self.condense_rotations!r}: "
                             "expected true or false")
        object.__setattr__(self, "elements", int(self.elements))
        object.__setattr__(self, "modes", int(self.modes))
        if self.modes_file is not None or self.girders is not None:
            return                      # the file, or the grillage, bounds the modes
        stretches = len(self.node_breaks) - 1
        if self.elements < stretches:
            raise ValueError(f"Bridge.elements = {self.elements}: the girder has "
                             f"{stretches} stretches between supports, midspans and "
                             f"segment ends, each needs an element; use elements >= {stretches}")
        # 2 (elements + 1) DOFs less one deflection per support and the rotation of
        # each fixed end; the condensed problem keeps only the free deflections.
        n_spans = len(self.span_lengths)
        restrained = n_spans + 1 + sum(e == "fixed" for e in self.end_supports)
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

    def __post_init__(self):
        self._normalise_spans()
        if self.modes_file is not None and not isinstance(self.modes_file, str):
            raise ValueError(f"Bridge.modes_file = {self.modes_file!r}: expected a file path")
        self._check_sections()
        self._normalise_end_supports()
        self._normalise_segments()
        normalise_deck(self)
        self._check_discretisation()

    def _normalise_spans(self) -> None:
        """``spans`` as a tuple of floats in range (one number: one span); ``span``
        their sum (derived when None, checked when given); one span alone: ``span``."""
        spans = self.spans
        if isinstance(spans, (int, float)) and not isinstance(spans, bool):
            spans = (spans,)
        if not isinstance(spans, (tuple, list)):
            raise ValueError(f"Bridge.spans = {self.spans!r}: expected a list of span "
                             "lengths [m]")
        for s in spans:
            check("Bridge", "spans", s, low=LENGTH_RANGE[0], high=LENGTH_RANGE[1],
                  low_open=False, high_open=False)
        if not spans:                                   # one span: ``span`` alone
            if self.span is None:
                raise ValueError("Bridge.span: missing; give span (one span) or spans "
                                 "(a list of span lengths [m])")
            positive(self, "span")
        elif self.span is None:
            object.__setattr__(self, "span", float(math.fsum(spans)))
        else:
            positive(self, "span")
            total = math.fsum(spans)
            if abs(self.span - total) > 1e-9 * total:
                raise ValueError(f"Bridge.span = {self.span!r}: must equal the sum of "
                                 f"Bridge.spans = {tuple(spans)!r}, {total:g} m (give "
                                 "spans alone: the span is their sum)")
        within(self, LENGTH_RANGE, "span")
        # ``spans`` stays empty for one span, so that replace(girder, span=...) of a
        # single span changes its length
        object.__setattr__(self, "spans", tuple(float(s) for s in spans))

    def _check_sections(self) -> None:
        """EI and m: one number or one per span, in range; either may be missing
        with a ``modes_file`` (m then only checks the file's mass normalisation)."""
        n_spans = len(self.span_lengths)
        for name, bounds in (("flexural_rigidity", EI_RANGE), ("mass_per_length", MASS_RANGE)):
            value = getattr(self, name)
            if value is None:
                if self.modes_file is None and self.girders is None:
                    raise ValueError(f"Bridge.{name}: missing; required for a beam bridge "
                                     "(without modes_file or girders)")
                continue
            if isinstance(value, (tuple, list)):
                object.__setattr__(self, name, per_span(name, value, n_spans, bounds))
            else:
                check("Bridge", name, value, low=0.0)
                within(self, bounds, name)

    def _normalise_end_supports(self) -> None:
        ends = (self.end_supports,) * 2 if isinstance(self.end_supports, str) \
            else self.end_supports
        if not isinstance(ends, (tuple, list)) or len(ends) != 2 \
                or any(not isinstance(e, str) or e not in SUPPORTS for e in ends):
            raise ValueError(f"Bridge.end_supports = {self.end_supports!r}: expected "
                             f"{' or '.join(SUPPORTS)}, or a pair (left, right) of them")
        object.__setattr__(self, "end_supports", tuple(ends))

    def _normalise_segments(self) -> None:
        """``segments`` as ``Segment``s, left to right, not overlapping, on the deck."""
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
        object.__setattr__(self, "segments", segments)
