"""``vbi-cosim simulate --method cosim`` end to end through the installed entry point.

The children find the FMUs through ``--fmu-dir`` or, for the build test, a
per-user cache of their own (``VBI_COSIM_FMU_CACHE``), so these tests neither
write into the user's cache nor depend on its state.

Truth: the monolithic Newmark solver at dt = 10 ms. Jacobi with constant
extrapolation at h = 10 ms is first order in h; measured: midspan dynamic
maximum 6.8172 mm (cosim) vs 6.8229 mm (monolithic), 0.083 % of the deflection.
"""
import json
import os
import subprocess

import pytest
from entry_point import VBI_COSIM

EXE = VBI_COSIM
pytestmark = pytest.mark.skipif(EXE is None, reason="vbi-cosim not installed")

COSIM = ["simulate", "--method", "cosim", "--coupling", "jacobi", "--step", "0.01",
         "--dt", "0.01", "--modes", "4"]
MONO = ["simulate", "--dt", "0.01", "--modes", "4"]
BUILDING = "(sources changed or not built)"
"""The end of the line a build announces (``build.ensure_fmus``/``ensure_specs``)."""

def run(args, cwd, cache):
    env = dict(os.environ, VBI_COSIM_FMU_CACHE=str(cache))
    return subprocess.run([EXE, *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=180, stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def runs(built, tmp_path_factory):
    work = tmp_path_factory.mktemp("cli-cosim")
    fmu_dir = next(iter(built.values())).parent
    cosim = run([*COSIM, "--fmu-dir", str(fmu_dir), "--out", str(work / "cosim")], work,
                work / "unused-cache")
    mono = run([*MONO, "--out", str(work / "mono")], work, work / "unused-cache")
    return work, cosim, mono


def test_cosim_jacobi_exit_0_and_summary_keys(runs):
    work, cosim, _ = runs
    assert cosim.returncode == 0, cosim.stderr
    assert "Traceback" not in cosim.stderr
    s = json.loads((work / "cosim" / "summary.json").read_text())
    assert s["method"] == "cosim"
    assert s["coupling"] == "jacobi"
    assert s["step"] == pytest.approx(0.01, rel=1e-12)
    it = s["iterations"]
    # approach 50 + span 50 + wheelbase 5.3 m at 80 km/h: ceil(4.7385 / 0.01) steps
    assert it == {"total": 474, "mean": 1.0, "max": 1}
    assert len(s["frequencies_hz"]) == 4
    assert (work / "cosim" / "timeseries.csv").is_file()


def test_cosim_midspan_im_within_1_percent_of_the_monolithic(runs):
    work, cosim, mono = runs
    assert cosim.returncode == 0 and mono.returncode == 0, cosim.stderr + mono.stderr
    c = json.loads((work / "cosim" / "summary.json").read_text())
    m = json.loads((work / "mono" / "summary.json").read_text())
    assert m["method"] == "monolithic" and "coupling" not in m
    # the same static reference (a property of the scenario, not of the solver)
    assert c["static"]["midspan_max_m"] == pytest.approx(m["static"]["midspan_max_m"],
                                                         rel=1e-12)
    dc, dm = c["dynamic"]["midspan_max_m"], m["dynamic"]["midspan_max_m"]
    assert abs(dc - dm) < 0.01 * dm
    # the same in IM terms: IM = w_dyn / w_static - 1, so |dIM| (1 + IM)^-1 < 1 %
    im_c, im_m = c["impact_factor"]["midspan"], m["impact_factor"]["midspan"]
    assert abs(im_c - im_m) < 0.01 * (1 + im_m)
    assert abs(dc - dm) > 0                      # really two different solvers


def test_missing_fmus_are_built_once_into_the_cache_and_it_says_where(tmp_path):
    cache = tmp_path / "empty-cache"
    first = run([*COSIM, "--out", str(tmp_path / "a")], tmp_path, cache)
    assert first.returncode == 0, first.stderr
    fmus = sorted(cache.glob("specs/*/*.fmu"), key=lambda p: p.name)  # a folder per digest
    assert [p.name for p in fmus] == ["ModalBridge_2.fmu", "PlanarVehicle_2.fmu"]
    assert first.stderr.count(BUILDING) == len(fmus), first.stderr
    assert str(cache) in first.stderr
    stamps = {p: p.stat().st_mtime_ns for p in fmus}
    second = run([*COSIM, "--out", str(tmp_path / "b")], tmp_path, cache)
    assert second.returncode == 0, second.stderr
    assert BUILDING not in second.stderr
    assert {p: p.stat().st_mtime_ns for p in cache.glob("specs/*/*.fmu")} == stamps
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert a["dynamic"] == b["dynamic"]          # freshly built = cached FMUs
