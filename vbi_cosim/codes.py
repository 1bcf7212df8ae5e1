"""Design-code dynamic allowances, for comparison with the computed IM (fractions).

Per load effect (``effect_code_values``): each code's allowance for an effect at an
output point (``load_effects.output_points``) is computed with the length or the
frequency that code prescribes for that effect:

- AASHTO Standard Specifications for Highway Bridges (17th ed., 2002), Art. 3.8.2.1
  (the formula) and 3.8.2.2 (the loaded length): I = 50 / (L + 125) <= 0.30 with
  L [ft] the length of the span loaded to give the maximum effect. For a continuous girder: positive moment (and the midspan
  deflection, which follows it) L = the span in question; negative moment over an
  interior support L = the average of the two adjacent loaded spans; shear and
  reactions L = the loaded length from the point to the far reaction, taken here
  as the end span for an end reaction and the average of the two adjacent spans
  for an interior reaction (the practice of ASD/LFD girder programs, e.g. MDX's
  option "average spans for reaction impact",
  http://mdxsoftware.com/Documents/AVERAGE_SPANS_FOR_REACTION_IMPACT.htm; the AISC
  tables "Moments, Shears and Reactions for Continuous Highway Bridges" use the
  sum of the two spans instead, which gives a smaller allowance). The wording of
  the clause was not found by the search tool: the rule is stated from the
  Specifications as commonly quoted.
- AASHTO LRFD Bridge Design Specifications, Art. 3.6.2.1: IM = 33 % for every
  effect and span (15 % fatigue).
- CSA S6 (Canadian Highway Bridge Design Code), Cl. 3.8.4.5.3: DLA by the number of
  axles of the vehicle (0.40 one, 0.30 two, 0.25 three or more), whatever the
  effect.
- JTG D60-2015 (China), Art. 4.3.2: mu = 0.1767 ln f - 0.0157 (1.5 <= f <= 14 Hz)
  with f the fundamental frequency of the structure; its commentary takes f1 for
  positive moments and shears of a continuous beam and f2 (its second frequency)
  for negative moments. Implemented so; the commentary text was not found by the
  search tool either.

The Eurocode (EN 1991-2) builds the dynamic amplification into its load models
(no separate factor): it is not listed.
"""
from __future__ import annotations

import math

__all__ = ["FOOT", "RULES", "aashto_lrfd", "aashto_standard", "aashto_standard_length",
           "axle_count", "code_values", "reference_code_values", "csa_s6", "effect_code_values",
           "first_frequency_hz", "jtg_d60", "jtg_frequency_hz"]

FOOT = 0.3048
"""One foot in metres."""


def aashto_standard(span: float) -> float:
    """AASHTO Standard Specifications: I = 50 / (L + 125) <= 0.30, L in feet
    (span given in metres)."""
    return min(50.0 / (span / FOOT + 125.0), 0.30)


def aashto_lrfd(fatigue: bool = False) -> float:
    """AASHTO LRFD dynamic load allowance: 0.33 (0.15 for fatigue)."""
    return 0.15 if fatigue else 0.33


def csa_s6(axles: int = 2) -> float:
    """CSA S6 dynamic load allowance: 0.40 one axle, 0.30 two axles, 0.25 three or more."""
    if axles < 1:
        raise ValueError(f"axles = {axles}: must be >= 1")
    return 0.40 if axles == 1 else 0.30 if axles == 2 else 0.25


def jtg_d60(f1: float) -> float:
    """JTG D60-2015 impact coefficient: 0.05 below 1.5 Hz, 0.1767 ln f1 - 0.0157 for
    1.5 <= f1 <= 14 Hz, 0.45 above (f1 the first frequency [Hz])."""
    if f1 < 1.5:
        return 0.05
    if f1 > 14.0:
        return 0.45
    return 0.1767 * math.log(f1) - 0.0157


RULES = {"AASHTO Standard": "I = 50 / (L + 125) <= 0.30, L in ft (Art. 3.8.2.1-2)",
         "AASHTO LRFD": "IM = 0.33 (Art. 3.6.2.1)",
         "AASHTO LRFD fatigue": "IM = 0.15 (Art. 3.6.2.1)",
         "CSA S6": "DLA 0.40 (1 axle), 0.30 (2), 0.25 (3 or more)",
         "JTG D60-2015": "mu = 0.1767 ln f1 - 0.0157 (1.5 <= f1 <= 14 Hz, Art. 4.3.2)"}
"""The rule of each code value, as the report states it."""


def axle_count(vehicle) -> int:
    """Axles of a vehicle: those of its model (``vehicle.vehicle_model``): 2 for the
    half-car, 1 for the sprung mass, all axles of a planar vehicle."""
    from .core.vehicle import vehicle_model
    return len(vehicle_model(vehicle).wheel_names)


def first_frequency_hz(bridge, basis=None) -> float:
    """The fundamental bending frequency [Hz] the codes use: the closed form of a
    simple span (``Bridge.first_frequency_hz``), else the lowest frequency of the
    modal basis (``basis``, or ``modal.modal_basis(bridge)``: the FE girder or the
    imported modes)."""
    if bridge.is_simple:
        return bridge.first_frequency_hz
    return float(_frequencies(bridge, basis)[0])


def _frequencies(bridge, basis):
    if basis is None:
        from .core.modal import modal_basis
        basis = modal_basis(bridge)
    return basis.frequencies_hz


def _support_index(bridge, x: float) -> int | None:
    sup = bridge.supports
    j = min(range(len(sup)), key=lambda k: abs(sup[k] - x))
    return j if abs(sup[j] - x) <= 1e-9 * bridge.span else None


def _span_index(bridge, x: float) -> int:
    sup = bridge.supports
    for i in range(len(sup) - 1):
        if x <= sup[i + 1] + 1e-9 * bridge.span:
            return i
    return len(sup) - 2


def aashto_standard_length(bridge, x: float, effect: str) -> float:
    """The loaded length L [m] of AASHTO Standard Art. 3.8.2 for ``effect``
    (deflection, moment, reaction) at x [m] (see the module docstring): the span at
    a midspan; at an interior support the average of the two adjacent spans (a
    pier moment or reaction); the span itself at an end support (reaction, or the
    moment of a fixed end)."""
    if effect not in ("deflection", "moment", "reaction"):
        raise ValueError(f"effect {effect!r}: allowed: deflection, moment, reaction")
    spans = bridge.span_lengths
    j = _support_index(bridge, x)
    if j is None:
        return spans[_span_index(bridge, x)]
    if j == 0:
        return spans[0]
    if j == len(spans):
        return spans[-1]
    return 0.5 * (spans[j - 1] + spans[j])


def jtg_frequency_hz(bridge, x: float, effect: str, basis=None) -> float:
    """The frequency [Hz] of JTG D60-2015 Art. 4.3.2 (commentary) for ``effect`` at
    x: f2 for the moment over an interior support of a continuous girder, f1
    otherwise."""
    j = _support_index(bridge, x)
    hogging = effect == "moment" and j is not None and 0 < j < len(bridge.span_lengths)
    if not hogging:
        return first_frequency_hz(bridge, basis)
    return float(_frequencies(bridge, basis)[1])


def code_values(span: float, f1: float, axles: int = 2) -> dict:
    """All code values for a span [m] with first frequency f1 [Hz]."""
    return {"AASHTO Standard": aashto_standard(span), "AASHTO LRFD": aashto_lrfd(),
            "AASHTO LRFD fatigue": aashto_lrfd(fatigue=True), "CSA S6": csa_s6(axles),
            "JTG D60-2015": jtg_d60(f1)}


def reference_code_values(scenario, basis=None) -> dict:
    """``code_values`` for the deflection at ``Bridge.reference_midspan`` (the
    legacy midspan response): L its span, f1 the fundamental frequency, the
    vehicle's axles."""
    b = scenario.bridge
    return code_values(aashto_standard_length(b, b.reference_midspan, "deflection"),
                       first_frequency_hz(b, basis), axle_count(scenario.vehicle))


def effect_code_values(bridge, points, axles: int, basis=None) -> dict:
    """``{"<point>_<effect>": {"aashto_length_m": L, "jtg_frequency_hz": f, code:
    value, ...}}`` for every effect of ``points`` (``load_effects.output_points``):
    ``code_values`` with the AASHTO Standard length and the JTG frequency that
    each code prescribes for that effect (``aashto_standard_length``,
    ``jtg_frequency_hz``)."""
    if basis is None and not bridge.is_simple:
        from .core.modal import modal_basis
        basis = modal_basis(bridge)
    out = {}
    for p in points:
        for effect in p.effects:
            length = aashto_standard_length(bridge, p.x, effect)
            f = jtg_frequency_hz(bridge, p.x, effect, basis)
            out[f"{p.name}_{effect}"] = {"aashto_length_m": length, "jtg_frequency_hz": f,
                                         **code_values(length, f, axles)}
    return out
