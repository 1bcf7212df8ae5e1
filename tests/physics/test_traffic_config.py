"""``[[vehicles]]`` tables: what they accept, the errors that name the key, and the
round trip through TOML."""
import tomllib

import pytest

from vbi_cosim.config import ConfigError, scenario_from_dict, scenario_to_toml
from vbi_cosim.core.params import KMH, SprungMass, TrafficVehicle
from vbi_cosim.core.presets import hs20_44, teesta

TABLES = [{"preset": "h20-44"},
          {"preset": "hs20-44", "headway": 20.0, "speed_kmh": 60},
          {"direction": -1, "lane": 1},
          {"model": "sprung-mass", "mass": 5000.0, "stiffness": 1e6, "lane": 2,
           "start": -3.0}]


def test_vehicles_tables_build_the_traffic():
    s = scenario_from_dict({"vehicles": TABLES}, teesta())
    v = s.vehicles
    assert [tv.vehicle.model for tv in v] == ["half-car", "planar", "half-car", "sprung-mass"]
    assert v[1].vehicle == hs20_44() and v[1].speed == pytest.approx(60 * KMH)
    # the third table has no vehicle keys: the scenario's [vehicle] (here the base's)
    assert v[2].vehicle == teesta().vehicle and v[2].direction == -1
    assert v[3].vehicle == SprungMass(5000.0, 1e6)
    assert [tv.start for tv in v] == [-50.0, -70.0, 150.0 - 50.0, -3.0]
    assert s.vehicle == s.traffic[0].vehicle


def test_vehicles_tables_round_trip_through_toml():
    s = scenario_from_dict({"vehicles": TABLES}, teesta())
    text = scenario_to_toml(s)
    assert text.count("[[vehicles]]") == 4
    back = scenario_from_dict(tomllib.loads(text))
    assert back == s
    assert "[vehicle]" not in text                 # the first table is the vehicle
    # a tractor-semitrailer first, written as its preset
    s = scenario_from_dict({"vehicles": [{"preset": "hs20-44", "speed_kmh": 60},
                                         {"preset": "h20-44", "headway": 30.0}]}, teesta())
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s))) == s
    # and a scenario without traffic writes none
    assert "[[vehicles]]" not in scenario_to_toml(teesta())


def test_a_custom_planar_truck_in_traffic_round_trips_through_toml():
    """A planar vehicle that is no preset (the HS20-44 with a heavier trailer) is
    written with its bodies and axles nested in its [[vehicles]] table and read
    back equal."""
    from dataclasses import replace

    truck = hs20_44()
    tractor, trailer = truck.bodies
    custom = replace(truck, bodies=(tractor, replace(trailer, mass=1.1 * trailer.mass)),
                     name="")
    s = replace(teesta(), vehicle=custom,
                traffic=(TrafficVehicle(custom), TrafficVehicle(hs20_44(), lane=1,
                                                                direction=-1)))
    text = scenario_to_toml(s)
    assert "bodies = [{mass = " in text and 'preset = "hs20-44"' in text
    assert scenario_from_dict(tomllib.loads(text)) == s


@pytest.mark.parametrize("table, words", [
    ({"preset": "h20-44", "colour": 1}, "[[vehicles]] 1: preset = 'h20-44' takes no vehicle keys, found colour"),
    ({"speed": 3}, "[[vehicles]] 1: [vehicle] speed: unknown key"),
    ({"model": "half-car", "wheels": 3}, "wheels: unknown key"),
    ({"preset": "x"}, "[[vehicles]] 1 preset = 'x': unknown; allowed: h20-44"),
    ({"direction": 2}, "[[vehicles]] 1: TrafficVehicle.direction = 2"),
    ({"lane": -1}, "TrafficVehicle.lane = -1"),
    ({"speed_kmh": "a"}, "[[vehicles]] 1 speed_kmh = 'a': expected a number"),
    ({"speed_kmh": 0}, "speed_kmh = 0: must be > 0"),
    ({"start": 0.0, "headway": 8.0}, "give start or headway, not both"),
])
def test_a_bad_vehicles_table_names_the_key(table, words):
    with pytest.raises(ConfigError) as info:
        scenario_from_dict({"vehicles": [table]}, teesta())
    assert words in str(info.value)


def test_vehicles_must_be_tables_and_follow_each_other_sensibly():
    with pytest.raises(ConfigError, match=r"expected one or more \[\[vehicles\]\] tables"):
        scenario_from_dict({"vehicles": []}, teesta())
    with pytest.raises(ConfigError, match=r"\[\[vehicles\]\]: Scenario.traffic\[1\]"
                                          r".headway = 2.0: must exceed the wheelbase"):
        scenario_from_dict({"vehicles": [{}, {"headway": 2.0}]}, teesta())
    with pytest.raises(ConfigError, match="no vehicle; give preset"):
        doc = {k: v for k, v in tomllib.loads(scenario_to_toml(teesta())).items()
               if k != "vehicle"}
        scenario_from_dict({**doc, "vehicles": [{"lane": 1}]})
