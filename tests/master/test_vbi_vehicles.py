"""The VBI system of any vehicle list through the master, against the monolithic
solver of the same scenario (the independent truth: one Newmark system of all
DOFs, ``vbi_cosim.solvers``).

Iterated to convergence at the same step, the partitioned scheme is the
monolithic one (``vbi_cosim.core.subsystems``): for the 5-axle truck (tyre dashpots:
the vehicle takes the deck and road rates under its wheels) and for two trucks
meeting on two lanes in opposite directions, every array both solvers give must
agree to 1e-8 relative (measured: ~1e-10, the coupling tolerance).

Unilateral tyres (a bump that throws the wheels): the vehicle FMU locates each
switch within its step on its inputs interpolated linearly across the step, and
the bridge sees the contact force at the communication points only, while the
monolithic solver splits its step at the switch with the exact road and deck.
Both differences are local O(h^2) errors at the few switching steps (the force
is continuous at a switch; only its rate jumps), so the agreement is O(h^2)
and not round-off: the test checks the size at 1 ms and the order from 2 ms to
1 ms. Speeds and sizes are coarse to keep each case to a few seconds.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from vbi_cosim.core import presets
from vbi_cosim.core.params import Axle, Body, Bridge, PlanarVehicle, Road, Run, Scenario, TrafficVehicle
from vbi_cosim.solvers import solve


def rel_error(a, b):
    scale = np.max(np.abs(b))
    return np.max(np.abs(np.asarray(a) - b)) / scale if scale > 0 else np.max(np.abs(a - b))


def coarse_teesta(vehicle, road_class="none", **changes):
    s = presets.teesta()
    return dataclasses.replace(
        s, vehicle=vehicle, bridge=dataclasses.replace(s.bridge, modes=4, elements=20),
        road=dataclasses.replace(s.road, approach=3.0, road_class=road_class, seed=3),
        run=dataclasses.replace(s.run, time_step=0.01, speed=100 / 3.6), **changes)


def assert_equals_monolithic(r, mono, at_least):
    assert r.success, r.message
    assert np.allclose(r.t, mono.t, rtol=0, atol=1e-12)
    shared = [k for k in mono.keys() if k in r.keys() and k != "q"]
    assert len(shared) >= at_least, shared
    errors = {k: rel_error(r[k], mono[k]) for k in shared}
    assert max(errors.values()) < 1e-8, max(errors.items(), key=lambda kv: kv[1])


def test_five_axle_truck_iterated_equals_monolithic():
    """eu-5-axle (tractor + tridem semitrailer, tyre dashpots) on Teesta, class
    A-B, the FMUs (PlanarVehicle, ModalBridge with 5 points, RoadProfile FMU)."""
    from vbi_cosim.master.vbi import simulate
    s = coarse_teesta(presets.vehicle_preset("eu-5-axle"), "A-B")
    mono = solve(s, "monolithic")
    r = simulate(s, coupling="iterative", roughness_from="fmu")
    names = [f"axle{i}_{q}" for i in range(1, 6) for q in ("position", "road", "displacement",
                                                           "force")]
    assert set(names) <= set(r.keys())
    # 1 + 20 wheel arrays + 8 DOFs + body acceleration
    assert_equals_monolithic(r, mono, at_least=30)
    assert r.info["wheel_names"] == [f"axle{i}" for i in range(1, 6)]
    assert r.info["contact"] == s.run.contact and not r.info["wheel_lift_off"]


def test_two_trucks_meeting_iterated_equals_monolithic():
    """An HS20-44 toward +x in lane 0 meets the 5-axle truck toward -x in lane 1
    (its own roughness realisation) on the deck; in-process slaves, roughness
    from the master."""
    from vbi_cosim.master.vbi import simulate
    a, b = presets.vehicle_preset("hs20-44"), presets.vehicle_preset("eu-5-axle")
    s = coarse_teesta(a, "A-B", traffic=(TrafficVehicle(a),
                                         TrafficVehicle(b, direction=-1, lane=1)))
    mono = solve(s, "monolithic")
    r = simulate(s, coupling="iterative", slaves="in-process")
    assert r.info["wheel_names"] == mono.info["wheel_names"] == (
        ["v1_axle1", "v1_axle2", "v1_axle3"] + [f"v2_axle{i}" for i in range(1, 6)])
    # the lanes differ (so each vehicle reads its own lane), the directions too
    assert rel_error(r["v2_axle1_road"], r["v1_axle1_road"][::-1]) > 0.1
    assert r["v2_axle1_position"][1] < r["v2_axle1_position"][0]
    assert_equals_monolithic(r, mono, at_least=40)


# ------------------------------------------------------------- unilateral tyres
SPEED, APPROACH, BUMP_AT, BUMP_LENGTH = 20.0, 8.0, -6.0, 0.8


def bump_road(tmp_path, height):
    """A cosine bump on a smooth road as a measured-profile CSV (5 mm samples)."""
    x = np.arange(-20.0, 30.0, 0.005)
    s = (x - BUMP_AT) / BUMP_LENGTH
    z = np.where((s > 0) & (s < 1), 0.5 * height * (1 - np.cos(2 * np.pi * s)), 0.0)
    path = tmp_path / f"bump-{height:g}.csv"
    np.savetxt(path, np.column_stack([x, z]), delimiter=",")
    return Road(approach=APPROACH, profile=str(path))


def bump_scenario(vehicle, road, dt):
    bridge = Bridge(span=10.0, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                    elements=10, modes=4)
    return Scenario(bridge, vehicle, road, Run(speed=SPEED, time_step=dt,
                                               contact="unilateral"))


def unilateral_errors(s):
    from vbi_cosim.master.vbi import simulate
    mono = solve(s, "monolithic")
    r = simulate(s, coupling="iterative", slaves="in-process")
    assert r.success, r.message
    wheels = mono.info["wheel_names"]
    assert mono.info["lift_offs"] == r.info["lift_offs"] == len(wheels)   # each wheel once
    for w in wheels:                       # never pulls; airborne exactly when mono is
        assert np.all(r[f"{w}_force"] >= 0.0)
        airborne = mono[f"{w}_contact"] == 0.0
        assert np.count_nonzero(r[f"{w}_force"][airborne] != 0.0) <= 2
    names = [f"{w}_force" for w in wheels] + ["midspan_displacement", "y_s"] + [
        n for n in mono.keys() if n.startswith("y_t")]
    return max(rel_error(r[n], mono[n]) for n in names)


def test_unilateral_half_car_agrees_with_the_monolithic_unilateral_solver(tmp_path):
    """HalfCarVehicle (unilateral_contact): both wheels thrown by a 12 cm bump;
    measured 1.2e-4 at 2 ms, 2.5e-5 at 1 ms (order 2.2)."""
    road = bump_road(tmp_path, 0.12)
    e2, e1 = (unilateral_errors(bump_scenario(presets.h20_44(), road, dt))
              for dt in (2e-3, 1e-3))
    assert e1 < 5e-5
    assert 1.6 < np.log2(e2 / e1) < 3.0, (e2, e1)


def test_unilateral_planar_vehicle_with_a_tyre_dashpot(tmp_path):
    """PlanarVehicle: a quarter-car whose damped tyre lifts off the road (F = S + D
    reaches 0 with the spring still compressed). The dashpot takes the road rate
    v dr/dx, piecewise constant between the 5 mm samples, which the monolithic
    solver samples at its split times and the FMU interpolates between
    communication points: that input difference, not the contact, sets the
    agreement (measured 6.6e-5 at 2 ms, order 1.4 to 1 ms)."""
    vehicle = PlanarVehicle(bodies=(Body(4000.0, 1.0, (
        Axle(0.0, 500.0, 4e5, 1e4, 1.75e6, 5e4),)),))
    assert unilateral_errors(bump_scenario(vehicle, bump_road(tmp_path, 0.06), 2e-3)) < 2e-4


def test_export_ssp_and_run_ssp_of_the_five_axle_truck(tmp_path):
    """`vbi-cosim export-ssp` of a scenario file with the 5-axle truck, run by
    `vbi-cosim run-ssp --coupling iterative`: the monolithic solver of the same
    file to 1e-8 (the SSP's FMUs carry the scenario, the road is the RoadProfile
    FMU's)."""
    import subprocess
    import sys
    from vbi_cosim.config import resolve_scenario
    cfg = tmp_path / "truck.toml"
    cfg.write_text('[vehicle]\npreset = "eu-5-axle"\n'
                   "[bridge]\nmodes = 4\nelements = 20\n"
                   '[road]\napproach = 3.0\nclass = "A-B"\nseed = 3\n'
                   "[run]\ntime_step = 0.01\nspeed_kmh = 100.0\n")
    cli = [sys.executable, "-m", "vbi_cosim.cli.main"]
    ssp = tmp_path / "truck.ssp"
    done = subprocess.run(cli + ["export-ssp", "--config", str(cfg), "--out", str(ssp)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    done = subprocess.run(cli + ["run-ssp", str(ssp), "--coupling", "iterative",
                                 "--tolerance", "1e-12", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = np.genfromtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", names=True)
    mono = solve(resolve_scenario(str(cfg)), "monolithic")
    assert np.allclose(data["t_s"], mono.t, rtol=0, atol=1e-12)
    assert rel_error(data["bridgemidspan_deflection_m"], mono["midspan_displacement"]) < 1e-8
    for i in range(1, 6):
        column = data[f"vehicleaxle{i}_contact_force_N"]
        assert rel_error(column, mono[f"axle{i}_force"]) < 1e-8, i


def test_a_convoy_of_two_equal_trucks_shares_one_vehicle_fmu():
    """Two HS20-44 trucks 20 m apart in one lane: two instances of one
    PlanarVehicle FMU (one build for the layout), iterated = monolithic."""
    from vbi_cosim.master.vbi import simulate
    a = presets.vehicle_preset("hs20-44")
    s = coarse_teesta(a, "A-B", traffic=(TrafficVehicle(a), TrafficVehicle(a, headway=20.0)))
    r = simulate(s, coupling="iterative")
    assert np.allclose(r["v1_axle1_position"] - r["v2_axle1_position"], 20.0, atol=1e-9)
    assert_equals_monolithic(r, solve(s, "monolithic"), at_least=25)
