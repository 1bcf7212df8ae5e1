"""RoadProfile FMU: the road elevation of ``vbi_cosim.core.road`` under each axle.

An ISO 8608 random profile (class, seed, band, spacing) or, with ``profile`` set, a
measured profile from a CSV file (x [m], elevation [m]); a relative path is looked
up in the FMU's resources folder. Elevation positive up; x along the road from the
bridge's left support. No dynamics: the outputs follow the position inputs
directly, and fmi2DoStep only advances the time. The default build has a front and
a rear axle (``interface.ROAD_VARIABLES``); a build with a LAYOUT has N points
``p{k}_...`` and optionally their slopes (``interface.road_variables``), one FMU
per lane (a lane's seed from ``vbi_cosim.core.road.lane_road``).

This module defines the FMU's class; the build writes the pythonfmu entry script
that imports it.
"""
import os

import numpy as np
from pythonfmu import Fmi2Slave

from . import interface, physics, slave_base as base
from .start_values import LAYOUT


@base.fmu_class
class RoadProfile(Fmi2Slave):
    """Road elevation under the front and rear axle, or under N points."""

    description = base.first_paragraph(__doc__)

    def __init__(self, *, layout=None, **kwargs):
        """``layout`` (in-process use only): the build-time layout, else the packed
        ``start_values.LAYOUT``."""
        super().__init__(**kwargs)
        self._layout = LAYOUT if layout is None else layout
        variables = interface.road_variables(self._layout)
        base.register(self, variables)
        self._positions = [v.name for v in variables if v.kind == "input"]
        self._slopes = bool(self._layout.get("slopes"))

    # ---- hooks: delegate to vbi_cosim
    def _make_core(self):
        p = base.params(self, [v.name for v in self._spec if v.kind == "parameter"])
        path = p.pop("profile") or None
        if path is not None and not os.path.isabs(path) and self.resources:
            path = os.path.join(self.resources, path)
        return physics.road.road_profile(physics.params.Road(**p, profile=path))

    def _start_core(self, core, t0):
        pass

    def _step_core(self, core, t_next, fraction, dt):
        pass

    def _outputs(self, core):
        v = self._values
        x = np.array([float(v[name]) for name in self._positions])
        out = core.elevation(x).tolist()
        return out + core.slope(x).tolist() if self._slopes else out
