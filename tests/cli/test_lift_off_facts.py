"""The facts of wheels that leave the road: which wheels, when they lifted off and
touched down, how long they flew; the same from the located events of the
monolithic solver and from the samples of a result without them (the
co-simulation's); with linear tyres a count that says what it counts."""
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.cli.simulate import contact_facts
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.results import Result
from vbi_cosim.metrics import wheel_flights
from vbi_cosim.solvers import solve


def sampled(contact: dict, info=None) -> Result:
    """A unilateral result on t = n * 1 ms with the given contact flags per wheel
    (1 on the road, 0 airborne) and, like a co-simulation's, no contact events."""
    names = list(contact)
    n = len(next(iter(contact.values())))
    t = 0.001 * np.arange(n)
    arrays, units = {}, {}
    for w, flags in contact.items():
        arrays[f"{w}_force"] = 1e4 * np.asarray(flags, dtype=float)
        units[f"{w}_force"] = "N"
    info = dict({"wheel_names": names, "contact": "unilateral"}, **(info or {}))
    return Result(t, arrays, units, info=info)


def test_a_result_without_contact_events_names_its_lifting_wheels():
    """The forces (exactly 0 while airborne) give the flights to the sample: axle2
    flies from t = 2 ms (first sample off) to t = 5 ms (first sample back)."""
    r = sampled({"axle1": [1, 1, 1, 1, 1, 1, 1], "axle2": [1, 1, 0, 0, 0, 1, 1]},
                info={"lift_offs": 1})
    facts = contact_facts(r)
    assert facts["lift_off_wheels"] == ["axle2"] and facts["lift_offs"] == 1
    f = wheel_flights(r)
    assert f["axle1"]["lift_off_s"] == [] and f["axle1"]["airborne_s"] == 0.0
    assert f["axle2"]["lift_off_s"] == pytest.approx([0.002])
    assert f["axle2"]["touchdown_s"] == pytest.approx([0.005])
    assert f["axle2"]["airborne_s"] == pytest.approx(0.003)
    assert f["axle2"]["times_from"] == "contact samples"


def test_a_flight_still_going_at_the_end_counts_to_the_end():
    f = wheel_flights(sampled({"front": [1, 0, 0, 1, 0, 0], "rear": [1] * 6}))
    assert f["front"]["lift_off_s"] == pytest.approx([0.001, 0.004])
    assert f["front"]["touchdown_s"][0] == pytest.approx(0.003)
    assert f["front"]["touchdown_s"][1] is None
    assert f["front"]["airborne_s"] == pytest.approx(0.002 + 0.001)


@pytest.fixture(scope="module")
def lifting_run():
    """The half-car on class H at 120 km/h: the wheels fly many times."""
    s = teesta()
    s = replace(s, bridge=replace(s.bridge, modes=4), road=replace(s.road, road_class="H"),
                run=replace(s.run, speed=120 / 3.6, time_step=0.002))
    return solve(s)


def test_the_located_events_give_the_flights_and_the_samples_agree(lifting_run):
    r = lifting_run
    f = wheel_flights(r)
    events = r.info["contact_events"]
    for w in r.info["wheel_names"]:
        lifts = [t for t, wheel, kind in events if wheel == w and kind == "lift-off"]
        downs = [t for t, wheel, kind in events if wheel == w and kind == "touchdown"]
        assert f[w]["times_from"] == "located events"
        assert f[w]["lift_off_s"] == lifts and [d for d in f[w]["touchdown_s"] if d] == downs
        # independent: the time the contact flag is 0 on the grid, to a step per switch
        dt = r.info["time_step"]
        off = dt * np.count_nonzero(np.asarray(r[f"{w}_contact"]) == 0.0)
        assert abs(f[w]["airborne_s"] - off) <= dt * (len(lifts) + len(downs))
        assert all(a < b for a, b in zip(f[w]["lift_off_s"], f[w]["touchdown_s"]) if b)
    assert contact_facts(r)["lift_off_wheels"] == ["front", "rear"]


def test_a_result_without_events_gives_the_same_flights_to_the_step(lifting_run):
    """The same run read as a co-simulation result would be (its forces only, no
    events, no contact flags): the same flights, each end within a step."""
    r = lifting_run
    names = r.info["wheel_names"]
    bare = Result(r.t, {f"{w}_force": r[f"{w}_force"] for w in names},
                  {f"{w}_force": "N" for w in names},
                  info={"wheel_names": names, "contact": "unilateral"})
    a, b = wheel_flights(r), wheel_flights(bare)
    dt = r.info["time_step"]
    for w in names:
        assert b[w]["times_from"] == "contact samples"
        assert len(a[w]["lift_off_s"]) == len(b[w]["lift_off_s"])
        assert np.allclose(a[w]["lift_off_s"], b[w]["lift_off_s"], atol=dt)
        assert abs(a[w]["airborne_s"] - b[w]["airborne_s"]) <= dt * len(a[w]["lift_off_s"])
    assert contact_facts(bare)["lift_off_wheels"] == contact_facts(r)["lift_off_wheels"]


def test_linear_tyres_count_negative_forces_not_lift_offs():
    t = 0.001 * np.arange(6)
    r = Result(t, {"front_force": np.array([1.0, -1.0, -1.0, 1.0, -1.0, 1.0]),
                   "rear_force": np.ones(6)}, {"front_force": "N", "rear_force": "N"},
               info={"wheel_names": ["front", "rear"], "contact": "linear"})
    facts = contact_facts(r)
    assert facts == {"contact": "linear", "negative_force_episodes": 2,
                     "negative_force_wheels": ["front"]}
    assert wheel_flights(r) is None
