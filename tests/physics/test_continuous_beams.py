"""Beam bridges beyond one simple span: continuous girders, fixed ends, haunches.

Every reference is derived here: the characteristic equations of the uniform
Euler-Bernoulli beam (roots by brentq), and for the haunched girder an FE model of
the same girder assembled in this file on a much finer mesh.
"""
import dataclasses
import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from vbi_cosim.core import beam
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.params import Bridge, Girder, Segment

EI, M = 2.0e10, 1.0e4          # N m^2, kg/m


def roots(f, brackets):
    return np.array([brentq(f, a, b, xtol=1e-14) for a, b in brackets])


def two_span_lambdas():
    """Two equal pinned spans L: the antisymmetric modes are those of one simple
    span, sin(lam L) = 0 -> lam L = n pi; the symmetric ones have zero slope over
    the pier, i.e. a pinned-clamped span: tan(lam L) = tanh(lam L)."""
    sym = roots(lambda z: math.tan(z) - math.tanh(z), [(3.5, 4.5), (6.5, 7.5)])
    return np.sort(np.concatenate([[math.pi, 2 * math.pi], sym]))


def fixed_fixed_lambdas():
    """Clamped-clamped: cos(lam L) cosh(lam L) = 1."""
    return roots(lambda z: math.cos(z) * math.cosh(z) - 1.0,
                 [(4.0, 5.0), (7.5, 8.2), (10.5, 11.5)])


def lam_l(bridge, length):
    omega = modal_basis(bridge).omega
    return np.sqrt(omega / math.sqrt(EI / M)) * length


def test_closed_form_roots_are_the_textbook_values():
    np.testing.assert_allclose(two_span_lambdas(), [math.pi, 3.9266, 2 * math.pi, 7.0686],
                               atol=1e-4)
    np.testing.assert_allclose(fixed_fixed_lambdas(), [4.7300, 7.8532, 10.9956], atol=1e-4)


def test_two_equal_spans_frequencies_and_mesh_convergence_order():
    L = 25.0
    exact = two_span_lambdas()
    errors = []
    for ne in (8, 16, 32):
        b = Girder(spans=(L, L), flexural_rigidity=EI, mass_per_length=M, elements=ne,
                   modes=4)
        errors.append(np.abs(lam_l(b, L) / exact - 1))
    np.testing.assert_allclose(lam_l(Girder(spans=(L, L), flexural_rigidity=EI,
                                            mass_per_length=M, elements=40, modes=4), L),
                               exact, rtol=1e-5)
    errors = np.array(errors)
    rates = np.log2(errors[:-1] / errors[1:])
    # lambda ~ omega^(1/2) ~ (eigenvalue)^(1/4): the O(h^4) eigenvalue error of cubic
    # Hermite elements with consistent mass shows as O(h^4) in lambda too
    assert np.all((rates > 3.7) & (rates < 4.3)), rates


def test_fixed_fixed_span_frequencies_and_order():
    L = 30.0
    exact = fixed_fixed_lambdas()
    errors = []
    for ne in (8, 16, 32):
        b = Girder(span=L, flexural_rigidity=EI, mass_per_length=M, elements=ne, modes=3,
                   end_supports="fixed")
        errors.append(np.abs(lam_l(b, L) / exact - 1))
    errors = np.array(errors)
    assert errors[-1].max() < 1e-5
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((rates > 3.7) & (rates < 4.3)), rates


def test_pinned_fixed_span_is_the_symmetric_two_span_mode():
    """A propped cantilever has tan = tanh: lam L = 3.9266, 7.0686."""
    L = 20.0
    b = Girder(span=L, flexural_rigidity=EI, mass_per_length=M, elements=40, modes=2,
               end_supports=("pinned", "fixed"))
    np.testing.assert_allclose(lam_l(b, L), two_span_lambdas()[[1, 3]], rtol=1e-6)


def haunched():
    """Three spans 20 + 28 + 20 m, EI and m per span, haunches 4 m either side of
    each pier with twice the stiffness and 1.3 times the mass."""
    return dict(spans=(20.0, 28.0, 20.0), flexural_rigidity=(EI, 1.2 * EI, EI),
                mass_per_length=M,
                segments=({"from": 16.0, "to": 24.0, "flexural_rigidity": 2 * EI,
                           "mass_per_length": 1.3 * M},
                          {"from": 44.0, "to": 52.0, "flexural_rigidity": 2 * EI,
                           "mass_per_length": 1.3 * M}))


def reference_fe(n_per_metre: int, modes: int):
    """The haunched girder on a fine uniform mesh (nodes every 1/n m, so at every
    support and haunch end), assembled here from the textbook Hermite element."""
    length = 68.0
    ne = int(length * n_per_metre)
    h = length / ne
    x_mid = (np.arange(ne) + 0.5) * h
    ei = np.where(x_mid < 20.0, EI, np.where(x_mid < 48.0, 1.2 * EI, EI))
    m = np.full(ne, M)
    haunch = ((x_mid > 16.0) & (x_mid < 24.0)) | ((x_mid > 44.0) & (x_mid < 52.0))
    ei[haunch], m[haunch] = 2 * EI, 1.3 * M
    n = 2 * (ne + 1)
    K, Mm = np.zeros((n, n)), np.zeros((n, n))
    k0 = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    m0 = np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                   [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]) * h / 420
    for e in range(ne):
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += ei[e] * k0
        Mm[s, s] += m[e] * m0
    fixed = [2 * round(xs / h) for xs in (0.0, 20.0, 48.0, 68.0)]
    free = np.setdiff1d(np.arange(n), fixed)
    # the inverse problem M v = mu K v (mu = 1 / omega^2): its largest eigenvalues
    # are accurate to round-off relative to themselves, where K v = omega^2 M v on a
    # fine mesh loses eps * omega_max^2 / omega_1^2 (~1e-6 here)
    nf = free.size
    mu = scipy.linalg.eigh(Mm[np.ix_(free, free)], K[np.ix_(free, free)],
                           eigvals_only=True, subset_by_index=[nf - modes, nf - 1])
    return np.sort(1.0 / np.sqrt(mu))


def test_haunched_girder_against_fine_mesh_fe_with_convergence():
    reference = reference_fe(8, 6)                       # 544 elements
    errors = []
    for ne in (17, 34, 68):
        b = Girder(**haunched(), elements=ne, modes=6)
        mesh = beam.mesh(b)
        for xb in (16.0, 20.0, 24.0, 44.0, 48.0, 52.0):   # nodes at haunch ends, piers
            assert np.min(np.abs(mesh.nodes - xb)) < 1e-9
        errors.append(np.abs(modal_basis(b).omega / reference - 1))
    errors = np.array(errors)
    assert errors[-1].max() < 2e-5, errors[-1]
    rates = np.log2(errors[1] / errors[2])                # asymptotic: O(h^4)
    assert np.all((rates > 3.7) & (rates < 4.3)), rates


def test_single_span_keeps_the_uniform_mesh_and_numbers():
    """`span` alone, or `spans` of one, is today's simply supported beam: the same
    matrices, the same basis (the uniform-mesh evaluation)."""
    old = Bridge(50.0, 6.96e10, 6818.5)
    new = Girder(spans=(50.0,), flexural_rigidity=6.96e10, mass_per_length=6818.5)
    assert new.span == 50.0 and new.is_simple and old.is_simple
    # a Bridge keeps exactly its fields (its TOML, its FMU parameters)
    assert [f.name for f in dataclasses.fields(old)] == [
        "span", "flexural_rigidity", "mass_per_length", "damping_ratio", "elements",
        "modes", "condense_rotations"]
    assert replace(new, span=40.0, spans=()).span == 40.0
    assert replace(Girder(span=50.0, flexural_rigidity=EI, mass_per_length=M),
                   span=40.0).span_lengths == (40.0,)
    a, b = modal_basis(old), modal_basis(new)
    assert a.nodes is None and b.nodes is None
    np.testing.assert_array_equal(a.omega, b.omega)
    np.testing.assert_array_equal(a.nodal, b.nodal)
    np.testing.assert_array_equal(beam.free_dofs(beam.mesh(old)), beam.simply_supported_dofs(40))


def test_modes_of_a_continuous_girder_vanish_at_every_support():
    b = Girder(spans=(30.0, 40.0, 30.0), flexural_rigidity=EI, mass_per_length=M,
               elements=50, modes=8)
    basis = modal_basis(b)
    np.testing.assert_allclose(basis.shapes(np.array(b.supports)), 0.0, atol=1e-14)
    mesh = beam.mesh(b)
    k, m = beam.assemble_mesh(mesh)
    np.testing.assert_allclose(basis.nodal.T @ m @ basis.nodal, np.eye(8), atol=1e-9)
    # the shapes are continuous with continuous slopes at the nodes between elements
    x = mesh.nodes[1:-1]
    np.testing.assert_allclose(basis.shapes(x - 1e-9), basis.shapes(x + 1e-9), atol=1e-10)
    np.testing.assert_allclose(basis.slopes(x - 1e-9), basis.slopes(x + 1e-9), atol=1e-8)


@pytest.mark.parametrize("kwargs, field", [
    (dict(spans=(30.0, -4.0)), "Bridge.spans = -4.0"),
    (dict(spans=(30.0, 40.0), span=80.0), "Bridge.span = 80.0"),
    (dict(spans=(30.0, 40.0), flexural_rigidity=(EI, EI, EI)), "Bridge.flexural_rigidity"),
    (dict(spans=(30.0, 40.0), mass_per_length=(M, -1.0)), "Bridge.mass_per_length = -1.0"),
    (dict(spans=(30.0, 40.0), end_supports="clamped"), "Bridge.end_supports = 'clamped'"),
    (dict(spans=(30.0, 40.0), segments=({"from": 10.0, "to": 5.0, "flexural_rigidity": EI,
                                         "mass_per_length": M},)), "Segment.end = 5.0"),
    (dict(spans=(30.0, 40.0), segments=({"from": 60.0, "to": 75.0, "flexural_rigidity": EI,
                                         "mass_per_length": M},)), "Bridge.segments"),
    (dict(spans=(30.0, 40.0), segments=({"from": 0.0, "to": 5.0, "EI": EI},)),
     "unknown key(s) EI"),
    (dict(spans=(30.0, 40.0), segments=(Segment(0.0, 10.0, EI, M), Segment(5.0, 12.0, EI, M))),
     "Bridge.segments"),
    (dict(spans=(30.0, 40.0), elements=3), "Bridge.elements = 3"),
    (dict(spans=(30.0, 40.0), elements=4, modes=40), "Bridge.modes = 40"),
])
def test_bad_bridge_input_names_the_field(kwargs, field):
    base = dict(flexural_rigidity=EI, mass_per_length=M)
    base.update(kwargs)
    with pytest.raises(ValueError) as info:
        Girder(**base)
    assert field in str(info.value)


def test_no_closed_form_first_frequency_for_a_continuous_girder():
    b = Girder(spans=(30.0, 40.0), flexural_rigidity=EI, mass_per_length=M)
    with pytest.raises(ValueError, match="first_frequency_hz"):
        b.first_frequency_hz
