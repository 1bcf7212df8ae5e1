"""The general planar vehicle against independent energy derivations, hand statics
and the half-car it generalises."""
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg

from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import axle_summary
from vbi_cosim.core.monolithic import simulate_vbi
from vbi_cosim.core.params import GRAVITY, Axle, Body, PlanarVehicle, Road, Run, Scenario
from vbi_cosim.core.presets import eu_5_axle, h20_44, hs20_44, teesta, teesta_bridge
from vbi_cosim.core.vehicle import (constraint_matrix, planar_matrices, static_axle_loads,
                               vehicle_model)


def three_axle_rigid() -> PlanarVehicle:
    """A rigid truck: steer axle and a tandem (numbers of a test, not a preset)."""
    return PlanarVehicle(bodies=(Body(mass=20000.0, pitch_inertia=1.2e5, axles=(
        Axle(3.5, 700.0, 4e5, 1.0e4, 1.75e6, 2e3),
        Axle(-1.0, 1100.0, 1e6, 2.0e4, 3.5e6, 4e3),
        Axle(-2.3, 1000.0, 9e5, 1.5e4, 3.4e6, 3e3))),))


def articulated(trailer_axles=1) -> PlanarVehicle:
    """A tractor (2 axles) and a semitrailer (1 or 3 axles), test numbers."""
    tractor = Body(mass=4500.0, pitch_inertia=1.0e4, axles=(
        Axle(1.7, 600.0, 3e5, 5e3, 1.2e6, 1e3),
        Axle(-2.5, 1000.0, 1.5e6, 1.2e4, 3.8e6, 2e3)))
    axles = {1: (Axle(-4.0, 1200.0, 1.8e6, 1.4e4, 4.0e6),),
             3: (Axle(-3.0, 800.0, 1.0e6, 1.0e4, 3.5e6),
                 Axle(-4.3, 800.0, 1.1e6, 1.0e4, 3.5e6),
                 Axle(-5.6, 800.0, 1.2e6, 1.0e4, 3.5e6))}[trailer_axles]
    trailer = Body(mass=24000.0, pitch_inertia=2.0e5, axles=axles)
    return PlanarVehicle(bodies=(tractor, trailer), pin_tractor=-2.0, pin_trailer=4.5)


def elongations(v: PlanarVehicle, z):
    """Suspension elongations from the unconstrained DOFs
    z = [y_1, th_1, (y_2, th_2), y_t..], written out axle by axle."""
    out, i = [], 0
    nb = len(v.bodies)
    for k, body in enumerate(v.bodies):
        for axle in body.axles:
            out.append(z[2 * k] + axle.position * z[2 * k + 1] - z[2 * nb + i])
            i += 1
    return np.array(out)


def unconstrained(v: PlanarVehicle, zr):
    """z from the vehicle's DOFs: the pin gives y_2 = y_1 + d_p th_1 - e_p th_2."""
    if len(v.bodies) == 1:
        return np.asarray(zr, dtype=float)
    y1, th1, th2 = zr[:3]
    y2 = y1 + v.pin_tractor * th1 - v.pin_trailer * th2
    return np.concatenate([[y1, th1, y2, th2], zr[3:]])


def spring_energy(v: PlanarVehicle, zr, suspension: str, tyre: str, free=False):
    """1/2 sum s_i e_i^2 + 1/2 sum t_i y_ti^2 over the axles, with the axle fields
    ``suspension`` and ``tyre`` as s_i and t_i; ``free``: zr are already the
    unconstrained DOFs (no pin constraint)."""
    z = np.asarray(zr) if free else unconstrained(v, zr)
    e = elongations(v, z)
    hops = z[2 * len(v.bodies):]
    return 0.5 * sum(getattr(a, suspension) * e[i] ** 2 + getattr(a, tyre) * hops[i] ** 2
                     for i, a in enumerate(v.axles))


def potential(v: PlanarVehicle, zr):
    """V = 1/2 sum k_s e^2 + 1/2 sum k_t y_t^2."""
    return spring_energy(v, zr, "suspension_stiffness", "tyre_stiffness")


def dissipation(v: PlanarVehicle, zr_rate):
    """D = 1/2 sum c_s e'^2 + 1/2 sum c_t y_t'^2."""
    return spring_energy(v, zr_rate, "suspension_damping", "tyre_damping")


def kinetic(v: PlanarVehicle, zr_rate):
    z = unconstrained(v, zr_rate)           # the constraint is linear: rates alike
    nb = len(v.bodies)
    t = sum(0.5 * b.mass * z[2 * k] ** 2 + 0.5 * b.pitch_inertia * z[2 * k + 1] ** 2
            for k, b in enumerate(v.bodies))
    return t + sum(0.5 * a.mass * z[2 * nb + i] ** 2 for i, a in enumerate(v.axles))


def hessian(f, n, h=1e-3):
    out = np.zeros((n, n))
    eye = np.eye(n) * h
    for i in range(n):
        for j in range(n):
            out[i, j] = (f(eye[i] + eye[j]) - f(eye[i] - eye[j]) - f(-eye[i] + eye[j])
                         + f(-eye[i] - eye[j])) / (4 * h * h)
    return out


@pytest.mark.parametrize("make", [three_axle_rigid, lambda: articulated(1),
                                  lambda: articulated(3), hs20_44, eu_5_axle])
def test_stiffness_and_mass_are_the_hessians_of_the_energies(make):
    v = make()
    m, c, k = planar_matrices(v)
    n = v.n_dof
    assert m.shape == (n, n)
    np.testing.assert_allclose(k, hessian(lambda z: potential(v, z), n), rtol=1e-9,
                               atol=1e-6)
    # the damping matrix is the Hessian of the dissipation function, same pattern
    np.testing.assert_allclose(c, hessian(lambda z: dissipation(v, z), n), rtol=1e-9,
                               atol=1e-6)
    np.testing.assert_allclose(m, hessian(lambda z: kinetic(v, z), n), rtol=1e-9,
                               atol=1e-9)
    for a in (m, c, k):
        np.testing.assert_array_equal(a, a.T)
    assert np.all(np.linalg.eigvalsh(k) > 0) and np.all(np.linalg.eigvalsh(m) > 0)


def hand_half_car() -> PlanarVehicle:
    """The H20-44 numbers of the paper's Table 1 typed in as a planar vehicle."""
    return PlanarVehicle(bodies=(Body(mass=17000.0, pitch_inertia=90000.0, axles=(
        Axle(position=3.8, mass=600.0, suspension_stiffness=232e3,
             suspension_damping=50e3, tyre_stiffness=1.57e6),
        Axle(position=-1.5, mass=1000.0, suspension_stiffness=746e3,
             suspension_damping=70e3, tyre_stiffness=3.14e6))),))


def test_two_axle_frequencies_are_the_half_cars():
    """Natural frequencies of the general model and of the notes' half-car matrix."""
    car = h20_44()
    a1, a2 = car.front_axle_distance, car.rear_axle_distance
    ks1, ks2 = car.front_suspension_stiffness, car.rear_suspension_stiffness
    kt1, kt2 = car.front_tyre_stiffness, car.rear_tyre_stiffness
    k_notes = np.array([
        [ks1 + ks2, ks1 * a1 - ks2 * a2, -ks1, -ks2],
        [ks1 * a1 - ks2 * a2, ks1 * a1**2 + ks2 * a2**2, -ks1 * a1, ks2 * a2],
        [-ks1, -ks1 * a1, ks1 + kt1, 0.0],
        [-ks2, ks2 * a2, 0.0, ks2 + kt2]])
    m_notes = np.diag([17000.0, 90000.0, 600.0, 1000.0])
    expected = np.sqrt(scipy.linalg.eigh(k_notes, m_notes, eigvals_only=True))
    m, _, k = planar_matrices(hand_half_car())
    got = np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True))
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    # body bounce and pitch near 1-2 Hz, axle hops near 10 Hz: a truck, not a typo
    assert 0.5 < expected[0] / (2 * np.pi) < 3 and 5 < expected[-1] / (2 * np.pi) < 20


def test_half_car_crossing_equals_the_general_vehicle_to_round_off():
    """The existing half-car and the same data as a PlanarVehicle, over a rough
    deck: every array of the results agrees to 1e-12 of its largest value."""
    s = replace(teesta(), road=Road(road_class="A-B", seed=3, approach=20.0))
    a = simulate_vbi(crossing(s))
    b = simulate_vbi(crossing(replace(s, vehicle=hand_half_car())))
    assert list(a.keys()) == list(b.keys())
    for name in a.keys():
        scale = np.max(np.abs(a[name]))
        assert np.max(np.abs(a[name] - b[name])) <= 1e-12 * scale, name
    np.testing.assert_allclose(b.info["static_axle_loads"], a.info["static_axle_loads"],
                               rtol=1e-14)


def test_static_loads_of_a_determinate_articulated_truck_by_hand():
    v = articulated(1)
    tractor, trailer = v.bodies
    # trailer: pin at e_p = 4.5, axle at -4.0; moments about the axle
    pin = trailer.mass * 4.0 / 8.5
    w3 = trailer.mass * 4.5 / 8.5 + trailer.axles[0].mass
    # tractor: its weight at 0 and the pin load at d_p = -2.0; axles at 1.7, -2.5
    w1 = (tractor.mass * 2.5 + pin * 0.5) / 4.2 + tractor.axles[0].mass
    w2 = (tractor.mass * 1.7 + pin * 3.7) / 4.2 + tractor.axles[1].mass
    np.testing.assert_allclose(static_axle_loads(v), GRAVITY * np.array([w1, w2, w3]),
                               rtol=1e-13)
    # the same numbers from the spring system under gravity (the indeterminate path)
    t = constraint_matrix(v)
    _, _, k = planar_matrices(v)
    g = np.zeros(t.shape[0])
    g[[0, 2]] = [-tractor.mass * GRAVITY, -trailer.mass * GRAVITY]
    g[4:] = [-a.mass * GRAVITY for a in v.axles]
    u = np.linalg.solve(k, t.T @ g)
    kt = np.array([a.tyre_stiffness for a in v.axles])
    np.testing.assert_allclose(-kt * u[3:], static_axle_loads(v), rtol=1e-10)


def test_static_loads_of_a_tandem_on_equal_springs_by_hand():
    """Three identical axles under one body (indeterminate): the body rests on
    equal series springs k_e = k_s k_t / (k_s + k_t), so R_i = k_e (delta + theta x_i)
    with sum R_i = m g and sum R_i x_i = 0; then W_i = R_i + m_t g."""
    axle = dict(mass=900.0, suspension_stiffness=1e6, suspension_damping=1e4,
                tyre_stiffness=3.5e6)
    x = np.array([3.0, -1.0, -2.3])
    body = Body(mass=18000.0, pitch_inertia=1e5,
                axles=tuple(Axle(position=p, **axle) for p in x))
    v = PlanarVehicle(bodies=(body,))
    ke = 1e6 * 3.5e6 / 4.5e6
    a = np.array([[3 * ke, ke * x.sum()], [ke * x.sum(), ke * (x**2).sum()]])
    delta, theta = np.linalg.solve(a, [18000.0 * GRAVITY, 0.0])
    expected = ke * (delta + theta * x) + 900.0 * GRAVITY
    np.testing.assert_allclose(static_axle_loads(v), expected, rtol=1e-12)
    assert static_axle_loads(v).sum() == pytest.approx((18000 + 2700) * GRAVITY,
                                                       rel=1e-13)


def test_pin_carries_a_vertical_force_and_no_moment():
    """Each free-vibration mode of the articulated truck, put back into the
    unconstrained equations (K_f - omega^2 M_f) T phi, leaves only a vertical pin
    force: -P on y_1 and -P d_p on theta_1 (the tractor), +P on y_2 and +P e_p on
    theta_2 (the trailer), nothing on the axles: no moment is transmitted."""
    v = articulated(3)
    m, _, k = planar_matrices(v)
    t = constraint_matrix(v)
    mf = np.diag([b.mass if j == 0 else b.pitch_inertia for b in v.bodies for j in (0, 1)]
                 + [a.mass for a in v.axles])
    kf = k_full(v)
    lam, phi = scipy.linalg.eigh(k, m)
    for w2, mode in zip(lam, phi.T):
        res = (kf - w2 * mf) @ (t @ mode)
        scale = np.max(np.abs(kf @ (t @ mode)))
        p = res[2]
        np.testing.assert_allclose(res[0], -p, atol=1e-9 * scale)
        np.testing.assert_allclose(res[1], -p * v.pin_tractor, atol=1e-9 * scale)
        np.testing.assert_allclose(res[3], p * v.pin_trailer, atol=1e-9 * scale)
        np.testing.assert_allclose(res[4:], 0.0, atol=1e-9 * scale)


def k_full(v: PlanarVehicle):
    """Stiffness of the unconstrained DOFs, as the Hessian of the energy."""
    return hessian(lambda z: spring_energy(v, z, "suspension_stiffness", "tyre_stiffness",
                                           free=True),
                   2 * len(v.bodies) + len(v.axles))


def test_static_equilibrium_of_each_body_with_the_pin_force():
    """Indeterminate trailer (tridem): the loads from the spring solution balance
    each body with one vertical pin force P and no pin moment."""
    v = articulated(3)
    tractor, trailer = v.bodies
    w = static_axle_loads(v) / GRAVITY                  # [kg]
    sprung = w - np.array([a.mass for a in v.axles])    # suspension forces [kg]
    s1, s2 = sprung[:2], sprung[2:]
    p = trailer.mass - s2.sum()                         # trailer vertical balance
    d1 = np.array([a.position for a in tractor.axles])
    d2 = np.array([a.position for a in trailer.axles])
    assert p > 0
    # trailer moments about its centre of mass: the pin force at e_p and the axles
    assert p * v.pin_trailer + s2 @ d2 == pytest.approx(0.0, abs=1e-9 * trailer.mass)
    # tractor: vertical and moment balance with the pin load P at d_p (pushing down)
    assert s1.sum() == pytest.approx(tractor.mass + p, rel=1e-12)
    assert s1 @ d1 - p * v.pin_tractor == pytest.approx(0.0, abs=1e-9 * tractor.mass)


def test_articulated_free_vibration_conserves_energy():
    """Undamped, on a rigid road: the Newmark average-acceleration step conserves
    1/2 v'Mv + 1/2 u'Ku of a linear system exactly; here with the reduced matrices
    that carry the pin."""
    from vbi_cosim.core.newmark import LinearNewmark, NewmarkCoefficients
    v = articulated(3)
    m, _, k = planar_matrices(v)
    nm = LinearNewmark(m, np.zeros_like(m), k, NewmarkCoefficients(1e-3, 0.25, 0.5))
    u0 = np.linspace(0.01, -0.02, v.n_dof)
    state = nm.initial_state(u0, np.zeros(v.n_dof), np.zeros(v.n_dof))
    e0 = 0.5 * u0 @ k @ u0
    for _ in range(200):
        state = nm.step(state, np.zeros(v.n_dof))
        e = 0.5 * state.v @ m @ state.v + 0.5 * state.u @ k @ state.u
        assert e == pytest.approx(e0, rel=1e-10)
    assert np.max(np.abs(state.u - u0)) > 1e-3          # it did move


def test_axle_summary_and_wheel_names_of_a_three_axle_truck():
    v = three_axle_rigid()
    s = Scenario(teesta_bridge(), v, Road(road_class="A-B", seed=1, approach=20.0),
                 Run(speed=20.0, time_step=2e-3))
    r = simulate_vbi(crossing(s))
    model = vehicle_model(v)
    assert model.wheel_names == ("axle1", "axle2", "axle3")
    rows = axle_summary(r)
    assert [row["offset_m"] for row in rows] == pytest.approx([0.0, 4.5, 5.8])
    for row, w, name in zip(rows, model.static_loads, model.wheel_names):
        fmax = float(np.max(r[f"{name}_force"]))
        assert row["static_load_n"] == w and row["max_contact_force_n"] == fmax
        assert row["contact_force_increase"] == pytest.approx(fmax / w - 1.0)
        assert row["lift_off"] is bool(np.min(r[f"{name}_force"]) <= 0)
    assert "y_t3" in r and r["axle3_force"].shape == r.t.shape


@pytest.mark.parametrize("bad, match", [
    (dict(bodies=()), "bodies"),
    (dict(bodies=(Body(1e4, 1e4, (Axle(1.0, 500.0, 1e5, 0.0, 1e6),)),)), "two axles"),
    (dict(bodies=(three_axle_rigid().bodies[0],) * 3), "bodies"),
    (dict(pin_tractor=1.0), "pin"),
])
def test_bad_planar_vehicles_are_refused(bad, match):
    base = dict(bodies=three_axle_rigid().bodies)
    base.update(bad)
    with pytest.raises(ValueError, match=match):
        PlanarVehicle(**base)


def test_axles_out_of_order_or_bad_values_are_refused():
    with pytest.raises(ValueError, match="front to rear"):
        Body(1e4, 1e4, (Axle(-1.0, 500.0, 1e5, 0.0, 1e6), Axle(1.0, 500.0, 1e5, 0.0, 1e6)))
    with pytest.raises(ValueError, match="Axle.mass"):
        Axle(1.0, -5.0, 1e5, 0.0, 1e6)
    with pytest.raises(ValueError, match="pin_trailer"):
        PlanarVehicle(bodies=articulated(1).bodies, pin_tractor=-2.0)


def test_quarter_car_is_the_two_dof_oscillator():
    """One body on one axle: bounce and hop, frequencies of the 2-DOF chain
    m_s y_s'' + k_s (y_s - y_t) = 0, m_t y_t'' + k_s (y_t - y_s) + k_t y_t = 0."""
    ms, mt, ks, kt = 4000.0, 500.0, 4e5, 1.75e6
    v = PlanarVehicle(bodies=(Body(ms, 1.0, (Axle(0.0, mt, ks, 0.0, kt),)),))
    m, c, k = planar_matrices(v)
    assert v.n_dof == 2 and vehicle_model(v).dof_names == ("y_s", "y_t1")
    # det(K - w^2 M) = 0: ms mt w^4 - (ms (ks + kt) + mt ks) w^2 + ks kt = 0
    a, b, cc = ms * mt, -(ms * (ks + kt) + mt * ks), ks * kt
    w2 = np.sort([(-b - np.sqrt(b * b - 4 * a * cc)) / (2 * a),
                  (-b + np.sqrt(b * b - 4 * a * cc)) / (2 * a)])
    np.testing.assert_allclose(scipy.linalg.eigh(k, m, eigvals_only=True), w2, rtol=1e-12)
    assert static_axle_loads(v) == pytest.approx([(ms + mt) * GRAVITY], rel=1e-15)
    with pytest.raises(ValueError, match="quarter-car"):
        PlanarVehicle(bodies=(Body(ms, 1.0, (Axle(0.5, mt, ks, 0.0, kt),)),))
