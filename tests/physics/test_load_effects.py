"""Load effects: static influence lines against the three-moment equation, the
static correction (mode acceleration) against the plain modal sum, and a moving
constant force on a two-span beam against an independent series solution with the
exact continuous-beam modes (derived here), integrated by scipy's DOP853."""
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from vbi_cosim.core import crossing as crossing_mod
from vbi_cosim.core.load_effects import (effect_arrays, governing_impact_factor, load_effects,
                                    output_points, point_summary, with_load_effects)
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.monolithic import simulate_moving_loads, static_crossing, simulate_vbi
from vbi_cosim.core.params import KMH, Bridge, Girder, Road, Run, Scenario
from vbi_cosim.core.presets import h20_44

EI, M = 2.0e10, 1.0e4


def effects_of(bridge):
    return load_effects(bridge, modal_basis(bridge))


def column(effects, name, effect):
    return effects.keys.index((name, effect))


def three_moment_support_moment(x, l1, l2):
    """Moment over the pier of a two-span beam (spans l1, l2, constant EI) under a
    unit downward force at x. Clapeyron: M_A l1 + 2 M_B (l1 + l2) + M_C l2 =
    -P a (l1^2 - a^2) / l1 (load in span 1 at a from A) or -P b (l2^2 - b^2) / l2
    (load in span 2 at b from C), with M_A = M_C = 0."""
    x = np.asarray(x, dtype=float)
    a, b = x, l1 + l2 - x
    rhs = np.where(x <= l1, -a * (l1**2 - a**2) / l1, -b * (l2**2 - b**2) / l2)
    return np.where((x < 0) | (x > l1 + l2), 0.0, rhs / (2 * (l1 + l2)))


def test_support_moment_influence_line_is_the_three_moment_equation():
    l1, l2 = 30.0, 40.0
    effects = effects_of(Girder(spans=(l1, l2), flexural_rigidity=EI, mass_per_length=M,
                                elements=35, modes=4))
    x = np.linspace(-3.0, 73.0, 1531)                 # also inside elements and off deck
    g = effects.influence(x)[:, column(effects, "support_1", "moment")]
    exact = three_moment_support_moment(x, l1, l2)
    np.testing.assert_allclose(g, exact, atol=1e-10 * np.abs(exact).max())
    assert exact.min() == pytest.approx(g.min(), rel=1e-9)


def test_static_deflection_reactions_and_moments_of_two_equal_spans():
    """P at the middle of span 1 of two equal spans L: deflection under the load
    23 P L^3 / (1536 EI); reactions 13/32, 22/32, -3/32 P; pier moment -3PL/32;
    moment under the load 13 P L / 64."""
    L = 20.0
    effects = effects_of(Girder(spans=(L, L), flexural_rigidity=EI, mass_per_length=M))
    g = dict(zip(effects.keys, effects.influence(np.array([L / 2]))[0]))
    assert g[("midspan_1", "deflection")] == pytest.approx(-23 * L**3 / (1536 * EI), rel=1e-12)
    assert g[("support_0", "reaction")] == pytest.approx(13 / 32, rel=1e-12)
    assert g[("support_1", "reaction")] == pytest.approx(22 / 32, rel=1e-12)
    assert g[("support_2", "reaction")] == pytest.approx(-3 / 32, rel=1e-12)
    assert g[("support_1", "moment")] == pytest.approx(-3 * L / 32, rel=1e-12)
    assert g[("midspan_1", "moment")] == pytest.approx(13 * L / 64, rel=1e-12)


def test_fixed_end_moment_and_simple_span_midspan_moment():
    L = 24.0
    fixed = effects_of(Girder(span=L, flexural_rigidity=EI, mass_per_length=M,
                              end_supports="fixed", elements=24))
    a = 6.0                                          # clamped-clamped: M_A = -P a b^2 / L^2
    g = dict(zip(fixed.keys, fixed.influence(np.array([a]))[0]))
    assert g[("support_0", "moment")] == pytest.approx(-a * (L - a) ** 2 / L**2, rel=1e-10)
    assert g[("support_1", "moment")] == pytest.approx(-a**2 * (L - a) / L**2, rel=1e-10)
    simple = effects_of(Bridge(span=L, flexural_rigidity=EI, mass_per_length=M))
    x = np.linspace(0.0, L, 97)
    g = simple.influence(x)[:, column(simple, "midspan_1", "moment")]
    np.testing.assert_allclose(g, np.minimum(x, L - x) / 2, atol=1e-12 * L)


def test_odd_mesh_of_a_single_span_is_refused_for_load_effects():
    b = Bridge(span=20.0, flexural_rigidity=EI, mass_per_length=M, elements=41)
    with pytest.raises(ValueError, match="midspan_1 at x = 10 m is not a node"):
        effects_of(b)


def quasi_static_errors(modes):
    """Relative errors of the governing quasi-static extremes (q_n = p_n / omega_n^2)
    of a unit force crossing continuous-3 like spans, plain modal sum and with the
    static correction, against the exact FE static effect."""
    b = Girder(spans=(30.0, 40.0, 30.0), flexural_rigidity=EI, mass_per_length=M,
               elements=50, modes=modes)
    basis = modal_basis(b)
    effects = load_effects(b, basis)
    x = np.linspace(-5.0, 105.0, 2201)[:, None]
    f = np.ones_like(x)
    q = -np.einsum("tin,ti->tn", basis.shapes(x), f) / basis.omega**2
    exact = effects.static(x, f)
    out = {}
    for corrected in (False, True):
        values = effects.response(q, x, f, corrected=corrected)
        for key in (("midspan_2", "moment"), ("support_1", "moment"),
                    ("midspan_2", "deflection")):
            j = effects.keys.index(key)
            s = exact[:, j]
            gov_min = abs(s.min()) > abs(s.max())
            ref = s.min() if gov_min else s.max()
            got = values[:, j].min() if gov_min else values[:, j].max()
            out[key + (corrected,)] = abs(got / ref - 1)
    return out


def test_static_correction_makes_the_quasi_static_moment_exact():
    """Plain modal sums of moments converge like 1/N (a kink under a point load);
    the mode-acceleration moment is the FE static moment for any N."""
    table = {n: quasi_static_errors(n) for n in (4, 10, 20, 40)}
    for n, errors in table.items():
        for key in (("midspan_2", "moment"), ("support_1", "moment"),
                    ("midspan_2", "deflection")):
            assert errors[key + (True,)] < 1e-10, (n, key)
    # default 10 modes: the plain sum misses the midspan moment by > 10 %, the
    # corrected one is exact (the 0.5 % requirement with a wide margin)
    assert table[10][("midspan_2", "moment", False)] > 0.1
    assert table[10][("support_1", "moment", False)] > 0.01
    mid = [table[n][("midspan_2", "moment", False)] for n in (10, 20, 40)]
    assert mid[0] > mid[1] > mid[2]
    # deflections converge far faster than moments even without the correction
    assert table[20][("midspan_2", "deflection", False)] < 0.1 * table[20][("midspan_2", "moment", False)]


# --- moving constant forces on two equal spans: independent series solution ---

def exact_two_span_modes(L, count):
    """Exact modes of two equal pinned spans L (EI, m constant), sorted by
    frequency: antisymmetric sin(n pi x / L) (lam L = n pi) and symmetric
    (tan lam L = tanh lam L) phi(s) = sin(lam s) - sin(lam L)/sinh(lam L) sinh(lam s)
    on each span, s measured from its outer end. Returns (lam, phi(x), phi''(x))."""
    lams = [n * math.pi / L for n in range(1, count + 1)]
    for k in range(count):
        lo, hi = (k + 1) * math.pi + 0.1, (k + 1) * math.pi + math.pi / 2 - 1e-9
        lams.append(brentq(lambda z: math.tan(z) - math.tanh(z), lo, hi, xtol=1e-15) / L)
    lams = sorted(lams)[:count]

    def make(lam):
        antisym = abs(math.sin(lam * L)) < 1e-9
        c = 0.0 if antisym else math.sin(lam * L) / math.sinh(lam * L)

        def raw(x, d2=False):
            x = np.asarray(x, dtype=float)
            s = x if antisym else np.where(x <= L, x, 2 * L - x)   # mirror: symmetric
            if d2:
                v = -lam**2 * (np.sin(lam * s) + c * np.sinh(lam * s))
            else:
                v = np.sin(lam * s) - c * np.sinh(lam * s)
            return np.where((x >= 0) & (x <= 2 * L), v, 0.0)
        g, w = np.polynomial.legendre.leggauss(40)
        xs = np.concatenate([0.5 * L * (g + 1), L + 0.5 * L * (g + 1)])
        ws = np.concatenate([0.5 * L * w, 0.5 * L * w])
        norm = math.sqrt(M * np.sum(ws * raw(xs) ** 2))
        return (lambda x: raw(x) / norm), (lambda x: raw(x, True) / norm)
    shapes = [make(lam) for lam in lams]
    return np.array(lams), shapes


def test_exact_two_span_modes_satisfy_the_pier_conditions():
    L = 25.0
    lams, shapes = exact_two_span_modes(L, 6)
    np.testing.assert_allclose(lams * L, [math.pi, 3.92660231, 2 * math.pi, 7.06858275,
                                          3 * math.pi, 10.21017612], rtol=1e-8)
    for phi, d2 in shapes:
        assert abs(phi(np.array([L]))[0]) < 1e-12
        h = 1e-6                                            # slope and curvature continuous
        left = (phi(np.array([L])) - phi(np.array([L - h]))) / h
        right = (phi(np.array([L + h])) - phi(np.array([L]))) / h
        curvature = abs(d2(np.linspace(0, 2 * L, 101))).max()
        assert abs(left - right)[0] < 2 * h * curvature
        assert abs(d2(np.array([L - 1e-9]))[0] - d2(np.array([L + 1e-9]))[0]) < 1e-6 * abs(d2(np.array([L / 2]))).max() + 1e-9


def two_span_midspan_deflection(x, L):
    """w at the middle of span 1 (up positive) of two equal spans L under a unit
    downward force at x: the simple span's deflection plus that of the pier moment
    M_B (EI w'' = M_B s / L on span 1 gives w(L/2) = -M_B L^2 / (16 EI))."""
    x = np.asarray(x, dtype=float)
    a = np.clip(x, 0.0, L)
    h = L / 2
    simple = np.where(a >= h, (L - a) * h * (L**2 - (L - a) ** 2 - h**2),
                      a * (L - h) * (L**2 - a**2 - (L - h) ** 2)) / (6 * L * EI)
    simple = np.where(x <= L, simple, 0.0)
    w = -simple - three_moment_support_moment(x, L, L) * L**2 / (16 * EI)
    return np.where((x < 0) | (x > 2 * L), 0.0, w)


def series_solution(L, positions_fn, loads, t, n_modes, zeta):
    """Modal superposition with the exact modes: q_n'' + 2 zeta omega_n q_n' +
    omega_n^2 q_n = -sum_i phi_n(x_i(t)) W_i, from rest, DOP853 to 1e-11; midspan-1 deflection and
    the pier moment by mode acceleration with the exact static pier moment
    (three-moment equation) and EI phi_n'' for the dynamic remainder."""
    lams, shapes = exact_two_span_modes(L, n_modes)
    omega = lams**2 * math.sqrt(EI / M)

    def modal_load(tt):
        x = positions_fn(tt)
        return -np.array([sum(W * phi(np.array([xi]))[0] for W, xi in zip(loads, x))
                          for phi, _ in shapes])

    def rhs(tt, y):
        q, qd = y[:n_modes], y[n_modes:]
        return np.concatenate([qd, modal_load(tt) - 2 * zeta * omega * qd - omega**2 * q])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(2 * n_modes), method="DOP853",
                    t_eval=t, rtol=1e-11, atol=1e-14, max_step=2e-3)
    q = sol.y[:n_modes].T
    p = np.array([modal_load(tt) for tt in t])
    mid = np.array([phi(np.array([L / 2]))[0] for phi, _ in shapes])
    curv = np.array([d2(np.array([L]))[0] for _, d2 in shapes])
    x = np.array([positions_fn(tt) for tt in t])
    static_pier = sum(W * three_moment_support_moment(x[:, i], L, L)
                      for i, W in enumerate(loads))
    static_mid = sum(W * two_span_midspan_deflection(x[:, i], L) for i, W in enumerate(loads))
    remainder = q - p / omega**2
    return static_mid + remainder @ mid, static_pier + remainder @ (EI * curv), q @ mid


def test_moving_constant_axle_loads_on_two_spans_against_series_solution():
    L = 20.0
    bridge = Girder(spans=(L, L), flexural_rigidity=EI, mass_per_length=M, elements=40,
                    modes=8, damping_ratio=0.02)
    scenario = Scenario(bridge=bridge, vehicle=h20_44(), road=Road(approach=2.0),
                        run=Run(speed=90 * KMH, vbi=False, time_step=5e-4))
    c = crossing_mod.crossing(scenario)
    effects = load_effects(bridge, c.basis)
    result = with_load_effects(simulate_moving_loads(c), effects)
    loads = c.vehicle.static_loads
    offsets = c.vehicle.axle_offset
    v = scenario.run.speed
    mid_ref, pier_ref, plain_ref = series_solution(L, lambda tt: -2.0 + v * tt - offsets,
                                                   loads, c.t, n_modes=8, zeta=0.02)
    mid = result["midspan_1_deflection"]
    pier = result["support_1_moment"]
    # the FE modes (40 elements) and Newmark (dt = 0.5 ms) against the exact modes
    # and DOP853. Damped (2 %): undamped, the free vibration of mode 8 (100 Hz) that
    # the loads excite where they enter the deck would drift in phase by Newmark's
    # period error (omega dt)^2 / 12 = 0.8 % over ~180 periods, which says nothing
    # about the load effects
    # (observed at dt = 0.5 ms: 6e-5 and 5e-4 of the peaks; both O(dt^2): 2.3e-4,
    # 5.7e-5, 1.4e-5 and 1.7e-3, 4.8e-4, 1.1e-4 at dt = 1, 0.5, 0.25 ms)
    assert np.max(np.abs(mid - mid_ref)) < 1e-3 * np.max(np.abs(mid_ref))
    assert np.max(np.abs(pier - pier_ref)) < 1e-3 * np.max(np.abs(pier_ref))
    # the plain 8-mode deflection sums agree too
    plain = result["q"] @ c.basis.shapes(np.array([L / 2]))[0]
    assert np.max(np.abs(plain - plain_ref)) < 1e-3 * np.max(np.abs(plain_ref))


def test_point_summary_and_governing_sign():
    bridge = Girder(spans=(20.0, 20.0), flexural_rigidity=EI, mass_per_length=M,
                    elements=40, modes=8)
    scenario = Scenario(bridge=bridge, vehicle=h20_44(), road=Road(approach=10.0),
                        run=Run(speed=80 * KMH))
    c = crossing_mod.crossing(scenario)
    effects = load_effects(bridge, c.basis)
    dyn = effect_arrays(effects, simulate_vbi(c))
    sta = effect_arrays(effects, static_crossing(c))
    summary = point_summary(effects, dyn, sta)
    assert set(summary) == {p.name for p in output_points(bridge)}
    pier = summary["support_1"]["moment"]
    assert pier["static_min"] < 0 and abs(pier["static_min"]) > abs(pier["static_max"])
    assert pier["impact_factor"] == pytest.approx(pier["min"] / pier["static_min"] - 1)
    mid = summary["midspan_1"]["moment"]
    assert mid["impact_factor"] == pytest.approx(mid["max"] / mid["static_max"] - 1)
    defl = summary["midspan_1"]["deflection"]
    assert defl["impact_factor"] == pytest.approx(defl["min"] / defl["static_min"] - 1)
    # the quasi-static crossing's corrected effects are the exact FE static effects
    positions = np.column_stack([c.positions[:, i] for i in range(2)])
    exact = effects.static(positions, np.broadcast_to(c.vehicle.static_loads, positions.shape))
    j = effects.keys.index(("support_1", "moment"))
    np.testing.assert_allclose(sta["support_1_moment"], exact[:, j], rtol=1e-12,
                               atol=1e-9 * np.abs(exact[:, j]).max())
    assert governing_impact_factor(np.array([-2.0, 1.0]), np.array([-1.0, 0.5])) == 1.0


def test_crossing_load_effects_adds_arrays_and_leaves_the_rest():
    from vbi_cosim.core.load_effects import crossing_load_effects
    from vbi_cosim.core.presets import continuous_3
    scenario = replace(continuous_3(), road=Road("A-B", seed=2, approach=10.0))
    c = crossing_mod.crossing(scenario)
    run, static = simulate_vbi(c), static_crossing(c)
    dyn, sta, points = crossing_load_effects(c, run, static)
    for name in run.keys():
        assert np.array_equal(dyn[name], run[name])
    assert dyn.units["support_1_moment"] == "N m" and dyn.units["support_0_reaction"] == "N"
    assert set(points) == {"midspan_1", "midspan_2", "midspan_3", "support_0",
                           "support_1", "support_2", "support_3"}
    assert points["midspan_2"]["x_m"] == 50.0
    # the static reactions of the static axle loads sum to their weight when both
    # axles are on the deck
    total = sum(sta[f"support_{j}_reaction"] for j in range(4))
    on = np.all((c.positions >= 0) & (c.positions <= 100.0), axis=1)
    np.testing.assert_allclose(total[on], c.vehicle.static_loads.sum(), rtol=1e-10)
    for p in ("midspan_1", "midspan_2", "support_1", "support_2"):
        im = points[p]["moment"]["impact_factor"]
        assert -0.5 < im < 1.0, (p, im)


def test_dynamic_moments_converge_with_modes_only_with_the_correction():
    """A half-car crossing continuous-3 (class A-B, 80 km/h): the extreme midspan and
    pier moments with 10 and 20 modes against 40 modes of the same mesh (corrected).
    Corrected: within 0.5 % at the default 10 modes (observed 0.01 %); plain modal
    sum: about 5 % and 2 % off, shrinking only slowly with more modes."""
    from vbi_cosim.core.presets import continuous_3
    base = replace(continuous_3(), road=Road("A-B", seed=1), run=Run(speed=80 * KMH))
    out = {}
    for n in (10, 20, 40):
        s = replace(base, bridge=replace(base.bridge, modes=n))
        c = crossing_mod.crossing(s)
        r = simulate_vbi(c)
        e = load_effects(s.bridge, c.basis)
        a, b = effect_arrays(e, r, corrected=True), effect_arrays(e, r, corrected=False)
        out[n] = np.array([a["midspan_2_moment"].max(), a["support_1_moment"].min(),
                           b["midspan_2_moment"].max(), b["support_1_moment"].min()])
    ref = out[40][:2]
    err = {n: np.abs(v / np.concatenate([ref, ref]) - 1) for n, v in out.items()}
    assert np.all(err[10][:2] < 5e-3), err[10]
    assert err[10][2] > 0.03 and err[10][3] > 0.01, err[10]
    assert np.all(err[20][2:] < err[10][2:]), (err[10], err[20])


def test_influence_of_a_tuple_of_points_is_the_array_path_bit_for_bit():
    """The scalar path of the influence lines (a co-simulation step's few points,
    on the deck, off it, on element ends and in elements that own a moment) gives
    the array path's numbers exactly."""
    import numpy as np
    from vbi_cosim.core.load_effects import load_effects
    from vbi_cosim.core.modal import modal_basis
    from vbi_cosim.core.presets import continuous_3
    bridge = continuous_3().bridge
    effects = load_effects(bridge, modal_basis(bridge))
    nodes = effects.basis.nodes
    points = (-1.0, 0.0, float(nodes[7]), 0.5 * float(nodes[3] + nodes[4]),
              bridge.midspans[1], bridge.midspans[1] + 0.3, bridge.supports[1] - 0.3,
              bridge.supports[1], bridge.span, bridge.span + 2.0)
    np.testing.assert_array_equal(effects.influence(points),
                                  effects.influence(np.array(points)))
