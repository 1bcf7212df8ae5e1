"""The limits every parameter is held to, and the checks that raise ValueError
naming the field (``Class.field = value: must be ...``)."""
from __future__ import annotations

import math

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


def check(cls_name: str, name: str, value, *, low=None, high=None,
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


def positive(obj, *names: str) -> None:
    for name in names:
        check(type(obj).__name__, name, getattr(obj, name), low=0.0)


def non_negative(obj, *names: str, high=None) -> None:
    for name in names:
        check(type(obj).__name__, name, getattr(obj, name), low=0.0, low_open=False,
              high=high, high_open=False)


def within(obj, bounds, *names: str) -> None:
    """Each field in the closed range ``bounds`` = (low, high)."""
    for name in names:
        check(type(obj).__name__, name, getattr(obj, name), low=bounds[0],
              high=bounds[1], low_open=False, high_open=False)
