"""Design-code allowances per load effect: hand-computed values for continuous-3,
the axle count of every vehicle, and the fundamental frequency against the exact
frequency equation of the three-span beam."""
import math

import numpy as np
import pytest
import scipy.optimize

from vbi_cosim import codes
from vbi_cosim.core.load_effects import output_points
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.params import Body, Axle, PlanarVehicle, SprungMass
from vbi_cosim.core.presets import continuous_3_bridge, h20_44, hs20_44, teesta_bridge, vehicle_preset


def aashto_by_hand(metres):
    feet = metres / 0.3048
    return min(50.0 / (feet + 125.0), 0.30)


def test_aashto_standard_lengths_and_values_for_continuous_3():
    b = continuous_3_bridge()
    values = codes.effect_code_values(b, output_points(b), axles=2)
    # 40 m span: L = 131.23 ft -> 50 / 256.23; first pier: mean of 30 and 40 m = 35 m
    assert values["midspan_2_moment"]["aashto_length_m"] == 40.0
    assert values["midspan_2_moment"]["AASHTO Standard"] == pytest.approx(0.195134, abs=1e-6)
    assert values["support_1_moment"]["aashto_length_m"] == 35.0
    assert values["support_1_moment"]["AASHTO Standard"] == pytest.approx(0.208481, abs=1e-6)
    assert values["support_2_reaction"]["aashto_length_m"] == 35.0
    for key in ("midspan_1_deflection", "midspan_3_moment", "support_0_reaction",
                "support_3_reaction"):
        assert values[key]["aashto_length_m"] == 30.0
        assert values[key]["AASHTO Standard"] == pytest.approx(aashto_by_hand(30.0), rel=1e-12)
    assert values["midspan_1_moment"]["AASHTO Standard"] == pytest.approx(0.223789, abs=1e-6)
    for v in values.values():
        assert v["AASHTO LRFD"] == 0.33 and v["CSA S6"] == 0.30
    # a short span hits the 0.30 cap: L < 41.7 ft
    assert codes.aashto_standard(12.0) == 0.30


def test_jtg_takes_f1_and_f2_for_a_pier_moment():
    b = continuous_3_bridge()
    f = modal_basis(b).frequencies_hz
    values = codes.effect_code_values(b, output_points(b), axles=2)
    assert values["midspan_2_moment"]["jtg_frequency_hz"] == pytest.approx(f[0], rel=1e-12)
    assert values["support_1_moment"]["jtg_frequency_hz"] == pytest.approx(f[1], rel=1e-12)
    assert values["support_1_reaction"]["jtg_frequency_hz"] == pytest.approx(f[0], rel=1e-12)
    assert values["midspan_2_moment"]["JTG D60-2015"] == pytest.approx(
        0.1767 * math.log(f[0]) - 0.0157, rel=1e-12)
    assert codes.jtg_d60(4.0) == pytest.approx(0.229258, abs=1e-6)
    assert codes.jtg_d60(1.0) == 0.05 and codes.jtg_d60(20.0) == 0.45


def test_axle_count_of_every_vehicle():
    assert codes.axle_count(h20_44()) == 2
    assert codes.axle_count(SprungMass(mass=1e4, stiffness=1e6)) == 1
    assert codes.axle_count(hs20_44()) == 3
    assert codes.axle_count(vehicle_preset("eu-5-axle")) == 5
    quarter = PlanarVehicle(bodies=(Body(mass=1e4, pitch_inertia=1e4, axles=(
        Axle(position=0.0, mass=500.0, suspension_stiffness=1e6, suspension_damping=1e4,
             tyre_stiffness=2e6),)),))
    assert codes.axle_count(quarter) == 1
    assert codes.csa_s6(codes.axle_count(hs20_44())) == 0.25


def exact_fundamental_hz(spans, ei, m):
    """Lowest root of the exact frequency equation of a continuous beam pinned at
    every support: the rotational dynamic stiffness of each span (deflections
    fixed at its ends), S_aa = lam (cosh sin - sinh cos) / (1 - cosh cos),
    S_ab = lam (sinh - sin) / (1 - cosh cos), assembled over the support rotations;
    det = 0 (the first sign change that is a root, not a pole)."""
    def matrix(omega):
        k = np.zeros((len(spans) + 1,) * 2)
        for i, length in enumerate(spans):
            lam = length * (omega**2 * m / ei) ** 0.25
            d = 1.0 - math.cosh(lam) * math.cos(lam)
            saa = lam * (math.cosh(lam) * math.sin(lam) - math.sinh(lam) * math.cos(lam)) / d
            sab = lam * (math.sinh(lam) - math.sin(lam)) / d
            k[np.ix_([i, i + 1], [i, i + 1])] += ei / length * np.array([[saa, sab],
                                                                          [sab, saa]])
        return k

    def smallest_eig(omega):
        w = np.linalg.eigvalsh(matrix(omega))
        return w[np.argmin(np.abs(w))]

    grid = np.linspace(1.0, 60.0, 6000)
    vals = [smallest_eig(w) for w in grid]
    for a, b, fa, fb in zip(grid, grid[1:], vals, vals[1:]):
        if fa * fb < 0 and abs(fa) + abs(fb) < 1e-2 * np.abs(matrix(a)).max():
            return scipy.optimize.brentq(smallest_eig, a, b, xtol=1e-12) / (2 * math.pi)
    raise AssertionError("no root")


def test_first_frequency_of_continuous_3_is_the_exact_three_span_root():
    b = continuous_3_bridge()
    exact = exact_fundamental_hz(b.span_lengths, b.flexural_rigidity, b.mass_per_length)
    # the two-span check of the same equation: lambda L = pi (each span simple)
    two = exact_fundamental_hz((20.0, 20.0), 1e10, 1e4)
    assert two == pytest.approx((math.pi / 20.0) ** 2 * math.sqrt(1e6) / (2 * math.pi),
                                rel=1e-9)
    # 2 m Hermite elements: the first frequency converges like h^4 (error ~1e-6)
    assert codes.first_frequency_hz(b) == pytest.approx(exact, rel=1e-5)
    assert codes.first_frequency_hz(teesta_bridge()) == teesta_bridge().first_frequency_hz
