"""Facts about a scenario that the report states: natural frequencies of the bridge
and of the vehicle, static axle loads, masses, the speed parameter (SI inside)."""
from __future__ import annotations

import numpy as np
import scipy.linalg

from ..core.params import GRAVITY, Scenario
from ..core.vehicle import static_axle_loads, vehicle_model


def natural_frequencies_hz(mass: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies [Hz], ascending, of M z'' + K z = 0 (K need not be
    symmetric: the real parts of the generalised eigenvalues)."""
    eig = scipy.linalg.eigvals(stiffness, mass)
    return np.sort(np.sqrt(np.abs(eig.real))) / (2.0 * np.pi)


def vehicle_frequencies_hz(scenario: Scenario) -> np.ndarray:
    """The vehicle's undamped natural frequencies on a rigid road [Hz], ascending."""
    v = vehicle_model(scenario.vehicle)              # K holds the tyre springs
    return natural_frequencies_hz(v.mass, v.stiffness)


def vehicle_mass(scenario: Scenario) -> tuple[float, float]:
    """(total mass, unsprung mass) [kg] of the vehicle, from its static axle loads."""
    full = float(np.sum(static_axle_loads(scenario.vehicle))) / GRAVITY
    sprung = float(np.sum(static_axle_loads(scenario.vehicle, sprung_only=True))) / GRAVITY
    return full, full - sprung


def speed_parameter(scenario: Scenario, speed: float) -> float:
    """alpha = v / (2 f1 L) [-] at speed v [m/s]: the moving load's dynamic
    amplification is small for alpha << 1 (L: the span of the reference midspan,
    f1: the fundamental frequency, ``codes.first_frequency_hz``)."""
    from ..codes import aashto_standard_length, first_frequency_hz
    b = scenario.bridge
    span = aashto_standard_length(b, b.reference_midspan, "deflection")
    return speed / (2.0 * first_frequency_hz(b) * span)
