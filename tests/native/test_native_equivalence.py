"""Native FMUs against the independent truths: the monolithic solver (one Newmark
system of all DOFs) through our master's iterated coupling, and the pythonfmu
twins (the same partitioned scheme in Python) in the same coupling.

Iterated to 1e-10 at the same step, the partitioned scheme is the monolithic
one; the native FMUs must give it to 1e-9 (measured 3e-11 .. 1.4e-10, exactly
the twins' errors; the continuous girder's body acceleration 7e-9, as the
twins'), FMI 2.0 and 3.0 alike. The unilateral bump is not round-off: the vehicle FMU locates the
switches on its inputs interpolated across the step while the monolithic solver
splits its step with the exact road (O(h^2), measured 2.5e-5 at 1 ms for the
twin), so there the native FMUs are held to the twin, which runs the same
located-step rule, and to the twin's bound against the monolithic solver.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from native_helpers import needs_gcc, rel_error

pytestmark = needs_gcc

ROUND_OFF_CASES = ("half-car-AB", "eu-5-axle", "continuous-3", "two-lane-meeting")


def _shared(r, mono):
    return [k for k in mono.keys() if k in r.keys() and k != "q"]


@pytest.fixture(scope="module")
def monolithic(cases):
    from vbi_cosim.solvers import solve
    memo = {}

    def get(name):
        if name not in memo:
            memo[name] = solve(cases[name], "monolithic")
        return memo[name]
    return get


SLOW = pytest.mark.skipif(not os.environ.get("VBI_SLOW"), reason="slow: set VBI_SLOW=1")
COUPLED = [(n, "2") for n in ROUND_OFF_CASES] + [
    ("half-car-AB", "3"), ("eu-5-axle", "3"),
    pytest.param("continuous-3", "3", marks=SLOW), pytest.param("two-lane-meeting", "3", marks=SLOW)]


@pytest.mark.parametrize("name,version", COUPLED)
def test_iterated_native_coupling_is_the_monolithic_solver(cases, native_fmus, monolithic,
                                                           name, version):
    from vbi_cosim.fmus.native import system
    r = system.simulate(cases[name], native_fmus(name, version))
    mono = monolithic(name)
    assert r.success, r.message
    np.testing.assert_allclose(r.t, mono.t, rtol=0, atol=1e-12)
    names = _shared(r, mono)
    assert len(names) >= 14, names
    errors = {k: rel_error(r[k], mono[k]) for k in names}
    tol = {"continuous-3": 1e-8}.get(name, 1e-9)
    worst = max(errors.items(), key=lambda kv: kv[1])
    assert worst[1] < tol, worst


def test_pier_moment_of_the_continuous_girder(cases, native_fmus, monolithic):
    """The hogging moment over the first pier and the other load effects of the
    native bridge (mode-acceleration corrected) = the exact FE effects of the
    monolithic solution (``load_effects.effect_arrays``)."""
    from vbi_cosim.core import load_effects, modal
    from vbi_cosim.fmus.native import system
    s = cases["continuous-3"]
    r = system.simulate(s, native_fmus("continuous-3", "2"))
    mono = monolithic("continuous-3")
    effects = load_effects.load_effects(s.bridge, modal.modal_basis(s.bridge))
    truth = load_effects.effect_arrays(effects, mono, corrected=True)
    assert truth["support_1_moment"].min() < 0
    for name, exact in truth.items():
        assert rel_error(r[name], exact) < 1e-8, name


@pytest.mark.parametrize("name", ["half-car-AB", "bump-lift-off"] + [
    pytest.param(n, marks=SLOW) for n in ROUND_OFF_CASES[1:]])
def test_native_equals_the_pythonfmu_twin(cases, native_fmus, name):
    """Native FMUs and the pythonfmu twins (in this process) in the same iterated
    coupling: the same arithmetic, so the iterations take the same path and the
    results agree to round-off (measured 3e-13 .. 2e-12; the unilateral bump
    8e-11, its switches located to the event tolerance). The truck,
    girder and meeting cases run with ``VBI_SLOW=1`` (the twins in Python are
    the slow part; each native FMU is held to its twin open loop in
    test_native_steps)."""
    from vbi_cosim.fmus.native import system
    from vbi_cosim.master.vbi import simulate
    s = cases[name]
    native = system.simulate(s, native_fmus(name, "2"))
    twin = simulate(s, coupling="iterative", roughness_from="fmu", slaves="in-process")
    names = [k for k in twin.keys() if k in native.keys() and k != "q"]
    assert len(names) >= 14
    errors = {k: rel_error(native[k], twin[k]) for k in names}
    worst = max(errors.items(), key=lambda kv: kv[1])
    assert worst[1] < (1e-9 if name == "bump-lift-off" else 1e-10), worst
    if name == "bump-lift-off":
        assert native.info["lift_offs"] == twin.info["lift_offs"] == 2


@pytest.mark.parametrize("version", ["2", "3"])
def test_unilateral_bump_lifts_both_wheels_as_the_monolithic_solver(cases, native_fmus,
                                                                    monolithic, version):
    """Both wheels leave the road once each (as in the monolithic solver); no
    force is negative; the forces and DOFs agree to the twin's O(h^2) bound."""
    from vbi_cosim.fmus.native import system
    r = system.simulate(cases["bump-lift-off"], native_fmus("bump-lift-off", version))
    mono = monolithic("bump-lift-off")
    assert mono.info["lift_offs"] == r.info["lift_offs"] == 2
    for w in mono.info["wheel_names"]:
        assert np.all(r[f"{w}_force"] >= 0.0)
        assert np.any(r[f"{w}_contact"] == 0.0) if f"{w}_contact" in r.keys() else True
    names = [f"{w}_force" for w in mono.info["wheel_names"]] + ["midspan_displacement", "y_s",
                                                                 "y_t1", "y_t2"]
    assert max(rel_error(r[n], mono[n]) for n in names) < 5e-5
