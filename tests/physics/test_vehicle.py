"""Vehicle matrices against an independent energy derivation and hand values."""
import numpy as np
import pytest

from vbi_cosim.core.params import GRAVITY, HalfCar
from vbi_cosim.core.presets import h20_44
from vbi_cosim.core.vehicle import half_car_matrices, static_axle_loads, vehicle_model


def potential_energy(v: HalfCar, u):
    """V = 1/2 sum k_si d_i^2 + 1/2 sum k_ti y_ti^2 with the notes' deflections."""
    ys, th, y1, y2 = u
    d1 = ys + v.front_axle_distance * th - y1
    d2 = ys - v.rear_axle_distance * th - y2
    return 0.5 * (v.front_suspension_stiffness * d1**2 + v.rear_suspension_stiffness * d2**2
                  + v.front_tyre_stiffness * y1**2 + v.rear_tyre_stiffness * y2**2)


def test_stiffness_is_the_hessian_of_the_potential_energy():
    v = h20_44()
    _, _, k = half_car_matrices(v)
    h = 1e-3
    hess = np.zeros((4, 4))
    for i in range(4):
        for j in range(4):
            e_i, e_j = np.eye(4)[i] * h, np.eye(4)[j] * h
            hess[i, j] = (potential_energy(v, e_i + e_j) - potential_energy(v, e_i - e_j)
                          - potential_energy(v, -e_i + e_j) + potential_energy(v, -e_i - e_j)) \
                / (4 * h * h)
    np.testing.assert_allclose(k, hess, rtol=1e-9)


def test_matrices_match_the_notes_hand_values():
    v = h20_44()
    m, c, k = half_car_matrices(v)
    a1, a2 = 3.8, 1.5
    assert k[0, 1] == pytest.approx(232e3 * a1 - 746e3 * a2)
    assert k[1, 2] == pytest.approx(-232e3 * a1) and k[1, 3] == pytest.approx(746e3 * a2)
    assert k[2, 2] == pytest.approx(232e3 + 1.57e6) and k[3, 3] == pytest.approx(746e3 + 3.14e6)
    assert c[1, 1] == pytest.approx(50e3 * a1**2 + 70e3 * a2**2)
    assert c[2, 2] == pytest.approx(50e3)                   # no tyre damping
    np.testing.assert_array_equal(np.diag(m), [17000, 90000, 600, 1000])
    for a in (m, c, k):
        np.testing.assert_array_equal(a, a.T)
    assert np.all(np.linalg.eigvalsh(k) > 0)


def test_static_axle_loads_of_table_1():
    w = static_axle_loads(h20_44())
    assert w[0] == pytest.approx(53.09e3, abs=5) and w[1] == pytest.approx(129.38e3, abs=5)
    assert w.sum() == pytest.approx((17000 + 600 + 1000) * GRAVITY)
    body = static_axle_loads(h20_44(), sprung_only=True)
    assert body.sum() == pytest.approx(17000 * GRAVITY)
    assert body[0] * 3.8 == pytest.approx(body[1] * 1.5)    # moment balance about the CG


def test_static_equilibrium_on_a_rigid_road_is_the_origin():
    """With y_c = 0 the load is zero, so u = 0 and F = W."""
    model = vehicle_model(h20_44())
    f = model.contact_forces(np.zeros(4), np.zeros(4), np.zeros(2), np.zeros(2))
    np.testing.assert_array_equal(f, model.static_loads)
    # a uniform road lift y_c = h lifts the whole car rigidly: K u = S k_t h
    h = 0.01
    u = np.linalg.solve(model.stiffness, model.selection() @ (model.contact_stiffness * h))
    np.testing.assert_allclose(u, [h, 0, h, h], atol=1e-12)
