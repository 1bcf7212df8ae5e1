"""The native SSP (``export-ssp --native``) in third-party FMI hosts, each row
against our monolithic Newmark solver, with the interoperability matrix's
scenario and criterion (tests/fmus/test_interop_matrix.py): Teesta, class A-B,
h = 2 ms, the maxima of |midspan deflection| and of the contact forces while
their axle is on the span, |host / monolithic - 1| <= 2 e_J + 1e-4 with e_J the
error of our own master's Jacobi coupling of the same native FMUs at the same h.

The hosts run with no Python in their process for the FMUs: the native FMUs'
binaries need no libpython (checked in test_native_hosts), the ecos command line
runs them with no LD_PRELOAD and no ``--native-host`` (LD_LIBRARY_PATH names only
ecos's own libtbb), libcosim and the toolbox's container load the same binaries.
A row skips with the reason when its host is not installed.
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from native_helpers import needs_gcc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmus"))
import interop_hosts as hosts  # noqa: E402  (the runners of the interoperability matrix)

pytestmark = needs_gcc
H = 0.002


def _scenario():
    import dataclasses
    from vbi_cosim.core.presets import teesta
    s = teesta()
    return dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="A-B"),
                               run=dataclasses.replace(s.run, time_step=H))


def _maxima(scenario, t, midspan, front, rear):
    v, a = scenario.run.speed, scenario.road.approach
    span, wheelbase = scenario.bridge.span, scenario.vehicle.wheelbase
    x = -a + v * np.asarray(t)
    on_front, on_rear = (x >= 0) & (x <= span), (x - wheelbase >= 0) & (x - wheelbase <= span)
    return {"midspan": float(np.abs(midspan).max()),
            "front": float(np.abs(np.asarray(front)[on_front]).max()),
            "rear": float(np.abs(np.asarray(rear)[on_rear]).max())}


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    """(scenario, reference, SSP, SSP without system outputs, the FMUs)."""
    from vbi_cosim.fmus.native import system
    from vbi_cosim.fmus.native.ssp import write_native_ssp
    from vbi_cosim.master.vbi import crossing_steps
    from vbi_cosim.solvers import solve
    work = tmp_path_factory.mktemp("native-interop")
    s = _scenario()
    mono = solve(s, "monolithic")
    truth = _maxima(s, mono.t, mono["midspan_displacement"], mono["front_force"],
                    mono["rear_force"])
    paths = system.build_fmus(s, work / "fmus", "2")
    with tempfile.TemporaryDirectory(prefix="vbi-native-") as tmp, hosts.private_temp(Path(tmp)):
        ours = system.simulate(s, paths, coupling="jacobi")
    mine = _maxima(s, ours.t, ours["midspan_displacement"], ours["front_force"],
                   ours["rear_force"])
    e_j = {k: abs(mine[k] / truth[k] - 1) for k in truth}
    reference = dict(scenario=s, truth=truth, e_j=e_j, n=crossing_steps(s, H),
                     elevation=float(np.abs(mono["front_road"]).max()))
    ssp = write_native_ssp(work / "native.ssp", s, system_outputs=True)
    plain = write_native_ssp(work / "native-plain.ssp", s)
    return reference, ssp, plain, paths, work


def _check(run, reference):
    n, s = reference["n"], reference["scenario"]
    t = np.arange(1, n + 1) * H
    for label in ("midspan", "front", "rear"):
        assert len(run.signals[label]) == n and np.all(np.isfinite(run.signals[label]))
    got = _maxima(s, t, run.signals["midspan"], run.signals["front"], run.signals["rear"])
    rel = {k: got[k] / reference["truth"][k] - 1 for k in got}
    row = (f"{run.host} {run.version} (native FMUs): rel. to monolithic "
           + ", ".join(f"{k} {v:+.2e}" for k, v in rel.items())
           + " (Jacobi e_J " + ", ".join(f"{k} {v:.2e}" for k, v in reference["e_j"].items())
           + ")")
    print(row)
    if "front_elevation" in run.signals:
        applied = float(np.abs(run.signals["front_elevation"]).max())
        assert applied == pytest.approx(reference["elevation"], rel=1e-6, abs=1e-6), row
    return rel, row


def _passes(rel, reference, row):
    for k, e in rel.items():
        assert abs(e) <= 2 * reference["e_j"][k] + 1e-4, (k, row)


def test_fmpy_ssp(native):
    reference, ssp, _, _, work = native
    rel, row = _check(hosts.run_fmpy_ssp(ssp, H, reference["n"], work / "fmpy"), reference)
    _passes(rel, reference, row)


def test_libcosim(native):
    pytest.importorskip("libcosimpy")
    reference, _, plain, _, work = native
    rel, row = _check(hosts.run_libcosim(plain, H, reference["n"], work / "libcosim"),
                      reference)
    _passes(rel, reference, row)


def test_fmucontainer_of_the_ssp_run_by_fmpy(native):
    pytest.importorskip("fmu_manipulation_toolbox")
    reference, ssp, _, _, work = native
    rel, row = _check(hosts.run_container_ssp(ssp, H, reference["n"], work / "container"),
                      reference)
    _passes(rel, reference, row)


def test_ecos_command_line_without_preload_or_native_host(native):
    """The native host loads the native FMUs as they are (no link_libpython, no
    variable for Python) and runs the scenario (its road applied). Its maxima
    are reported, not held to the Jacobi tolerance: with the pythonfmu FMUs ecos
    0.7.2 is +0.9 % / +0.7 % off on the contact forces (test_interop_matrix's
    ECOS_OFF), which the row prints for the native FMUs too."""
    why = hosts.ecos_missing()
    if why:
        pytest.skip(why)
    reference, _, plain, _, work = native
    run = hosts.run_ecos_cli(plain, H, reference["n"], work / "ecos")
    rel, row = _check(run, reference)
    assert abs(rel["midspan"]) <= 2 * reference["e_j"]["midspan"] + 1e-4, row
