"""The public entry points run the scenario they are given: ``vbi_cosim.simulate``
and ``vbi_cosim.solve`` honour ``Run.contact`` alike."""
from dataclasses import replace

import numpy as np

import vbi_cosim
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import simulate_vbi


def rough_d_e():
    """Teesta on class D-E, seed 1: with unilateral tyres the wheels lift off."""
    s = vbi_cosim.teesta()
    return replace(s, road=replace(s.road, road_class="D-E", seed=1))


def test_simulate_and_solve_give_the_same_unilateral_crossing():
    s = rough_d_e()
    assert s.run.contact == "unilateral"
    a, b = vbi_cosim.simulate(s), vbi_cosim.solve(s)
    assert a.info["contact"] == b.info["contact"] == "unilateral"
    assert a.info["lift_offs"] == b.info["lift_offs"] > 0
    for name in a.arrays:
        np.testing.assert_array_equal(a[name], b[name])
    # an airborne wheel carries no force: the linear tyre's pull is gone
    assert min(np.min(a[f"{w}_force"]) for w in a.info["wheel_names"]) >= 0.0


def test_simulate_with_linear_tyres_is_the_linear_solver():
    s = rough_d_e()
    s = replace(s, run=replace(s.run, contact="linear"))
    a, ref = vbi_cosim.simulate(s), simulate_vbi(crossing(s))
    for name in ref.arrays:
        np.testing.assert_array_equal(a[name], ref[name])
    assert min(np.min(a[f"{w}_force"]) for w in a.info["wheel_names"]) < 0.0


def test_the_impact_factor_from_public_names_one_run_and_batched():
    """The IM of one crossing (simulate + static_crossing) equals the batched
    Monte Carlo's for the same road seed (its equivalence bound, 1e-9), and the
    study's seed rule is the SeedSequence one."""
    s = vbi_cosim.teesta()
    seeds = vbi_cosim.realisation_seeds(2021, 2)
    assert seeds[1] == int(np.random.SeedSequence([2021, 1]).generate_state(1)[0])
    s = replace(s, road=replace(s.road, road_class="B-C"))
    static = vbi_cosim.static_crossing(s)
    np.testing.assert_array_equal(static["midspan_displacement"],
                                  vbi_cosim.static_crossing(crossing(s))["midspan_displacement"])
    batched = vbi_cosim.simulate_maxima(s, vbi_cosim.random_profiles(s.road, seeds),
                                        seeds=seeds).impact_factors(static)["midspan"]
    for seed, im in zip(seeds, batched):
        one = vbi_cosim.simulate(replace(s, road=replace(s.road, seed=seed)))
        assert abs(vbi_cosim.impact_factors(one, static)["midspan"] - im) < 1e-9
        assert im > 0.0
