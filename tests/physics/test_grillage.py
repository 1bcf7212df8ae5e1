"""The girder-and-slab grillage against closed forms and limits: the line beam of the
summed section (rigid strips, no torsion), Courbon's rigid-section distribution,
the rigid-section torsional frequency, independent girders without strips, the
symmetry of a symmetric deck, statics (the girder moments of a section add up to
the beam moment, the bearings carry the load) and a direct FE solve."""
import math
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core import grillage
from vbi_cosim.core.grillage import deck_effects, deck_modes, girder_lines
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.params import Bridge, Girder, Girders
from vbi_cosim.core.presets import teesta_deck_bridge

L, EI, M = 30.0, 2.0e10, 8000.0


def plain_deck(spans=(L,), elements=20, modes=12, **kw):
    """A deck of 5 girders 2.5 m apart; ``kw`` are ``Girders`` fields."""
    section = dict(count=5, spacing=2.5, flexural_rigidity=EI, mass_per_length=M,
                   slab_flexural_rigidity=2.0e7)
    section.update(kw)
    return Girder(spans=spans, girders=Girders(**section), elements=elements, modes=modes)


def beam_omega(k, ei=EI, m=M, length=L):
    return (k * math.pi / length) ** 2 * math.sqrt(ei / m)


def effect(effects, g, name, what):
    return effects.keys.index((f"girder_{g}_{name}", what))


def mirror(modes):
    """(n_dof,) index of each DOF's mirror image about y = 0 and the sign a
    symmetric field takes there (w, w_x keep theirs, w_y = dw/dy flips)."""
    mesh = modes.mesh
    n, nx = mesh.y.size, mesh.n_x
    g, j, kind = np.meshgrid(np.arange(n), np.arange(nx), np.arange(3), indexing="ij")
    image = mesh.dof(n - 1 - g, j, kind).ravel()
    sign = np.where(kind.ravel() == 2, -1.0, 1.0)
    order = mesh.dof(g, j, kind).ravel()
    out_i, out_s = np.empty_like(image), np.empty_like(sign)
    out_i[order], out_s[order] = image, sign
    return out_i, out_s


def test_rigid_strips_no_torsion_is_the_line_beam_of_the_summed_section():
    deck = plain_deck(slab_flexural_rigidity=1e17, modes=8)
    modes = deck_modes(deck)
    # rigid section: bending and rigid twist of each beam mode share its frequency
    # (no torsional stiffness or inertia), so each closed-form value appears twice
    expected = np.repeat([beam_omega(k) for k in (1, 2, 3, 4)], 2)
    assert np.allclose(modes.omega, expected, rtol=2e-4)       # FE vs closed form
    line = modal_basis(Bridge(span=L, flexural_rigidity=5 * EI, mass_per_length=5 * M,
                              elements=20, modes=4))
    assert np.allclose(modes.omega, np.repeat(line.omega, 2), rtol=1e-5)
    eff = deck_effects(modes)
    g = eff.influence(np.array(L / 2), np.array(0.0))
    summed = L**3 / (48 * 5 * EI)                        # P L^3 / (48 n EI), P = 1 N
    for k in range(1, 6):
        assert g[effect(eff, k, "midspan_1", "deflection")] == pytest.approx(-summed, rel=2e-5)
        assert g[effect(eff, k, "midspan_1", "moment")] == pytest.approx(L / 4 / 5, rel=2e-5)


def test_rigid_strips_distribute_an_eccentric_load_as_courbon():
    deck = plain_deck(slab_flexural_rigidity=1e17)
    eff = deck_effects(deck_modes(deck))
    ys = girder_lines(deck)
    e = 3.1
    g = eff.influence(np.array(L / 2), np.array(e))
    for k, y in enumerate(ys, start=1):
        share = 1 / 5 + e * y / np.sum(ys**2)             # Courbon's rigid section
        assert g[effect(eff, k, "midspan_1", "moment")] == pytest.approx(share * L / 4, rel=3e-5)
        assert g[effect(eff, k, "midspan_1", "deflection")] == pytest.approx(
            -share * L**3 / (48 * EI), rel=3e-5)


def test_rigid_section_torsional_frequency():
    gj, im = 4.0e8, 3000.0
    deck = plain_deck(slab_flexural_rigidity=1e17, torsional_rigidity=gj,
                      torsional_inertia=im, modes=2, elements=40)
    ys = girder_lines(deck)
    k = math.pi / L
    # w = theta(x) y across a rigid section, theta = sin(pi x / L): bending of every
    # girder with amplitude y_g plus St-Venant torsion of each girder
    omega_t = math.sqrt((k**4 * EI * np.sum(ys**2) + k**2 * 5 * gj)
                        / (M * np.sum(ys**2) + 5 * im))
    omegas = deck_modes(deck).omega
    assert min(abs(omegas - omega_t)) / omega_t < 1e-4
    assert min(abs(omegas - beam_omega(1))) / beam_omega(1) < 1e-4


def test_without_strips_a_load_on_a_girder_line_loads_that_girder_only():
    deck = plain_deck(slab_flexural_rigidity=0.0, torsional_rigidity=1e8,
                      torsional_inertia=500.0, twist_fixed_at_supports=True)
    modes = deck_modes(deck)
    eff = deck_effects(modes)
    y3 = girder_lines(deck)[2]
    for x in (L / 2, 0.37 * L):
        g = eff.influence(np.array(x), np.array(y3))
        a = x                          # a <= L/2: midspan deflection and moment
        w = a * (3 * L**2 - 4 * a**2) / (48 * EI)
        for k in range(1, 6):
            d = g[effect(eff, k, "midspan_1", "deflection")]
            m = g[effect(eff, k, "midspan_1", "moment")]
            if k == 3:
                assert d == pytest.approx(-w, rel=1e-9)
                assert m == pytest.approx(a / 2, rel=1e-9)
            else:
                assert abs(d) < 1e-12 * w and abs(m) < 1e-9 * L
    # and every mode that moves the girder-3 line moves no other girder
    w = modes.nodal[0::3].reshape(5, -1, modes.n_modes)
    on3 = np.abs(w[2]).max(axis=0) > 1e-6 * np.abs(w).max()
    assert on3.any()
    assert np.abs(w[[0, 1, 3, 4]][:, :, on3]).max() < 1e-9 * np.abs(w).max()


def test_symmetric_load_excites_no_antisymmetric_mode():
    modes = deck_modes(teesta_deck_bridge(elements=20))
    image, sign = mirror(modes)
    phi = modes.nodal
    symmetric = np.all(np.isclose(phi[image] * sign[:, None], phi, atol=1e-9 * abs(phi).max()),
                       axis=0)
    antisymmetric = np.all(np.isclose(phi[image] * sign[:, None], -phi,
                                      atol=1e-9 * abs(phi).max()), axis=0)
    assert np.all(symmetric ^ antisymmetric)            # every mode is one or the other
    assert antisymmetric.sum() >= 5 and symmetric.sum() >= 5
    x = np.linspace(0.0, 50.0, 101)
    on_axis = np.abs(modes.lane_shapes(x, 0.0)).max(axis=0)
    assert on_axis[antisymmetric].max() < 1e-8 * on_axis.max()
    assert on_axis[symmetric].min() > 1e-4 * on_axis.max()


def test_second_mode_of_the_five_girder_deck_is_torsional_and_close_to_the_first():
    modes = deck_modes(teesta_deck_bridge(elements=20))
    mid = modes.mesh.n_x // 2
    w1, w2 = modes.girder_deflections(mid)[:, :2].T
    assert np.allclose(w1, w1[0], rtol=1e-6)            # bending: the section translates
    assert w2[0] * w2[-1] < 0 and abs(w2[2]) < 1e-9 * abs(w2).max()   # twist
    f1, f2 = modes.frequencies_hz[:2]
    assert f1 == pytest.approx(beam_omega(1, 6.96e10, 6818.5, 50.0) / (2 * math.pi), rel=1e-5)
    assert 1.0 < f2 / f1 < 1.1


def test_modes_are_mass_normalised_over_the_whole_model():
    deck = plain_deck(torsional_inertia=2000.0, torsional_rigidity=1e8,
                      slab_torsional_rigidity=1e7, transverse_every=2)
    modes = deck_modes(deck)
    _, m = grillage.assemble(deck)
    assert np.allclose(modes.nodal.T @ m @ modes.nodal, np.eye(modes.n_modes), atol=1e-10)


def test_statics_of_a_section_and_of_the_bearings():
    """The girder moments at midspan add up to the beam moment of the load, and the
    bearings carry it, wherever the load stands on the deck (equilibrium)."""
    deck = teesta_deck_bridge(elements=20)
    eff = deck_effects(deck_modes(deck))
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 50, 30)
    y = rng.uniform(-4.8, 4.8, 30)
    g = eff.influence(x, y)
    moments = sum(g[:, effect(eff, k, "midspan_1", "moment")] for k in range(1, 6))
    beam_moment = np.where(x <= 25, x / 2, (50 - x) / 2)
    assert np.allclose(moments, beam_moment, rtol=1e-9, atol=1e-9)
    reactions = sum(g[:, effect(eff, k, f"support_{j}", "reaction")]
                    for k in range(1, 6) for j in (0, 1))
    assert np.allclose(reactions, 1.0, rtol=1e-9)


def test_influence_lines_equal_a_direct_static_solve():
    deck = teesta_deck_bridge(elements=20)
    modes = deck_modes(deck)
    eff = deck_effects(modes)
    k, _ = grillage.assemble(deck)
    mesh = modes.mesh
    free = np.setdiff1d(np.arange(mesh.n_dof), mesh.supported)
    for x, y in ((12.3, 1.7), (25.0, -3.0), (40.1, 4.844)):
        dofs, weights = grillage.lane_weights(mesh, np.array(x), np.array(y))
        f = np.zeros(mesh.n_dof)
        np.add.at(f, dofs, -weights)                    # 1 N down at (x, y)
        u = np.zeros(mesh.n_dof)
        u[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
        g = eff.influence(np.array(x), np.array(y))
        mid = mesh.n_x // 2
        for kk in range(5):
            assert g[effect(eff, kk + 1, "midspan_1", "deflection")] == pytest.approx(
                u[mesh.dof(kk, mid, 0)], rel=1e-9)
        assert g[effect(eff, 1, "support_0", "reaction")] == pytest.approx(
            float(k[mesh.dof(0, 0, 0)] @ u - f[mesh.dof(0, 0, 0)]), rel=1e-9)


def test_all_modes_sum_to_the_static_flexibility():
    """With every mode kept, sum_n E_n phi_n(x, y) / omega_n^2 is the influence line
    (away from the elements next to a moment's section or a bearing, where the
    load's own term acts)."""
    deck = plain_deck(count=3, elements=6, torsional_rigidity=1e8,
                      torsional_inertia=1000.0, slab_torsional_rigidity=1e6,
                      modes=1)
    mesh = grillage.deck_mesh(deck)
    n_free = mesh.n_dof - mesh.supported.size
    modes = deck_modes(replace(deck, modes=n_free))
    assert modes.n_modes == n_free          # every DOF has mass: all modes
    eff = deck_effects(modes)
    x = np.array([6.3, 7.9, 21.4, 23.0])
    y = np.array([-2.5, -0.7, 1.9, 2.5])
    modal = (modes.lane_shapes(x, y) / modes.omega**2) @ eff.modal.T
    assert np.allclose(-modal, eff.influence(x, y), rtol=1e-8, atol=1e-12)


def test_lane_shapes_on_a_girder_line_and_their_slopes():
    modes = deck_modes(teesta_deck_bridge(elements=20))
    y2 = girder_lines(modes.bridge)[1]
    x = np.linspace(0.0, 50.0, 7)
    mesh = modes.mesh
    nodal = modes.nodal[mesh.dof(1, np.arange(mesh.n_x)[:, None], np.array([0, 1]))]
    from vbi_cosim.core import beam
    own = beam.hermite_interpolate(nodal.reshape(-1, modes.n_modes), x, 50.0, mesh.n_x - 1,
                                   mesh.x)
    assert np.allclose(modes.lane_shapes(x, y2), own, atol=1e-14)
    xs = np.array([7.3, 18.1, 33.7])
    h = 1e-5
    fd = (modes.lane_shapes(xs + h, 1.1) - modes.lane_shapes(xs - h, 1.1)) / (2 * h)
    assert np.allclose(modes.lane_slopes(xs, 1.1), fd, rtol=1e-5, atol=1e-9)
    assert np.all(modes.lane_shapes(np.array([-1.0, 51.0]), 0.5) == 0.0)


def test_continuous_deck_statics():
    deck = plain_deck(spans=(20.0, 25.0), elements=18, slab_flexural_rigidity=3e7,
                      torsional_rigidity=1e8)
    eff = deck_effects(deck_modes(deck))
    g = eff.influence(np.array([10.0, 31.0]), np.array([1.2, -4.0]))
    reactions = sum(g[:, effect(eff, k, f"support_{j}", "reaction")]
                    for k in range(1, 6) for j in (0, 1, 2))
    assert np.allclose(reactions, 1.0, rtol=1e-9)
    # rigid strips: every girder carries a fifth of a load on the axis; the pier
    # moment of a two-span beam under a unit load at a in span 1 (three-moment eq.)
    rigid = deck_effects(deck_modes(plain_deck(spans=(20.0, 25.0), elements=18,
                                               slab_flexural_rigidity=1e17)))
    a, l1, l2 = 10.0, 20.0, 25.0
    pier = -a * (l1**2 - a**2) / l1 / (2 * (l1 + l2))
    gp = rigid.influence(np.array(a), np.array(0.0))
    for k in range(1, 6):
        assert gp[effect(rigid, k, "support_1", "moment")] == pytest.approx(pier / 5, rel=1e-5)


@pytest.mark.parametrize("field, value", [("count", 1), ("spacing", 0.0),
                                          ("torsional_rigidity", -1.0),
                                          ("transverse_every", 0)])
def test_bad_section_names_the_field(field, value):
    with pytest.raises(ValueError, match=f"Girders.{field}"):
        replace(plain_deck().girders, **{field: value})


@pytest.mark.parametrize("change, message", [
    (dict(elements=21), "Bridge.elements = 21"),
    (dict(lanes=({"y": 5.5},)), r"Bridge.lanes\[0\].y = 5.5"),
    (dict(flexural_rigidity=1e10), "leave flexural_rigidity"),
    (dict(end_supports="fixed"), "pinned bearings"),
    (dict(condense_rotations=True), "Bridge.condense_rotations = True")])
def test_bad_deck_bridge_names_the_field(change, message):
    with pytest.raises(ValueError, match=message):
        replace(plain_deck(), **change)


def test_lanes_need_a_deck():
    with pytest.raises(ValueError, match="Bridge.lanes"):
        Girder(spans=(30.0,), flexural_rigidity=EI, mass_per_length=M, lanes=({"y": 1.0},))


def test_lane_outside_the_outer_girders_is_refused():
    modes = deck_modes(plain_deck())
    with pytest.raises(ValueError, match="lane y = 6"):
        modes.lane_shapes(np.array([3.0]), 6.0)


def test_frequencies_converge_at_the_orders_of_their_elements():
    """Under mesh refinement the bending mode converges like h^4 (Hermite girders),
    the torsional mode like h^2 (linear torsion elements, strips on the node lines)."""
    base = teesta_deck_bridge(modes=2)
    f = np.array([deck_modes(replace(base, elements=n)).frequencies_hz
                  for n in (10, 20, 40, 80)])
    d = np.abs(np.diff(f, axis=0))
    bending = math.log2(d[0, 0] / d[1, 0])
    torsion = math.log2(d[1, 1] / d[2, 1])
    assert 3.5 < bending < 4.5
    assert 1.6 < torsion < 2.3
