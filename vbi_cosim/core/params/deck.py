"""A deck across the bridge: its girders and slab (``Girders``, the grillage of
``vbi_cosim.core.grillage``) and its lane lines (``Lane``)."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

from .checks import EI_RANGE, LENGTH_RANGE, MASS_RANGE, MAX_ELEMENTS, check, non_negative, within


@dataclass(frozen=True)
class Girders:
    """The cross-section of a girder-and-slab deck (``Girder.girders``): ``count``
    equal girders at ``spacing`` under a slab. Girder g (1 .. count) lies on
    y_g = (g - (count + 1)/2) spacing from the deck axis, girder 1 at the smallest y."""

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
        within(self, LENGTH_RANGE, "spacing")
        within(self, EI_RANGE, "flexural_rigidity")
        within(self, MASS_RANGE, "mass_per_length")
        non_negative(self, "torsional_rigidity", high=EI_RANGE[1])
        non_negative(self, "torsional_inertia", high=MASS_RANGE[1])
        non_negative(self, "slab_flexural_rigidity", "slab_torsional_rigidity", high=1e20)
        check("Girders", "transverse_every", self.transverse_every, low=1, low_open=False,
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
        allowed = [f.name for f in fields(cls)]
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
        check("Lane", "y", self.y, low=-LENGTH_RANGE[1], high=LENGTH_RANGE[1])

    @classmethod
    def from_mapping(cls, value) -> "Lane":
        """A Lane from a mapping {y}."""
        if isinstance(value, Lane):
            return value
        if not isinstance(value, Mapping) or set(value) != {"y"}:
            raise ValueError(f"Bridge.lanes: {value!r} is not a table {{y = <m from the "
                             "deck axis>}}")
        return cls(y=value["y"])


def normalise_deck(bridge) -> None:
    """``girders`` as ``Girders`` and ``lanes`` as ``Lane``s of a Girder (in place),
    checked: a deck has pinned bearings, one section, no modes file, no condensed
    rotations, no EI or m of its own, an even number of elements on one span; lanes
    need a deck and lie within its outer girders."""
    if bridge.girders is not None:
        object.__setattr__(bridge, "girders", Girders.from_mapping(bridge.girders))
        if bridge.modes_file is not None:
            raise ValueError("Bridge.girders: give girders (a built-in grillage) or "
                             "modes_file, not both")
        if bridge.segments or tuple(bridge.end_supports) != ("pinned", "pinned"):
            raise ValueError("Bridge.girders: the grillage has pinned bearings and one "
                             "section; segments and fixed end_supports are not available")
        if bridge.condense_rotations is True:
            raise ValueError("Bridge.condense_rotations = True: not available for a deck "
                             "(Bridge.girders); its modes come from the full grillage")
        if bridge.flexural_rigidity is not None or bridge.mass_per_length is not None:
            raise ValueError("Bridge.girders: the section is the girders'; leave "
                             "flexural_rigidity and mass_per_length out")
        n_spans = len(bridge.span_lengths)
        check("Bridge", "elements", bridge.elements, low=2 * n_spans, low_open=False,
              high=MAX_ELEMENTS, high_open=False, integer=True)
        if n_spans == 1 and bridge.elements % 2:
            raise ValueError(f"Bridge.elements = {bridge.elements}: a deck of one span "
                             "needs an even number (a node at midspan)")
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
