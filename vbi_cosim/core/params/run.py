"""The road surface (``Road``) and how the crossing is run (``Run``)."""
from __future__ import annotations

from dataclasses import dataclass

from .checks import (KMH, LENGTH_RANGE, MAX_PROFILE_SAMPLES, MAX_SPEED, check,
                     non_negative, positive)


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
        check("Road", "seed", self.seed, low=0, low_open=False, integer=True)
        object.__setattr__(self, "seed", int(self.seed))
        non_negative(self, "approach", high=LENGTH_RANGE[1])
        positive(self, "wavenumber_min", "wavenumber_max", "sample_spacing")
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
        positive(self, "speed", "time_step")
        check("Run", "speed", self.speed, high=MAX_SPEED, high_open=False)
        non_negative(self, "extra_time")
        # beta -> 0 drowns K in M / (beta dt^2) (and overflows): the displacement
        # form of Newmark used here is not the explicit central-difference scheme.
        check("Run", "beta", self.beta, low=0.01, high=0.5, low_open=False,
              high_open=False)
        check("Run", "gamma", self.gamma, low=0.5, high=1.0, low_open=False,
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
