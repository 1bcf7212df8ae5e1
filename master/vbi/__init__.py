"""The vehicle-bridge interaction on the general master: the VBI system of the
FMUs in ``fmus/``, the ``cosim`` solver and the ``validate`` command.

This subpackage may import the general master, ``fmus`` and ``vbi_cosim``; the
general master never imports it. ``simulate`` is the ``cosim`` solver
(entry point ``vbi_cosim.solvers``).
"""
from __future__ import annotations

from vbi_cosim.master.vbi.cosim import (build_system, crossing_steps, general_system,
                                        nominal_values, plan_result, simulate)

__all__ = ["build_system", "crossing_steps", "general_system", "nominal_values",
           "plan_result", "simulate"]
