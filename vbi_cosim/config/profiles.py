"""The measured-profile warning: a profile far rougher than ISO 8608's roughest
class, as elevations written in mm but read in m give."""
from __future__ import annotations

import math


ISO_GD_MAX = 4 * 131072e-6
"""The upper limit of ISO 8608's roughest class, H: Gd(n0) [m^3]."""
FAR_OUTSIDE = 4.0
"""A measured profile rougher than ``FAR_OUTSIDE`` times ``ISO_GD_MAX`` is warned of."""


DIFFERENCE_GAIN = 0.7737
"""2 * integral_0^1/2 sinc(u)^2 du: the variance of the difference quotient of a
white slope sampled at dx (band 0 .. 1/(2 dx)) over the slope's own variance."""


def profile_roughness(x, elevation) -> float:
    """An estimate of Gd(n0) [m^3] of a profile sampled at x [m]: with ISO 8608's
    Gd(n) = Gd(n0) (n/n0)^-2 the slope dr/dx is white, of PSD (2 pi n0)^2 Gd(n0), so
    its variance up to the Nyquist frequency 1/(2 dx) gives Gd(n0) = 2 dx var(slope)
    / (2 pi n0)^2 (dx the median spacing), the slope taken as the difference
    quotient of neighbouring samples, which averages it over dx: its variance is
    ``DIFFERENCE_GAIN`` times the slope's. A profile whose content stops below the
    Nyquist frequency comes out lower: the estimate errs on the smooth side."""
    import numpy as np

    from ..core.road import N0
    x = np.asarray(x, dtype=float)
    r = np.asarray(elevation, dtype=float)
    dx = np.diff(x)
    slope = np.diff(r) / dx
    return float(2.0 * np.median(dx) * np.var(slope)
                 / (DIFFERENCE_GAIN * (2.0 * math.pi * N0) ** 2))


def profile_warning(path: str) -> str | None:
    """A warning (one line) when the measured profile ``path`` is far outside ISO
    8608: its roughness (``profile_roughness``) more than ``FAR_OUTSIDE`` times class
    H's upper limit, which is what elevations written in mm but read in m give; None
    otherwise. Raises as ``road.measured_profile``."""
    import numpy as np

    from ..core.road import measured_profile
    p = measured_profile(path)
    gd = profile_roughness(p.x, p.elevation_samples)
    if gd <= FAR_OUTSIDE * ISO_GD_MAX:
        return None
    r = np.asarray(p.elevation_samples)
    trend = np.polyval(np.polyfit(p.x, r, 1), p.x)
    return (f"[road] profile {path!r}: roughness Gd(n0) ~ {gd:.3g} m^3 (from its slopes), "
            f"{gd / ISO_GD_MAX:.3g} x the upper limit of ISO 8608's roughest class H "
            f"({ISO_GD_MAX:g} m^3), elevations within {np.min(r - trend):+.3g} .. "
            f"{np.max(r - trend):+.3g} m of their trend: the columns are read as x [m], "
            "elevation [m] (a file in mm gives 1000 x the elevations)")
