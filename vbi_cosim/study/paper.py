"""The seed paper: its citation, its scenario and its Tables 2-8 as printed.

Forces in N, deflections in m, increases and IM in percent. Tables 2-6 are for the
class A-B deck at 40-100 km/h; Tables 7-8 for the classes A-B .. D-E at 80 km/h.
The paper's Tables 3 and 6 divide by one static value, 6.1 mm; its Table 4 "with
VBI" row (8.1 mm, 32.8 %) repeats Table 6 (rear wheel), not Table 3.

Only the paper comparison (``paper_comparison``, ``hypotheses``) reads this module;
the general study code never does.
"""
from __future__ import annotations

from dataclasses import fields

from ..core.params import Scenario
from ..core.presets import h20_44, teesta_bridge

TITLE = ("Dynamic Impact Factor Determination of an Existing Pre-stressed Concrete "
         "I-Girder Bridge Using Vehicle-Bridge Interaction Modelling")
AUTHORS = "S. Adhikary, S. Rana, J. Tasnim, N. Islam"
YEAR = 2021
DATES = "received 25 March 2021, accepted 27 April 2021, available online 5 July 2021"
URL = "http://www.xpublication.com/index.php/jcec/article/view/596"
CITATION = (f"{AUTHORS}, \"{TITLE}\", {YEAR} ({DATES}; journal JCEC, {URL})")
"""How the report and the README cite the paper. Title and dates as the text of the
paper states them; the text names no authors and no journal: those are from the
publisher's article page (URL)."""

CASE = "Teesta Bridge (one 50 m span), H20-44 half-car"
"""The paper's scenario, in the report's title when it is the one that ran."""

SPEEDS_KMH = (40.0, 60.0, 80.0, 100.0)
"""The speeds of the paper's Tables 2-6 [km/h]."""
SPEED_SERIES_CLASS = "A-B"
"""The road class of the paper's Tables 2-6."""
CLASSES = ("A-B", "B-C", "C-D", "D-E")
"""The road classes of the paper's Tables 7-8."""
CLASS_SPEED_KMH = 80.0
"""The speed of the paper's Tables 4, 7 and 8 [km/h]."""

PAPER_STATIC_DEFLECTION = 6.1e-3
"""The paper's static deflection for both wheels [m] (from SAP2000, its Fig. 7b)."""

PAPER_STATIC_FORCE = {"front": 5.30e4, "rear": 1.29e5}
"""The paper's static axle loads [N] (its Table 1 gives 53.09 kN and 129.38 kN)."""

PAPER_AASHTO_2005 = 0.176
"""The design IM the paper quotes (AASHTO 2005, its eq. 31)."""

# speed [km/h] -> (maximum, percent)
TABLE2_FRONT_FORCE = {40: (6.51e4, 22.5), 60: (6.91e4, 30.1), 80: (7.18e4, 35.2),
                      100: (7.81e4, 47.2)}
TABLE3_FRONT_DEFLECTION = {40: (7.3e-3, 19.7), 60: (7.7e-3, 26.2), 80: (8.0e-3, 31.2),
                           100: (8.5e-3, 39.3)}
TABLE4_VBI = {"without VBI": (6.5e-3, 6.6), "with VBI": (8.1e-3, 32.8)}
TABLE5_REAR_FORCE = {40: (1.58e5, 21.8), 60: (1.67e5, 29.1), 80: (1.71e5, 32.2),
                     100: (1.73e5, 33.7)}
TABLE6_REAR_DEFLECTION = {40: (7.4e-3, 21.3), 60: (7.8e-3, 27.9), 80: (8.1e-3, 32.8),
                          100: (8.7e-3, 42.6)}
# road class -> (maximum, percent), 80 km/h
TABLE7_CLASS_FORCE = {"A-B": (7.18e4, 35.2), "B-C": (8.60e4, 62.0), "C-D": (1.11e5, 109.1),
                      "D-E": (1.76e5, 231.5)}
TABLE8_CLASS_DEFLECTION = {"A-B": (8.0e-3, 31.2), "B-C": (8.8e-3, 44.3),
                           "C-D": (10.2e-3, 67.2), "D-E": (12.9e-3, 111.8)}

_BRIDGE_PHYSICS = ("span", "flexural_rigidity", "mass_per_length", "damping_ratio")
"""The bridge's physical fields; mesh and mode count are numerical choices."""


def is_paper_scenario(base: Scenario, settings) -> bool:
    """True when the study is (a subset of) the paper's: its bridge (span, EI, mass,
    damping; mesh and modes may differ), its vehicle, its speeds on its class, its
    classes at its speed, and no measured profile. Only then does the report
    compare with the paper."""
    bridge = teesta_bridge()
    same_bridge = all(getattr(base.bridge, f) == getattr(bridge, f) for f in _BRIDGE_PHYSICS)
    vehicle = h20_44()
    same_vehicle = (base.vehicle.model == vehicle.model
                    and all(getattr(base.vehicle, f.name) == getattr(vehicle, f.name)
                            for f in fields(vehicle)))
    return (same_bridge and same_vehicle and base.road.profile is None
            and set(settings.speeds_kmh) <= set(SPEEDS_KMH)
            and settings.speed_class == SPEED_SERIES_CLASS
            and set(settings.classes) <= set(CLASSES)
            and settings.class_speed_kmh == CLASS_SPEED_KMH)
