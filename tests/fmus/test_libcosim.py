"""The exported SSP runs in libcosim (a third-party master) and is physically sensible."""
import numpy as np
import pytest

pytest.importorskip("libcosimpy")

STEP = 2e-3


@pytest.fixture(scope="module")
def libcosim_run(built, tmp_path_factory):
    from vbi_cosim.core.presets import teesta
    from vbi_cosim.fmus.system_plan import crossing_time
    from libcosim_run import run_ssp
    from vbi_cosim.fmus.ssp_export import write_ssp
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.WARNING)
    scenario = teesta()
    ssp = write_ssp(tmp_path_factory.mktemp("ssp") / "system.ssp", scenario)
    return scenario, run_ssp(ssp, STEP, crossing_time(scenario))


def _static_midspan_envelope(L, EI, loads, spacing):
    """Max midspan deflection [m] of two point loads crossing a simply supported
    beam, from the closed form w(L/2) = P a (3 L^2 - 4 a^2) / (48 EI), a <= L/2."""
    def one(P, x):
        a = np.minimum(x, L - x)
        return np.where((x >= 0) & (x <= L), P * a * (3 * L**2 - 4 * a**2) / (48 * EI), 0)
    x = np.linspace(0, L + spacing, 20001)
    return np.max(one(loads[0], x) + one(loads[1], x - spacing))


def test_libcosim_midspan_deflection_near_the_static_value(libcosim_run):
    scenario, r = libcosim_run
    b, v = scenario.bridge, scenario.vehicle
    g = 9.81
    a = v.wheelbase
    loads = ((v.body_mass * v.rear_axle_distance / a + v.front_axle_mass) * g,
             (v.body_mass * v.front_axle_distance / a + v.rear_axle_mass) * g)
    static = _static_midspan_envelope(b.span, b.flexural_rigidity, loads, a)
    assert static == pytest.approx(6.8e-3, rel=0.02)
    peak = -r["midspan_deflection"].min()
    assert 0.9 * static < peak < 1.3 * static
    np.testing.assert_allclose(r["t"][-1], round(r["t"][-1] / STEP) * STEP)
    for name, w in zip(("axle1_contact_force", "axle2_contact_force"), loads):
        f = r[name]
        assert np.all(f > 0)                              # wheels stay on the deck
        assert np.max(np.abs(f / w - 1)) < 0.2
        assert f[0] == pytest.approx(w, rel=1e-12)        # static before the span


def test_libcosim_agrees_with_the_monolithic_solver_within_0_1_percent(libcosim_run):
    """libcosim's fixed-step (Jacobi-type, one step delay) coupling against the
    monolithic Newmark solver at the same step: measured 0.019 % on the midspan
    peak at 2 ms (0.0095 % at 1 ms: first order in the step)."""
    from dataclasses import replace
    from vbi_cosim.core.crossing import crossing
    from vbi_cosim.core.monolithic import simulate_vbi
    scenario, r = libcosim_run
    s = replace(scenario, run=replace(scenario.run, time_step=STEP))
    m = simulate_vbi(crossing(s))
    pairs = (("midspan_displacement", "midspan_deflection", min),
             ("front_force", "axle1_contact_force", max),
             ("rear_force", "axle2_contact_force", max))
    for mono, co, peak in pairs:
        a, b = peak(m[mono]), peak(r[co])
        assert abs(b / a - 1) < 1e-3, (co, a, b)


def test_libcosim_runs_the_five_axle_truck_as_our_master_does(five_axle_ssp):
    """The SSP of the 5-axle truck (PlanarVehicle with tyre dashpots, ModalBridge
    with 5 contact points and deck rates, RoadProfile FMU with 5 points and
    slopes) in libcosim against our master's Jacobi scheme with constant
    extrapolation at the same step (the same algorithm): measured equal to
    round-off (< 1e-9) up to t = 1.9 s, then up to 2.8e-6 on the midspan
    deflection and 8e-4 on axle 4's contact force. The difference starts where a
    point lands on a sample of the piecewise-linear road (spacing 2 cm): its
    slope, which the tyre dashpot takes (c_t v dr/dx), jumps there, and the
    clocks' round-off (libcosim counts integer nanoseconds) puts the point on
    the other side of the sample."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from vbi_cosim.fmus import system_plan
    from libcosim_run import run_ssp
    from vbi_cosim.master.vbi import simulate
    log_output_level(CosimLogLevel.WARNING)
    s, ssp = five_axle_ssp
    signals = {"midspan_displacement": ("bridge", "midspan_deflection")}
    signals.update({f"axle{i}_force": ("vehicle", f"axle{i}_contact_force")
                    for i in range(1, 6)})
    theirs = run_ssp(ssp, s.run.time_step, system_plan.crossing_time(s), signals)
    ours = simulate(s, coupling="jacobi", extrapolation="constant", roughness_from="fmu")
    n = len(theirs["t"])
    assert n == len(ours.t) - 1
    np.testing.assert_allclose(theirs["t"], ours.t[1:], rtol=0, atol=1e-12)
    for name in signals:
        mine = ours[name][1:]
        error = np.max(np.abs(theirs[name] - mine)) / np.max(np.abs(mine))
        assert error < (1e-5 if name == "midspan_displacement" else 2e-3), (name, error)
        early = ours.t[1:] < 1.85                         # before any such sample
        scale = np.max(np.abs(mine))
        assert np.max(np.abs(theirs[name] - mine)[early]) < 1e-9 * scale, name
