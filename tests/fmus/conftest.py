"""Build the FMUs once per test session into a temporary folder."""
import pytest


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    from vbi_cosim.fmus.build import ensure_fmus
    return ensure_fmus(tmp_path_factory.mktemp("fmus"))


@pytest.fixture(scope="session")
def built_continuous(tmp_path_factory):
    """(bridge, path) of the ModalBridge built for ``presets.continuous_3_bridge()``
    with two contact points (``specs.bridge_spec``)."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import build, specs
    bridge = presets.continuous_3_bridge()
    return bridge, build.ensure_fmu(specs.bridge_spec(bridge, 2),
                                    tmp_path_factory.mktemp("continuous"))


def five_axle_scenario():
    """The eu-5-axle truck on Teesta, coarse (4 modes, 20 elements, 3 m approach,
    class A-B, 100 km/h, dt = 5 ms): the vehicle FMU of any vehicle at work."""
    from dataclasses import replace

    from vbi_cosim.core import presets
    s = presets.teesta()
    return replace(s, vehicle=presets.vehicle_preset("eu-5-axle"),
                   bridge=replace(s.bridge, modes=4, elements=20),
                   road=replace(s.road, approach=3.0, road_class="A-B", seed=3),
                   run=replace(s.run, time_step=0.005, speed=100 / 3.6))


@pytest.fixture(scope="session")
def five_axle_ssp(tmp_path_factory):
    """(scenario, the SSP export-ssp writes for it without system outputs, for
    libcosim); its FMUs come from the per-user build cache."""
    from vbi_cosim.fmus.ssp_export import write_ssp
    scenario = five_axle_scenario()
    return scenario, write_ssp(tmp_path_factory.mktemp("eu5") / "eu5.ssp", scenario)


@pytest.fixture(scope="session")
def built_planar():
    """The PlanarVehicle FMU of the eu-5-axle truck (layout 2 + 3 axles, contact
    rates), its parameters as start values, from the per-user build cache."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import build, parameters, system_plan
    vehicle = presets.vehicle_preset("eu-5-axle")
    spec = system_plan.vehicle_spec(vehicle, start=parameters.planar_vehicle_parameters(vehicle))
    return vehicle, build.ensure_fmu(spec)
