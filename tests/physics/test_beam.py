"""Beam FE and modal basis against closed forms."""
import math

import numpy as np
import pytest

from vbi_cosim.core import beam
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.params import Bridge
from vbi_cosim.core.presets import teesta_bridge


def analytic_frequencies(b: Bridge, n):
    n = np.asarray(n)
    return (n * np.pi / b.span) ** 2 * math.sqrt(b.flexural_rigidity / b.mass_per_length) \
        / (2 * np.pi)


def test_first_three_frequencies_within_0p1_percent_default_mesh():
    b = teesta_bridge()
    f = modal_basis(b).frequencies_hz[:3]
    np.testing.assert_allclose(f, analytic_frequencies(b, [1, 2, 3]), rtol=1e-3)
    assert f[0] == pytest.approx(2.0074, abs=1e-4)          # (pi/50)^2 sqrt(EI/m) / 2 pi


@pytest.mark.parametrize("condensed", [False, True])
def test_frequency_converges_with_mesh_refinement(condensed):
    """Cubic Hermite elements: eigenvalue error O(h^4) (consistent mass); the
    condensed problem with translational mass only converges as O(h^2)."""
    errors = []
    meshes = (4, 8, 16) if not condensed else (8, 16, 32)
    for ne in meshes:
        b = Bridge(50.0, 6.96e10, 6818.5, elements=ne, modes=3, condense_rotations=condensed)
        f = modal_basis(b).frequencies_hz[2]
        errors.append(abs(f / analytic_frequencies(b, 3) - 1))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # frequency error ~ half the eigenvalue error exponent is kept: f ~ sqrt(lambda)
    expected = 2.0 if condensed else 4.0
    assert np.all(np.abs(rates - expected) < 0.3), rates


def test_mode_shapes_are_mass_normalised_sines():
    b = teesta_bridge()
    basis = modal_basis(b)
    x = np.linspace(0, b.span, 41)
    for n in range(3):
        exact = math.sqrt(2 / (b.mass_per_length * b.span)) * np.sin((n + 1) * np.pi * x / b.span)
        np.testing.assert_allclose(basis.shapes(x)[:, n], exact, atol=2e-4 * exact.max())
    assert np.all(basis.shapes(np.array([-1.0, b.span + 0.5])) == 0.0)


def test_mode_shape_between_nodes_uses_hermite_interpolation():
    """Between nodes the Hermite interpolant of sin is far closer than linear."""
    b = Bridge(50.0, 6.96e10, 6818.5, elements=10, modes=1)
    basis = modal_basis(b)
    x = np.array([2.5, 12.5, 27.5])                         # element mid-points
    exact = math.sqrt(2 / (b.mass_per_length * b.span)) * np.sin(np.pi * x / b.span)
    assert np.max(np.abs(basis.shapes(x)[:, 0] / exact - 1)) < 2e-4
    slope = math.sqrt(2 / (b.mass_per_length * b.span)) * np.pi / b.span * np.cos(np.pi * x / b.span)
    np.testing.assert_allclose(basis.slopes(x)[:, 0], slope, rtol=2e-3, atol=1e-3 * abs(slope).max())


def test_static_midspan_deflection_matches_pl3_over_48ei():
    b = teesta_bridge()
    k, _ = beam.assemble(b)
    free = beam.simply_supported_dofs(b.elements)
    p = 1.0e5
    f = np.zeros(k.shape[0])
    f[b.elements] = -p                                      # node ne/2 deflection DOF
    u = np.zeros_like(f)
    u[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
    exact = p * b.span**3 / (48 * b.flexural_rigidity)
    assert -u[b.elements] == pytest.approx(exact, rel=1e-10)  # Hermite: exact at nodes


def test_modal_static_deflection_converges_to_pl3_over_48ei():
    """The truncated modal sum: sum over odd n of 2 P L^3 / (pi^4 EI n^4)."""
    p = 1.0e5
    for modes in (1, 5, 19):
        b = Bridge(50.0, 6.96e10, 6818.5, elements=40, modes=modes)
        w = -modal_basis(b).static_deflection(np.array([25.0]), np.array([25.0]),
                                              np.array([p]))[0]
        n = np.arange(1, modes + 1, 2)
        truncated = np.sum(2 * p * b.span**3 / (np.pi**4 * b.flexural_rigidity * n**4))
        assert w == pytest.approx(truncated, rel=2e-4)
    assert w == pytest.approx(p * 50.0**3 / (48 * 6.96e10), rel=1e-4)


@pytest.mark.parametrize("uneven", [False, True])
@pytest.mark.parametrize("derivative", [False, True])
def test_a_tuple_of_points_is_the_array_path_bit_for_bit(uneven, derivative):
    """The few-point path (a tuple of floats, what a co-simulation step asks)
    equals the array path exactly: on and between nodes, at the ends, off the
    deck (zero), NaN (zero), on equal elements and on uneven nodes."""
    rng = np.random.default_rng(3)
    nodal = rng.standard_normal((2 * 13, 5))
    nodes = np.sort(np.concatenate([[0.0, 30.0], rng.uniform(0.0, 30.0, 11)])) if uneven \
        else None
    x = np.concatenate([rng.uniform(-2.0, 32.0, 300), [0.0, 30.0, -0.0, 2.5, 15.0, 30.0 + 1e-12,
                                                       -1e-300, np.nextafter(30.0, 0.0)],
                        nodes if uneven else np.linspace(0.0, 30.0, 13)])
    want = beam.hermite_interpolate(nodal, x, 30.0, 12, nodes, derivative)
    got = np.concatenate([beam.hermite_interpolate(nodal, tuple(float(v) for v in x[i:i + 3]),
                                                   30.0, 12, nodes, derivative)
                          for i in range(0, x.size, 3)])
    assert np.array_equal(got, want)
    nan = beam.hermite_interpolate(nodal, (float("nan"), 3.0), 30.0, 12, nodes, derivative)
    assert np.array_equal(nan[0], np.zeros(5)) and np.array_equal(
        nan[1], beam.hermite_interpolate(nodal, np.array([3.0]), 30.0, 12, nodes, derivative)[0])
