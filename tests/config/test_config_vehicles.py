"""Vehicles and tyre contact in configuration files: every preset and a custom
planar vehicle survive TOML (to_toml -> load -> the same Scenario), and bad values
are named."""
from dataclasses import replace

import pytest

from vbi_cosim.config import ConfigError, load_config, scenario_from_dict, scenario_to_toml
from vbi_cosim.core.params import Axle, Body, PlanarVehicle
from vbi_cosim.core.presets import VEHICLE_PRESETS, h20_44, teesta, vehicle_preset


def round_trip(scenario, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(scenario))
    return load_config(str(path)), path.read_text()


@pytest.mark.parametrize("name", list(VEHICLE_PRESETS))
def test_every_preset_round_trips_and_is_written_by_name(name, tmp_path):
    s = replace(teesta(), vehicle=vehicle_preset(name))
    back, text = round_trip(s, tmp_path)
    assert back == s
    assert f'preset = "{name}"' in text
    vehicle = text[text.index("[vehicle]"):text.index("[road]")]
    assert vehicle.splitlines()[1].startswith(f"# {name}: ")        # description first
    assert "# Source: " in vehicle


def tractor_trailer() -> PlanarVehicle:
    """A made-up tractor-semitrailer (round numbers, not a preset), tyre damping
    on one axle, an integer mass, a name and a citation with quotes."""
    tractor = Body(6000.0, 2.0e4, (Axle(2.4, 600.0, 3e5, 1e4, 1.5e6),
                                   Axle(-1.1, 1000, 8e5, 2e4, 3e6, 800.0)))
    trailer = Body(20000.0, 1.5e5, (Axle(-4.0, 800.0, 7e5, 1.5e4, 3e6),
                                    Axle(-5.3, 800.0, 7e5, 1.5e4, 3e6)))
    return PlanarVehicle(bodies=(tractor, trailer), pin_tractor=-0.8, pin_trailer=4.5,
                         name="test 2+2", citation='made up "for" a test')


def test_a_custom_planar_vehicle_round_trips_as_nested_tables(tmp_path):
    for vehicle in (tractor_trailer(), PlanarVehicle(bodies=(Body(
            9000.0, 4e4, (Axle(2.0, 700.0, 4e5, 1e4, 2e6), Axle(-1.5, 900.0, 6e5, 2e4, 3e6),
                          Axle(-2.8, 900.0, 6e5, 2e4, 3e6))),))):
        s = replace(teesta(), vehicle=vehicle)
        back, text = round_trip(s, tmp_path)
        assert back == s
        assert 'model = "planar"' in text and "preset" not in text.split("[road]")[0]
        assert text.count("[[vehicle.bodies]]") == len(vehicle.bodies)
        assert text.count("[[vehicle.bodies.axles]]") == len(vehicle.axles)
        assert ("pin_tractor" in text) == (len(vehicle.bodies) == 2)
        assert "# N/m" in text and "# m (axle ahead (+)" in text   # units beside keys


def test_half_car_preset_fields_may_be_overridden():
    doc = {"vehicle": {"preset": "h20-44", "body_mass": 18000.0}}
    v = scenario_from_dict(doc, teesta()).vehicle
    assert v == replace(h20_44(), body_mass=18000.0)


def test_a_preset_replaces_the_base_vehicle():
    base = replace(teesta(), vehicle=vehicle_preset("eu-5-axle"))
    assert scenario_from_dict({"vehicle": {"preset": "h20-44"}}, base).vehicle == h20_44()
    s = scenario_from_dict({"vehicle": {"preset": "hs20-44"}}, teesta())
    assert s.vehicle == vehicle_preset("hs20-44")
    # a planar base takes planar keys alone
    s2 = scenario_from_dict({"vehicle": {"pin_tractor": 0.1}}, s)
    assert s2.vehicle == replace(s.vehicle, pin_tractor=0.1)


def test_contact_from_the_run_section():
    s = scenario_from_dict({"run": {"contact": "linear"}}, teesta())
    assert s.run.contact == "linear" and teesta().run.contact == "unilateral"


BAD = [
    ({"vehicle": {"preset": "tank"}}, ["preset = 'tank'", "h20-44", "eu-5-axle"]),
    ({"vehicle": {"preset": "hs20-44", "body_mass": 1.0}}, ["body_mass", "hs20-44"]),
    ({"vehicle": {"preset": "h20-44", "model": "planar"}}, ["model = 'planar'", "half-car"]),
    ({"vehicle": {"preset": "h20-44", "wheels": 3}}, ["wheels", "body_mass"]),
    ({"vehicle": {"model": "bus"}}, ["model = 'bus'", "planar"]),
    ({"vehicle": {"model": "planar"}}, ["bodies: missing"]),
    ({"vehicle": {"model": "planar", "axles": []}}, ["axles: unknown", "bodies"]),
    ({"vehicle": {"model": "planar", "bodies": [{"mass": 1e4, "pitch_inertia": 1e4}]}},
     ["[[vehicle.bodies]] 1: axles"]),
    ({"vehicle": {"model": "planar", "bodies": [
        {"mass": 1e4, "pitch_inertia": 1e4, "colour": 1, "axles": []}]}},
     ["colour", "pitch_inertia"]),
    ({"vehicle": {"model": "planar", "bodies": [{"mass": 1e4, "pitch_inertia": 1e4, "axles": [
        {"position": 1.0, "mass": 500.0, "suspension_stiffness": 1e5,
         "suspension_damping": 0.0}]}]}}, ["vehicle.bodies.axles] 1.1", "tyre_stiffness"]),
    ({"vehicle": {"model": "planar", "bodies": [{"mass": -1.0, "pitch_inertia": 1e4, "axles": [
        {"position": 0.0, "mass": 500.0, "suspension_stiffness": 1e5,
         "suspension_damping": 0.0, "tyre_stiffness": 1e6}]}]}}, ["Body.mass = -1.0"]),
    ({"vehicle": {"model": "planar", "pin_tractor": 1.0, "bodies": [
        {"mass": 1e4, "pitch_inertia": 1e4, "axles": [
            {"position": 0.0, "mass": 500.0, "suspension_stiffness": 1e5,
             "suspension_damping": 0.0, "tyre_stiffness": 1e6}]}]}}, ["pin_tractor"]),
    ({"run": {"contact": "sticky"}}, ["Run.contact = 'sticky'", "linear", "unilateral"]),
]


@pytest.mark.parametrize("doc, named", BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_vehicle_and_contact_values_are_named(doc, named):
    with pytest.raises(ConfigError) as err:
        try:
            scenario_from_dict(doc, teesta())
        except ValueError as exc:                      # the CLI's load_config wraps these
            raise ConfigError(str(exc)) from None
    for text in named:
        assert text in str(err.value), str(err.value)
