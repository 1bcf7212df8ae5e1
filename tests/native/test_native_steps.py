"""One FMU at a time, open loop: a native FMU and its pythonfmu twin driven by the
same input signals give the same outputs at every step, to round-off (the
native kernel's step is the twin's arithmetic: the same Newmark form, the same
located-step rule for unilateral tyres, the same Hermite and road
interpolation; linear: measured 1e-12, the tabulated step map of the twin
against the kernel's LU solve). A switch of a unilateral tyre is located to the
event tolerance (1e-9 W on the indicator), where round-off may end the two
root iterations one step apart: after a switch the states agree to ~1e-10 and
the acceleration re-balanced there to ~1e-9. Inputs are chosen so that every branch runs: wheels that leave
the road and touch down again, substeps with interpolated inputs, contact
points that enter and leave the deck, a load effect with its static correction.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from native_helpers import needs_gcc
from native_stepping import drive, native_slave, outputs_of, twin_slave

pytestmark = needs_gcc


def _compare(native, twin, names, tol, acceleration_tol=None):
    """Largest difference of each output relative to the twin's largest magnitude;
    ``acceleration_tol`` for body_acceleration (default ``tol``)."""
    assert native.shape == twin.shape
    errors = {}
    for j, name in enumerate(names):
        scale = max(np.max(np.abs(twin[:, j])), 1e-300)
        errors[name] = np.max(np.abs(native[:, j] - twin[:, j])) / scale
    worst = max(errors.items(), key=lambda kv: kv[1])
    print(f"native vs twin, largest relative difference: {worst[0]} {worst[1]:.2e}")
    if acceleration_tol is not None:
        assert errors.pop("body_acceleration") < acceleration_tol
        worst = max(errors.items(), key=lambda kv: kv[1])
    assert worst[1] < tol, worst


def _bump(x, at, length, height):
    s = (x - at) / length
    return np.where((s > 0) & (s < 1), 0.5 * height * (1 - np.cos(2 * np.pi * s)), 0.0)


@pytest.mark.parametrize("version", ["2", "3"])
@pytest.mark.parametrize("unilateral,substeps", [(False, 1), (True, 1), (True, 3)])
def test_half_car_vehicle_steps_as_its_twin(tmp_path, version, unilateral, substeps):
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import interface, parameters
    from vbi_cosim.fmus.native import build, models
    from vbi_cosim.fmus.vehicle_fmu import HalfCarVehicle
    car = presets.h20_44()
    s = presets.teesta()
    params = parameters.scenario_parameters(dataclasses.replace(
        s, vehicle=car, run=dataclasses.replace(s.run, speed=20.0)))["vehicle"]
    params.update(unilateral_contact=unilateral, substeps=substeps)
    path = build.write_fmu(models.half_car_vehicle(car, params), tmp_path, version)
    a = car.front_axle_distance + car.rear_axle_distance
    x0, v = params["initial_front_axle_position"], params["speed"]
    signals = {"front_deck_deflection": lambda t: -0.004 * np.sin(3.0 * t),
               "rear_deck_deflection": lambda t: -0.003 * np.sin(3.0 * t + 0.4),
               "front_road_elevation": lambda t: float(_bump(x0 + v * t, -45.0, 0.8, 0.12)),
               "rear_road_elevation": lambda t: float(_bump(x0 + v * t - a, -45.0, 0.8, 0.12))}
    names = outputs_of(interface.VEHICLE_VARIABLES)
    n, h = 400, 2e-3
    native = drive(native_slave(path), params, signals, names, h, n)
    twin = drive(twin_slave(HalfCarVehicle), params, signals, names, h, n)
    forces = native[:, names.index("front_contact_force")]
    if unilateral:
        assert np.any(forces == 0.0) and np.all(forces >= 0.0)     # the wheel flew
    else:
        assert np.any(forces < 0.0)                                # a linear tyre pulls
    _compare(native, twin, names, 1e-11 if not unilateral else 1e-10,
             None if not unilateral else 1e-9)


def test_five_axle_planar_vehicle_with_tyre_dashpots_steps_as_its_twin(tmp_path):
    from vbi_cosim.core import presets
    from vbi_cosim.core.params import Run, TrafficVehicle
    from vbi_cosim.fmus import interface, layouts, system_plan
    from vbi_cosim.fmus.native import build, models
    from vbi_cosim.fmus.planar_vehicle_fmu import with_layout
    truck = presets.vehicle_preset("eu-5-axle")
    params = system_plan.vehicle_parameters(TrafficVehicle(truck, speed=15.0, start=-10.0),
                                            Run(speed=15.0, contact="unilateral"))
    layout = layouts.planar_layout(truck)
    assert layout["contact_rates"]
    native_model = models.planar_vehicle(truck, params, "truck")
    path = build.write_fmu(native_model, tmp_path, "2")
    offsets = native_model.arrays["offset"]
    signals = {}
    for i, off in enumerate(offsets, start=1):
        def road(t, off=off):
            return float(_bump(-10.0 + 15.0 * t - off, -4.0, 0.6, 0.10))

        def road_slope(t, off=off, d=1e-6):
            x = -10.0 + 15.0 * t - off
            return float((_bump(x + d, -4.0, 0.6, 0.10) - _bump(x - d, -4.0, 0.6, 0.10)) / (2 * d))
        signals[f"axle{i}_deck_deflection"] = lambda t, i=i: -0.002 * np.sin(4.0 * t + i)
        signals[f"axle{i}_road_elevation"] = road
        signals[f"axle{i}_deck_deflection_rate"] = lambda t, i=i: -0.008 * np.cos(4.0 * t + i)
        signals[f"axle{i}_deck_slope"] = lambda t: 0.0
        signals[f"axle{i}_road_slope"] = road_slope
    variables = interface.planar_vehicle_variables(layout)
    names = outputs_of(variables)
    n, h = 300, 2e-3
    native = drive(native_slave(path), params, signals, names, h, n)
    twin = drive(twin_slave(with_layout(layout)), params, signals, names, h, n)
    contacts = native[:, [names.index(f"axle{i}_contact") for i in range(1, 6)]]
    assert np.any(contacts == 0.0)                                  # lift-off happened
    _compare(native, twin, names, 1e-10, 1e-8)


@pytest.mark.parametrize("version", ["2", "3"])
def test_continuous_girder_bridge_steps_as_its_twin(tmp_path, version):
    """The layout-built ModalBridge of the continuous-3 girder with 3 contact
    points, deck rates and the corrected load effects (pier moment), the points
    entering and leaving the deck, 2 substeps."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import interface, system_plan
    from vbi_cosim.fmus.native import build, models
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    import functools
    bridge = presets.continuous_3_bridge()
    spec = system_plan.bridge_spec(bridge, 3, True, {"beta": 0.25, "gamma": 0.5, "substeps": 2})
    params = dict(spec.start)
    path = build.write_fmu(models.modal_bridge(bridge, params, spec.layout), tmp_path, version)
    variables = interface.bridge_variables(spec.layout)
    span = bridge.span
    signals = {}
    for k, lag in enumerate((0.0, 4.3, 9.0), start=1):
        signals[f"p{k}_position"] = lambda t, lag=lag: -2.0 + 40.0 * t - lag
        signals[f"p{k}_contact_force"] = lambda t, k=k: 1e5 * k * (1.0 + 0.1 * np.sin(9 * t))
    n, h = int((span + 13.0) / 40.0 / 4e-3), 4e-3
    names = outputs_of(variables)
    assert "support_1_moment" in names
    twin_class = functools.partial(ModalBridge, layout=spec.layout)
    native = drive(native_slave(path), params, signals, names, h, n)
    twin = drive(twin_slave(twin_class, resources=system_plan.resources_folder(spec)), params,
                 signals, names, h, n)
    assert native[:, names.index("support_1_moment")].min() < 0.0
    _compare(native, twin, names, 1e-11)


@pytest.mark.parametrize("version", ["2", "3"])
def test_default_bridge_and_road_step_as_their_twins(tmp_path, version):
    from vbi_cosim.core import presets
    from vbi_cosim.core.road import road_profile
    from vbi_cosim.fmus import interface, parameters
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    from vbi_cosim.fmus.native import build, models
    from vbi_cosim.fmus.road_fmu import RoadProfile
    s = presets.teesta()
    s = dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="B", seed=11))
    params = parameters.scenario_parameters(s)
    bpath = build.write_fmu(models.modal_bridge(s.bridge, params["bridge"]), tmp_path, version)
    rpath = build.write_fmu(models.road_profile_model(road_profile(s.road), params["road"]),
                            tmp_path, version)
    signals = {"front_axle_position": lambda t: -3.0 + 30.0 * t,
               "rear_axle_position": lambda t: -7.2 + 30.0 * t,
               "front_contact_force": lambda t: 5.3e4, "rear_contact_force": lambda t: 1.29e5}
    names = outputs_of(interface.BRIDGE_VARIABLES)
    n, h = 600, 3e-3
    native = drive(native_slave(bpath), params["bridge"], signals, names, h, n)
    twin = drive(twin_slave(ModalBridge), params["bridge"], signals, names, h, n)
    _compare(native, twin, names, 1e-11)
    road_signals = {"front_axle_position": lambda t: -60.0 + 31.0 * t,
                    "rear_axle_position": lambda t: -64.0 + 31.0 * t}
    names = outputs_of(interface.ROAD_VARIABLES)
    native = drive(native_slave(rpath), params["road"], road_signals, names, h, n)
    twin = drive(twin_slave(RoadProfile), params["road"], road_signals, names, h, n)
    _compare(native, twin, names, 1e-14)


def _bridge_pair(tmp_path, bridge, points, version="2"):
    """(native FMU, twin slave factory, params, variables) of a layout ModalBridge."""
    import functools
    from vbi_cosim.fmus import interface, system_plan
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    from vbi_cosim.fmus.native import build, models
    spec = system_plan.bridge_spec(bridge, points, False, {"beta": 0.25, "gamma": 0.5,
                                                           "substeps": 1})
    params = dict(spec.start)
    path = build.write_fmu(models.modal_bridge(bridge, params, spec.layout), tmp_path, version)
    twin = functools.partial(twin_slave, functools.partial(ModalBridge, layout=spec.layout),
                             resources=system_plan.resources_folder(spec))
    return path, twin, params, interface.bridge_variables(spec.layout)


def _moving_loads(points, speed, start, gap):
    signals = {}
    for k in range(1, points + 1):
        signals[f"p{k}_position"] = lambda t, k=k: start + speed * t - gap * (k - 1)
        signals[f"p{k}_contact_force"] = lambda t, k=k: 8e4 + 2e4 * k
    return signals


def test_haunched_girder_with_a_fixed_end_steps_as_its_twin(tmp_path):
    """Two spans of different sections, a segment of its own section, a fixed
    left end (non-uniform nodes, the fixed-end moment among the effects)."""
    from vbi_cosim.core.params import Girder, Segment
    bridge = Girder(spans=(20.0, 25.0), flexural_rigidity=(3e10, 3.5e10),
                    mass_per_length=8000.0, end_supports=("fixed", "pinned"),
                    segments=(Segment(17.0, 23.0, 6e10, 9500.0),), elements=30, modes=6)
    path, twin, params, variables = _bridge_pair(tmp_path, bridge, 2)
    names = outputs_of(variables)
    signals = _moving_loads(2, 25.0, -1.0, 4.0)
    native = drive(native_slave(path), params, signals, names, 3e-3, 700)
    other = drive(twin(), params, signals, names, 3e-3, 700)
    _compare(native, other, names, 1e-11)


def test_imported_modes_bridge_steps_as_its_twin(tmp_path):
    """A bridge of a modes file (the continuous-3 beam's modes written to it):
    the file's nodes, frequencies and damping ratios, plain modal effects."""
    from vbi_cosim.core import load_effects, modal, modes_file, presets
    from vbi_cosim.core.params import Girder
    beam = presets.continuous_3_bridge()
    basis = modal.modal_basis(beam)
    nodes = np.linspace(0.0, beam.span, basis.elements + 1) if basis.nodes is None \
        else basis.nodes
    effects = load_effects.load_effects(beam, basis)
    row = effects.modal[effects.keys.index(("midspan_2", "moment"))]
    x = next(p.x for p in effects.points if p.name == "midspan_2")
    csv = tmp_path / "modes.csv"
    modes_file.write_modes(csv, nodes, basis.frequencies_hz, beam.damping_ratio,
                           basis.nodal[0::2], basis.nodal[1::2],
                           moments={"midspan_2": (x, row)}, comment="continuous-3 beam")
    bridge = Girder(spans=beam.spans, mass_per_length=beam.mass_per_length, modes=beam.modes,
                    modes_file=str(csv))
    path, twin, params, variables = _bridge_pair(tmp_path, bridge, 3)
    names = outputs_of(variables)
    assert "midspan_2_moment" in names
    signals = _moving_loads(3, 30.0, -2.0, 5.0)
    native = drive(native_slave(path), params, signals, names, 4e-3, 600)
    other = drive(twin(), params, signals, names, 4e-3, 600)
    _compare(native, other, names, 1e-11)


@pytest.mark.parametrize("version", ["2", "3"])
def test_a_damping_ratio_set_by_the_host_takes_effect_as_in_the_twin(tmp_path, version):
    """The bridge's modal damping ratio (one for every mode of a beam) is not
    baked: a host's value acts as in the twin; a value out of [0, 1) fails
    initialisation naming it."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import interface, parameters
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    from vbi_cosim.fmus.native import build, models
    from vbi_cosim.master.errors import CosimError
    s = presets.teesta()
    params = parameters.scenario_parameters(s)["bridge"]
    path = build.write_fmu(models.modal_bridge(s.bridge, params), tmp_path, version)
    signals = {"front_axle_position": lambda t: 5.0 + 25.0 * t,
               "rear_axle_position": lambda t: 0.7 + 25.0 * t,
               "front_contact_force": lambda t: 5.3e4, "rear_contact_force": lambda t: 1.29e5}
    names = outputs_of(interface.BRIDGE_VARIABLES)
    damped = dict(params, damping_ratio=0.2)
    native = drive(native_slave(path), damped, signals, names, 2e-3, 500)
    twin = drive(twin_slave(ModalBridge), damped, signals, names, 2e-3, 500)
    _compare(native, twin, names, 1e-11)
    default = drive(native_slave(path), params, signals, names, 2e-3, 500)
    assert np.max(np.abs(default - native)) > 1e-2 * np.max(np.abs(native[:, 2]))
    with pytest.raises(CosimError, match="damping_ratio = 1"):
        drive(native_slave(path), dict(params, damping_ratio=1.0), signals, names, 2e-3, 5)
