"""Packing isolation: a built FMU runs on its own packed code only.

A child Python (``-I``: no PYTHONPATH, no user site, no script folder on
sys.path), started outside the repository, strips every sys.path entry inside the
repository, removes the setuptools editable-install finder from sys.meta_path and
puts a guard first on sys.meta_path that refuses (and records) every import of
``vbi_cosim``, ``fmus`` and ``master`` by those names: an FMU imports its code
only as its private package. It then runs a *copy* of the FMU with
``fmpy.simulate_fmu`` and reports where each module came from.

Truth for the vehicle on a rigid, smooth road in static equilibrium (H20-44:
m_s = 17 000 kg, m_t1 = 600 kg, m_t2 = 1 000 kg, a1 = 3.8 m, a2 = 1.5 m,
a = 5.3 m, g = 9.81): W1 = (m_s a2 / a + m_t1) g = 53 085.06 N,
W2 = (m_s a1 / a + m_t2) g = 129 380.94 N.
"""
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vbi_cosim.fmus import interface

REPO = Path(__file__).resolve().parents[2]
G = 9.81

CHILD = r'''
import importlib.abc, importlib.machinery, json, os, sys
repo, unzipped, stop = sys.argv[1], sys.argv[2], float(sys.argv[3])
res = os.path.realpath(os.path.join(unzipped, "resources"))
sys.path[:] = [p for p in sys.path if p and not p.startswith("__editable__")
               and not os.path.realpath(p).startswith(os.path.realpath(repo))]
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in repr(f).lower()]
GUARDED = ("vbi_cosim", "fmus", "master")
refused = []

class Guard(importlib.abc.MetaPathFinder):
    """Refuse our packages by their public names: the FMU must not need them."""
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] not in GUARDED:
            return None
        refused.append(name)
        raise ModuleNotFoundError(f"No module named {name!r} (guard)", name=name)


sys.meta_path.insert(0, Guard())
from fmpy import simulate_fmu
outputs = json.loads(sys.argv[4]) if len(sys.argv) > 4 else [
    "front_contact_force", "rear_contact_force", "y_s", "theta", "y_t1", "y_t2",
    "front_axle_position"]
start = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
r = simulate_fmu(unzipped, start_time=0.0, stop_time=stop, step_size=1e-3,
                 output_interval=1e-3, debug_logging=False, output=outputs,
                 start_values=start)
mods = {n: getattr(m, "__file__", None) for n, m in list(sys.modules.items())
        if os.path.realpath(getattr(m, "__file__", None) or "/").startswith(res + os.sep)}
print(json.dumps({"refused": refused, "package": open(os.path.join(res, "slavemodule.txt")).read(),
                  "resources": res, "modules": mods,
                  **{k: r[k].tolist() for k in r.dtype.names}}), flush=True)
'''


@pytest.fixture(scope="module")
def isolated_run(built, tmp_path_factory):
    from fmpy import extract
    assert importlib.util.find_spec("vbi_cosim") is not None   # installed here ...
    work = tmp_path_factory.mktemp("isolated")
    fmu = shutil.copy2(built[interface.VEHICLE], work / "HalfCarVehicle.fmu")
    unzipped = extract(str(fmu), unzipdir=str(work / "unzipped"))
    done = subprocess.run([sys.executable, "-I", "-c", CHILD, str(REPO), unzipped, "0.3"],
                          cwd=work, capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_fmu_imports_only_its_private_package(isolated_run):
    r = isolated_run
    assert r["refused"] == []                  # never asked for vbi_cosim, fmus, master
    entry = r["package"]                       # <package>_fmu
    package = entry.removesuffix("_fmu")
    assert package.startswith("vbi_halfcarvehicle_") and len(package) == 31
    mods = r["modules"]
    assert f"{package}.core.vehicle" in mods and f"{package}.vehicle_fmu" in mods
    ours = {n for n in mods if n.split(".")[0] != "pythonfmu"}
    assert ours and all(n == entry or n == package or n.startswith(package + ".")
                        for n in ours), sorted(ours)
    assert str(REPO) not in json.dumps(mods)


def test_static_axle_loads_in_the_isolated_fmu(isolated_run):
    r = isolated_run
    w1 = (17000 * 1.5 / 5.3 + 600) * G
    w2 = (17000 * 3.8 / 5.3 + 1000) * G
    assert round(w1) == 53085 and round(w2) == 129381
    assert len(r["time"]) == 301
    np.testing.assert_allclose(r["front_contact_force"], w1, rtol=1e-12)
    np.testing.assert_allclose(r["rear_contact_force"], w2, rtol=1e-12)
    for dof in ("y_s", "theta", "y_t1", "y_t2"):
        assert np.max(np.abs(r[dof])) < 1e-15, dof
    np.testing.assert_allclose(r["front_axle_position"],
                               -50 + 80 / 3.6 * np.asarray(r["time"]), atol=1e-9)


def test_the_layout_bridge_runs_isolated_from_its_resources(built_continuous, tmp_path):
    """The continuous-3 ModalBridge (bridge.json in its resources) in the guarded
    child: a force P = 100 kN held at the middle of the 40 m span from t0 keeps the
    deck in static equilibrium, so each corrected effect is the FE static one,
    here exact (nodes at the load and the supports). Three-moment equation,
    30 + 40 + 30 m, constant EI, symmetric: M1 (2 (30 + 40) + 40) = -3 P 40^2 / 8,
    M1 = M2 = -P 10 / 3; the midspan moment P 40 / 4 + M1; the end reaction
    M1 / 30 (up +)."""
    from fmpy import extract
    unzipped = extract(str(shutil.copy2(built_continuous[1], tmp_path / "B.fmu")),
                       unzipdir=str(tmp_path / "unzipped"))
    outputs = ["support_1_moment", "support_2_moment", "midspan_2_moment",
               "support_0_reaction"]
    start = {"p1_position": 50.0, "p1_contact_force": 1e5, "p2_position": -10.0}
    done = subprocess.run([sys.executable, "-I", "-c", CHILD, str(REPO), unzipped, "0.1",
                           json.dumps(outputs), json.dumps(start)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-3000:]
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["refused"] == []
    package = r["package"].removesuffix("_fmu")
    assert package.startswith("vbi_modalbridge_")
    assert all(n.split(".")[0] in ("pythonfmu", package, r["package"]) for n in r["modules"])
    p = 1e5
    m1 = -p * 10 / 3
    for name, exact in (("support_1_moment", m1), ("support_2_moment", m1),
                        ("midspan_2_moment", p * 40 / 4 + m1),
                        ("support_0_reaction", m1 / 30)):
        np.testing.assert_allclose(r[name], exact, rtol=1e-9, err_msg=name)


def test_the_planar_vehicle_runs_isolated_in_static_equilibrium(built_planar, tmp_path):
    """The eu-5-axle PlanarVehicle (tractor + tridem semitrailer, built with the
    truck's values) in the guarded child, on a rigid flat road: it stays in
    static equilibrium, so its DOFs stay 0 and its five tyre forces carry its
    weight, sum m g with the total mass 4500 + 31450 + 700 + 1100 + 3 x 750 =
    40 000 kg (the tridem's shares depend on the springs: statically
    indeterminate, so only the sum is a closed form); axle i sits its offset
    behind the front axle, which starts at -50 m and runs at 80 km/h."""
    from fmpy import extract
    vehicle, path = built_planar
    unzipped = extract(str(shutil.copy2(path, tmp_path / "V.fmu")),
                       unzipdir=str(tmp_path / "unzipped"))
    forces = [f"axle{i}_contact_force" for i in range(1, 6)]
    outputs = forces + ["axle5_position", "y_s", "theta", "theta_2", "y_t3"]
    done = subprocess.run([sys.executable, "-I", "-c", CHILD, str(REPO), unzipped, "0.2",
                           json.dumps(outputs)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-3000:]
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["refused"] == []
    package = r["package"].removesuffix("_fmu")
    assert package.startswith("vbi_planarvehicle_")
    assert all(n.split(".")[0] in ("pythonfmu", package, r["package"]) for n in r["modules"])
    total = np.sum([r[f] for f in forces], axis=0)
    np.testing.assert_allclose(total, 40_000 * G, rtol=1e-12)
    assert all(min(r[f]) > 0 for f in forces)
    for dof in ("y_s", "theta", "theta_2", "y_t3"):
        assert np.max(np.abs(r[dof])) < 1e-14, dof
    np.testing.assert_allclose(r["axle5_position"], -50 + 80 / 3.6 * np.asarray(r["time"])
                               - vehicle.axle_offsets[4], atol=1e-9)


def test_negative_control_without_its_packed_core_the_fmu_says_what_is_missing(
        built, tmp_path):
    """Without the packed copy of vbi_cosim the FMU cannot run (the guard hides the
    installed one), and fmi2Instantiate fails with a log line naming the module,
    with logging off."""
    from fmpy import extract
    unzipped = Path(extract(str(built[interface.VEHICLE]), unzipdir=str(tmp_path / "u")))
    package = (unzipped / "resources" / "slavemodule.txt").read_text().removesuffix("_fmu")
    shutil.rmtree(unzipped / "resources" / package / "core")
    done = subprocess.run([sys.executable, "-I", "-c", CHILD, str(REPO), str(unzipped), "0.01"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert done.returncode != 0
    assert "Failed to instantiate model" in done.stderr
    assert f"lacks '{package}.core'" in done.stdout, done.stdout[-2000:]


# --------------------------------------------------------- several FMUs, one host
HOST = r'''
import json, sys, types
from pathlib import Path
# the host's own modules under the names our FMUs once used
for name in ("interface", "vbi_cosim", "vbi_fmu_base", "vbi_subsystems"):
    sys.modules[name] = types.ModuleType(name, "the host's own")
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

def final(path, **kw):
    r = simulate_fmu(path, stop_time=0.01, step_size=1e-3, **kw)
    return {n: float(r[n][-1]) for n in r.dtype.names}

def instance(path):
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="i")
    s.instantiate(); s.setupExperiment(startTime=0.0)
    s.enterInitializationMode(); s.exitInitializationMode()
    s.doStep(0.0, 1e-3)
    refs = {v.name: v.valueReference for v in md.modelVariables if v.type == "Real"}
    return s, refs

paths = json.loads(sys.argv[1])
out = {"sequential": [final(p) for p in paths],
       "again": final(paths[0])}            # its first extraction is deleted by now
slaves = [instance(p) for p in paths]        # all at once
out["at_once"] = [dict(zip(refs, s.getReal(list(refs.values())))) for s, refs in slaves]
for s, _ in slaves:
    s.terminate(); s.freeInstance()
out["host_modules_intact"] = all(sys.modules[n].__doc__ == "the host's own"
                                 for n in ("interface", "vbi_cosim"))
def extracted(m):                            # from an FMU's resources, not this Python
    f = getattr(m, "__file__", None) or ""
    return "/resources/" in f and not f.startswith((sys.prefix, sys.base_prefix))
out["modules"] = sorted(n for n, m in sys.modules.items() if extracted(m))
print(json.dumps(out))
'''


def _host(paths, tmp_path):
    done = subprocess.run([sys.executable, "-c", HOST, json.dumps([str(p) for p in paths])],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def _static_loads(g=G):
    return (17000 * 1.5 / 5.3 + 600) * g, (17000 * 3.8 / 5.3 + 1000) * g


def test_all_three_fmus_in_one_host_that_has_modules_of_the_same_names(built, tmp_path):
    paths = [built[m] for m in interface.FMU_NAMES]
    r = _host(paths, tmp_path)
    w1, w2 = _static_loads()
    for vehicle in (r["sequential"][0], r["again"], r["at_once"][0]):
        assert vehicle["front_contact_force"] == pytest.approx(w1, rel=1e-12)
        assert vehicle["rear_contact_force"] == pytest.approx(w2, rel=1e-12)
    for bridge in (r["sequential"][1], r["at_once"][1]):       # no load: no deflection
        assert bridge["midspan_deflection"] == 0.0
    for road in (r["sequential"][2], r["at_once"][2]):         # road class "none"
        assert road["front_elevation"] == road["rear_elevation"] == 0.0
    assert r["host_modules_intact"]
    tops = {n.split(".")[0] for n in r["modules"]}
    assert tops - {"pythonfmu"}, r["modules"]
    private = re.compile(r"vbi_[a-z]+_[0-9a-f]{12}(_fmu)?")
    assert all(t == "pythonfmu" or private.fullmatch(t) for t in tops), sorted(tops)
    assert len(tops) == 7                      # pythonfmu + 3 x (package, entry)


def test_two_builds_of_different_sources_run_side_by_side(built, tmp_path):
    """A copy of the sources with one changed line (g = 9.80 instead of 9.81) built
    beside the installed one: one process runs both, each its own code."""
    core = tmp_path / "core"                          # a changed copy of the core
    shutil.copytree(REPO / "vbi_cosim" / "core", core,
                    ignore=shutil.ignore_patterns("__pycache__"))
    params = core / "params" / "checks.py"          # where GRAVITY is
    text = params.read_text()
    assert text.count("GRAVITY = 9.81") == 1
    params.write_text(text.replace("GRAVITY = 9.81", "GRAVITY = 9.80"))
    code = ("import sys; from pathlib import Path; from vbi_cosim.fmus import build, packing; "
            "packing.core_dir = lambda: Path(sys.argv[2]); build.build_fmus(sys.argv[1])")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "other"), str(core)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    other = tmp_path / "other" / "HalfCarVehicle.fmu"
    r = _host([built[interface.VEHICLE], other], tmp_path)
    ours, theirs = r["at_once"]
    assert ours["front_contact_force"] == pytest.approx(_static_loads(9.81)[0], rel=1e-12)
    assert theirs["front_contact_force"] == pytest.approx(_static_loads(9.80)[0], rel=1e-12)
    assert len({n.split(".")[0] for n in r["modules"]} - {"pythonfmu"}) == 4  # 2 x (package, entry)


MISSING = r'''
import ctypes, json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
md = read_model_description(sys.argv[1])
unzipped = extract(sys.argv[1])
for name in [n for n in sys.modules if n.split(".")[0] == sys.argv[2]]:
    del sys.modules[name]
sys.modules[sys.argv[2]] = None          # from here on, this Python lacks the package
lines = []
def logger(env, name, status, category, message):
    lines.append((status, message.decode()))
callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(logger)
callbacks.allocateMemory = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)(
    lambda n, size: ctypes.cast(ctypes.create_string_buffer(n * size), ctypes.c_void_p).value)
callbacks.freeMemory = ctypes.CFUNCTYPE(None, ctypes.c_void_p)(lambda p: None)
s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="inst")
try:
    s.instantiate(callbacks=callbacks, loggingOn=False)
    ok = True
except Exception:
    ok = False
print(json.dumps({"instantiated": ok, "lines": lines}))
'''


@pytest.mark.parametrize("which", ["default", "layout", "planar"])
@pytest.mark.parametrize("package", ["numpy", "scipy"])
def test_a_host_without_numpy_or_scipy_is_told_at_instantiate_with_logging_off(
        built, built_continuous, built_planar, tmp_path, package, which):
    fmu = {"default": built[interface.BRIDGE], "layout": built_continuous[1],
           "planar": built_planar[1]}[which]
    done = subprocess.run([sys.executable, "-c", MISSING, str(fmu),
                           package], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-2000:]
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["instantiated"] is False
    FMI2_ERROR = 3
    assert [s for s, _ in r["lines"]] == [FMI2_ERROR], r["lines"]
    assert f"lacks '{package}'" in r["lines"][0][1] and "numpy and scipy" in r["lines"][0][1]
