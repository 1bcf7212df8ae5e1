"""Unilateral tyres against an independent event-located reference: scipy's
solve_ivp with contact events, on the road before the bridge (a bump that throws
the wheels), for a quarter-car and for the half-car; and the linear solver where
no wheel lifts off."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import axle_summary, wheel_lift_off
from vbi_cosim.core.monolithic import simulate_vbi
from vbi_cosim.core.params import GRAVITY, Axle, Body, Bridge, PlanarVehicle, Road, Run, Scenario
from vbi_cosim.core.presets import h20_44, teesta
from vbi_cosim.core.road import RoadProfile
from vbi_cosim.core.unilateral import simulate_vbi_unilateral

SPEED = 20.0
APPROACH = 30.0
BUMP_AT, BUMP_LENGTH = -26.0, 0.8


def bump_profile(height: float, spacing: float = 0.005) -> RoadProfile:
    """A cosine bump on a smooth road, sampled every ``spacing`` metres."""
    x = np.arange(-80.0, 80.0, spacing)
    s = (x - BUMP_AT) / BUMP_LENGTH
    z = np.where((s > 0) & (s < 1), 0.5 * height * (1 - np.cos(2 * np.pi * s)), 0.0)
    return RoadProfile(x=x, elevation_samples=z)


def short_bridge() -> Bridge:
    return Bridge(span=10.0, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                  elements=10, modes=4)


def quarter_car() -> PlanarVehicle:
    return PlanarVehicle(bodies=(Body(4000.0, 1.0, (Axle(0.0, 500.0, 4e5, 1e4, 1.75e6),)),))


def reference(m, c, k_susp, hops, kt, w, offsets, profile, t_end, ct=None):
    """Vehicle alone on the road, DOFs from static equilibrium: M u'' + C u' +
    K_s u = f, f on hop i = k_t (r_i - y_ti) + c_t (r_i' - y_ti') on the road,
    -W_i in the air. Contact events: the tyre force F = W + k_t (r - y_t) +
    c_t (r' - y_t') reaching zero from above (lift-off); in the air min(S, F), S
    the spring part, reaching zero from below (touchdown: the gap closed and the
    tyre pushes). Returns the dense solution pieces and the events (time, wheel,
    kind)."""
    n = m.shape[0]
    minv = np.linalg.inv(m)
    ct = np.zeros_like(kt) if ct is None else ct

    def road(t):
        x = -APPROACH + SPEED * t - offsets
        return profile.elevation(x), SPEED * profile.slope(x)

    def spring_and_force(t, y):
        r, rd = road(t)
        spring = w + kt * (r - y[hops])
        return spring, spring + ct * (rd - y[n + hops])

    def indicator(t, y, active):
        spring, f = spring_and_force(t, y)
        return np.where(active, f, np.minimum(spring, f))

    def rhs(t, y, active):
        u, v = y[:n], y[n:]
        r, rd = road(t)
        f = np.zeros(n)
        f[hops] = np.where(active, kt * (r - u[hops]) + ct * (rd - v[hops]), -w)
        return np.concatenate([v, minv @ (f - c @ v - k_susp @ u)])

    active = np.ones(len(hops), dtype=bool)
    t0, y0, pieces, events = 0.0, np.zeros(2 * n), [], []
    while t0 < t_end:
        evs = []
        for i in range(len(hops)):
            def ev(t, y, act, i=i):              # solve_ivp passes args to events
                return indicator(t, y, act)[i]
            ev.terminal = True
            ev.direction = -1.0 if active[i] else 1.0
            evs.append(ev)
        sol = solve_ivp(rhs, (t0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                        max_step=1e-3, dense_output=True, events=evs, args=(active.copy(),))
        pieces.append((t0, sol.t[-1], sol.sol))
        if sol.status != 1:
            break
        hit = [i for i in range(len(hops)) if sol.t_events[i].size]
        i = min(hit, key=lambda i: sol.t_events[i][0])
        t0 = float(sol.t_events[i][0])
        y0 = sol.y_events[i][0]
        events.append((t0, i, "lift-off" if active[i] else "touchdown"))
        active = active.copy()
        active[i] = not active[i]
    return pieces, events


def sample(pieces, t):
    out = np.empty((t.size, pieces[0][2](pieces[0][0]).size))
    for k, tk in enumerate(t):
        for a, b, f in pieces:
            if a <= tk <= b:
                out[k] = f(tk)
                break
    return out


def run(vehicle, height, dt, spacing=0.005):
    s = Scenario(short_bridge(), vehicle, Road(approach=APPROACH),
                 Run(speed=SPEED, time_step=dt))
    return simulate_vbi_unilateral(crossing(s, profile=bump_profile(height, spacing)))


def half_car_hand_matrices():
    """The notes' half-car (section 2) without the tyre springs."""
    v = h20_44()
    a1, a2 = v.front_axle_distance, v.rear_axle_distance

    def pattern(k1, k2):
        return np.array([[k1 + k2, k1 * a1 - k2 * a2, -k1, -k2],
                         [k1 * a1 - k2 * a2, k1 * a1**2 + k2 * a2**2, -k1 * a1, k2 * a2],
                         [-k1, -k1 * a1, k1, 0.0],
                         [-k2, k2 * a2, 0.0, k2]])
    m = np.diag([v.body_mass, v.pitch_inertia, v.front_axle_mass, v.rear_axle_mass])
    c = pattern(v.front_suspension_damping, v.rear_suspension_damping)
    k = pattern(v.front_suspension_stiffness, v.rear_suspension_stiffness)
    kt = np.array([v.front_tyre_stiffness, v.rear_tyre_stiffness])
    w = GRAVITY * np.array([v.body_mass * a2 / (a1 + a2) + v.front_axle_mass,
                            v.body_mass * a1 / (a1 + a2) + v.rear_axle_mass])
    return m, c, k, np.array([2, 3]), kt, w, np.array([0.0, a1 + a2])


CASES = {
    "quarter-car": (quarter_car, 0.06,
                    lambda: (np.diag([4000.0, 500.0]), np.array([[1e4, -1e4], [-1e4, 1e4]]),
                             np.array([[4e5, -4e5], [-4e5, 4e5]]), np.array([1]),
                             np.array([1.75e6]), np.array([4500.0 * GRAVITY]),
                             np.array([0.0]))),
    "half-car": (h20_44, 0.12, half_car_hand_matrices),
    # a damped tyre: at lift-off the spring is still compressed (F = S + D = 0);
    # this case once chattered through substeps of 1e-9 dt and blew up
    "quarter-car, damped tyre": (
        lambda: PlanarVehicle(bodies=(Body(4000.0, 1.0, (
            Axle(0.0, 500.0, 4e5, 1e4, 1.75e6, 5e4),)),)), 0.06,
        lambda: (np.diag([4000.0, 500.0]), np.array([[1e4, -1e4], [-1e4, 1e4 + 5e4]]),
                 np.array([[4e5, -4e5], [-4e5, 4e5]]), np.array([1]),
                 np.array([1.75e6]), np.array([4500.0 * GRAVITY]), np.array([0.0]),
                 np.array([5e4]))),
}


def hand_reference(hand, height, t_end, spacing=0.005):
    """``reference`` with the hand matrices of a case (and its tyre damping, if
    any: then the hop's diagonal of C holds c_s + c_t, and the reference wants the
    suspension alone, c_t entering through the contact force)."""
    parts = hand()
    m, c, k, hops, kt, w, offsets = parts[:7]
    ct = parts[7] if len(parts) > 7 else None
    if ct is not None:
        c = c.copy()
        c[hops, hops] -= ct
    return reference(m, c, k, hops, kt, w, offsets, bump_profile(height, spacing), t_end,
                     ct=ct)


@pytest.mark.parametrize("case", list(CASES))
def test_bump_throws_the_wheels_as_the_event_located_reference(case):
    """Undamped tyres: order 2 in dt. A damped tyre takes the road rate
    c_t v dr/dx, piecewise constant between the samples of the road, which the
    Newmark step samples at the grid times: that input error, not the contact,
    bounds the accuracy, so that case is checked on a finer road to 2e-3 without
    an order."""
    make, height, hand = CASES[case]
    damped = len(hand()) > 7
    spacing = 0.0013 if damped else 0.005
    t_end = (APPROACH - 2.0 - 5.3) / SPEED          # every wheel still on the road
    pieces, ref_events = hand_reference(hand, height, t_end, spacing)
    assert any(kind == "lift-off" for _, _, kind in ref_events)
    errors = []
    for dt in ((5e-4, 2.5e-4) if damped else (1e-3, 5e-4)):
        r = run(make(), height, dt, spacing)
        on = r.t <= t_end
        ref = sample(pieces, r.t[on])
        names = r.info["wheel_names"]
        body = r["y_s"][on]
        hops = np.column_stack([r[f"y_t{i + 1}"][on] for i in range(len(names))])
        ref_hops = ref[:, hand()[3]]
        scale = np.max(np.abs(ref_hops))
        errors.append(max(np.max(np.abs(hops - ref_hops)),
                          np.max(np.abs(body - ref[:, 0]))) / scale)
        got = [(t, names.index(w), k) for t, w, k in r.info["contact_events"] if t <= t_end]
        assert [(i, k) for _, i, k in got] == [(i, k) for _, i, k in ref_events]
        # the located instants: within 0.04 dt of the reference's (measured: at
        # most 0.027 dt); an event put at the end of its step misses by 0.05-0.75 dt
        for (t1, _, k), (t2, _, _) in zip(got, ref_events):
            assert abs(t1 - t2) < 0.04 * dt, (k, t1, t2, (t1 - t2) / dt)
        # an airborne wheel pushes nothing, a wheel on the road never pulls
        for w in names:
            f = r[f"{w}_force"]
            assert np.all(f >= 0.0) and np.all(f[r[f"{w}_contact"] == 0.0] == 0.0)
        assert r.info["lift_offs"] == sum(k == "lift-off" for _, _, k in got) > 0
    if damped:
        assert errors[1] < 2e-3, errors
        return
    assert errors[1] < 5e-3
    rate = np.log2(errors[0] / errors[1])
    assert 1.7 < rate < 2.5, (errors, rate)


def test_without_lift_off_it_is_the_linear_solver():
    s = replace(teesta(), road=Road(road_class="A-B", seed=1, approach=20.0))
    c = crossing(s)
    a, b = simulate_vbi(c), simulate_vbi_unilateral(c)
    assert b.info["lift_offs"] == 0 and not b.info["wheel_lift_off"]
    for name in a.keys():
        scale = np.max(np.abs(a[name]))
        assert np.max(np.abs(a[name] - b[name])) <= 1e-9 * scale, name


def test_rough_deck_lift_off_is_reported_and_forces_stay_non_negative():
    s = replace(teesta(), road=Road(road_class="D-E", seed=1, approach=20.0))
    c = crossing(s)
    lin, uni = simulate_vbi(c), simulate_vbi_unilateral(c)
    assert np.min(lin.front_force) < 0.0                  # the linear tyre pulls
    assert np.min(uni.front_force) == 0.0 and uni.info["lift_offs"] > 0
    assert uni.info["wheel_lift_off"] and wheel_lift_off(uni)["front"] is not None
    assert any(row["lift_off"] for row in axle_summary(uni))


def test_five_axle_truck_with_tyre_damping_on_a_rough_deck():
    """Many switches, some at the end of a step (a zero-length rest of the step
    once broke the run): finite results, forces never negative, every lift-off
    followed by a touchdown or the end of the run."""
    from vbi_cosim.core.params import KMH
    from vbi_cosim.core.presets import eu_5_axle
    s = replace(teesta(), vehicle=eu_5_axle(), road=Road(road_class="D-E", seed=2),
                run=Run(speed=100 * KMH))
    r = simulate_vbi_unilateral(crossing(s))
    assert np.all(np.isfinite(r.midspan_displacement)) and r.info["lift_offs"] > 20
    for i, w in enumerate(r.info["wheel_names"]):
        assert np.min(r[f"{w}_force"]) >= 0.0
        kinds = [k for _, name, k in r.info["contact_events"] if name == w]
        assert all(a != b for a, b in zip(kinds, kinds[1:]))   # they alternate
        assert not kinds or kinds[0] == "lift-off"


def test_the_monolithic_solver_honours_run_contact():
    from vbi_cosim.solvers import solve
    s = replace(teesta(), road=Road(road_class="D-E", seed=1, approach=20.0))
    uni = solve(s)                                   # unilateral is the default
    assert uni.info["contact"] == "unilateral" and uni.info["lift_offs"] > 0
    assert np.min(uni.front_force) >= 0.0
    lin = solve(replace(s, run=replace(s.run, contact="linear")))
    assert lin.info["contact"] == "linear" and np.min(lin.front_force) < 0.0
    moving = solve(replace(s, run=replace(s.run, vbi=False)))   # no tyre: ignored
    assert "contact" not in moving.info
    with pytest.raises(ValueError, match="Run.contact = 'sticky'"):
        replace(s.run, contact="sticky")
    with pytest.raises(ValueError, match="unexpected options"):
        solve(s, contact="linear")


def test_the_linear_march_up_to_the_first_pull_changes_nothing():
    """The solver's shortcut (linear march until a linear tyre would pull, event
    located steps from there) against the event-located run from t = 0: the
    same events and states to round-off, on a run with many lift-offs."""
    from vbi_cosim.core.monolithic import integrate_vbi
    from vbi_cosim.core.unilateral import integrate_vbi_unilateral
    s = replace(teesta(), road=Road(road_class="D-E", seed=1, approach=20.0),
                run=Run(speed=22.0, time_step=2e-3))
    c = crossing(s)
    full = integrate_vbi_unilateral(c)
    fast = integrate_vbi_unilateral(c, linear=integrate_vbi(c))
    assert full.lift_offs > 0 and len(fast.events) == len(full.events)
    for (t1, w1, k1), (t2, w2, k2) in zip(full.events, fast.events):
        assert (w1, k1) == (w2, k2) and abs(t1 - t2) < 1e-9
    scale = np.max(np.abs(full.z), axis=0) + 1e-30
    assert np.max(np.abs(fast.z - full.z) / scale) < 1e-8
    assert np.array_equal(fast.active, full.active)


def test_a_switch_at_a_step_boundary_takes_no_vanishing_substep():
    """Damped tyre, road samples on the grid (5 mm at 20 m/s and dt = 0.25 ms):
    the lift-off falls on a step boundary. Substeps of ~1e-9 dt once amplified
    round-off (a Newmark step divides by h^2) and threw the axle metres high."""
    make, height, hand = CASES["quarter-car, damped tyre"]
    t_end = 0.4
    pieces, _ = hand_reference(hand, height, t_end)
    r = run(make(), height, 2.5e-4)
    on = r.t <= t_end
    ref = sample(pieces, r.t[on])
    assert np.max(np.abs(r.y_t1[on])) < 1.1 * np.max(np.abs(ref[:, 1]))
    assert np.max(np.abs(r.y_t1[on] - ref[:, 1])) < 0.03 * np.max(np.abs(ref[:, 1]))
    assert r.info["lift_offs"] == 1


def test_linear_operators_of_another_road_give_the_same_run():
    """The step operators depend on the kinematics, not on the road: a lifting D-E
    crossing re-run with the operators built for another seed's road is the run
    with its own operators, bit for bit."""
    from vbi_cosim.core.coupled import coupled_constant_matrices, operator_chunks

    base = teesta()
    mine, other = (crossing(replace(base, road=replace(base.road, road_class="D-E",
                                                        seed=seed)))
                   for seed in (5, 6))
    shared = list(operator_chunks(other, *coupled_constant_matrices(other)))
    a = simulate_vbi_unilateral(mine)
    b = simulate_vbi_unilateral(mine, chunks=shared)
    assert a.info["lift_offs"] > 0 and b.info["contact_events"] == a.info["contact_events"]
    for name in a.arrays:
        assert np.array_equal(a[name], b[name]), name
