"""Interoperability matrix: the exported VBI system in third-party FMI
hosts, each row against our monolithic Newmark solver.

Scenario: the Teesta preset (50 m span, H20-44 half-car at 80 km/h, 10 modes,
40 elements) on a class A-B road (seed 0), full crossing (rear axle off the
span: 2370 steps), communication step h = 2 ms, the monolithic solver at the
same dt = 2 ms. One row per host; a row skips with the reason when its host is
not installed.

Compared: the maxima of |midspan deflection| (whole run) and of |front| and
|rear contact force| while that axle is on the span (0 <= x <= L: the loads
the bridge receives). The contact forces are not compared over the approach
because hosts differ in initialisation: a host that does not pass the connected
values before fmi2ExitInitializationMode (the toolbox's container warns "it is
initialized without the values its inputs get from the loop") starts the
vehicle in equilibrium on a flat road and then steps onto the road's elevation
at x = -approach (7.6 mm here): a contact-force spike of k_t z0 at t = h (front
+4.5 % over the crossing's maximum, measured), gone long before the span.

Tolerance, from the coupling-error order. Every host here is of Jacobi type
with constant extrapolation (all FMUs step from t with the outputs at t), which
is first order in h. Our own master in that mode at the same h is the measured
expectation e_J (per signal; at h = 2 ms: midspan 1.29e-3, front 1.45e-4, rear
1.09e-4 relative to the monolithic maxima, half of that at 1 ms, checked
below). A row passes when |host / monolithic - 1| <= 2 e_J + 1e-4: the
factor 2 leaves room for a host whose O(h) term differs from ours (ordering,
integer clocks, initial pass), the 1e-4 for round-off-sized differences of the
maxima. A host that ran the FMUs' default smooth road instead of the scenario's
misses this by -2.1 % (midspan) and -14 % (front contact force); the sensitivity
test shows it.

The SSP is the one ``vbi-cosim export-ssp`` writes with no option but the
scenario (the system of ``fmus.system_plan.plan``): libcosim, ecos (library and,
with ``--native-host``, command line), fmpy.ssp and our own ``run-ssp`` each run
that file unchanged. Its FMUs carry the scenario's values as start values, so the
hosts that ignore the SSD's ParameterBindings (fmpy.ssp, ecos, the toolbox's
container) run the scenario too. Only the toolbox's container of the SSP needs
system output connectors, so it reads the copy of ``--system-outputs`` (libcosim
and ecos refuse a connection that ends on the system).
"""
from __future__ import annotations

import dataclasses
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

import interop_hosts as hosts

H = 0.002


def _scenario(step=H):
    from vbi_cosim.core.presets import teesta
    s = teesta()
    return dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="A-B"),
                               run=dataclasses.replace(s.run, time_step=step))


def _on_span_maxima(scenario, t, midspan, front, rear):
    """The compared quantities (module docstring), from samples at times ``t``."""
    v, a = scenario.run.speed, scenario.road.approach
    span, wheelbase = scenario.bridge.span, scenario.vehicle.wheelbase
    x_front = -a + v * np.asarray(t)
    on_front = (x_front >= 0) & (x_front <= span)
    on_rear = (x_front - wheelbase >= 0) & (x_front - wheelbase <= span)
    return {"midspan": float(np.abs(midspan).max()),
            "front": float(np.abs(np.asarray(front)[on_front]).max()),
            "rear": float(np.abs(np.asarray(rear)[on_rear]).max())}


def _monolithic(scenario):
    from vbi_cosim.solvers import solve
    m = solve(scenario, "monolithic")
    assert m.success, m.message
    return m


def _our_jacobi(scenario, step, fmu_dir):
    from vbi_cosim.master.vbi import simulate
    # our master extracts its FMUs into the temp folder: a private one, removed
    with tempfile.TemporaryDirectory(prefix="vbi-interop-") as tmp, \
            hosts.private_temp(Path(tmp)):
        r = simulate(scenario, coupling="jacobi", step=step, extrapolation="constant",
                     roughness_from="fmu", fmu_dir=fmu_dir)
    assert r.success, r.message
    return r


def _plan_fmus(scenario):
    """The plan's FMUs {component: path} (built without start values), their
    parameters {component: {name: value}} and connections: what a user's loop or
    the toolbox's own description gets."""
    from vbi_cosim.fmus import system_plan
    from vbi_cosim.fmus.build import ensure_specs
    vbi = system_plan.plan(scenario, roughness_from="fmu")
    paths = ensure_specs([p.spec for p in vbi.parts])
    return ({p.name: paths[p.spec.name] for p in vbi.parts},
            {p.name: p.parameters for p in vbi.parts}, vbi.connections)


def _maxima(scenario, r):
    return _on_span_maxima(scenario, r.t, r["midspan_displacement"], r["front_force"],
                           r["rear_force"])


def _rel(a, b):
    return {k: a[k] / b[k] - 1 for k in b}


@pytest.fixture(scope="module")
def reference(built):
    """The monolithic truth at dt = h and the expected Jacobi error e_J(h)."""
    from vbi_cosim.master.vbi import crossing_steps
    scenario = _scenario()
    fmu_dir = next(iter(built.values())).parent
    mono = _monolithic(scenario)
    truth = _maxima(scenario, mono)
    e_j = {k: abs(v) for k, v in _rel(_maxima(scenario, _our_jacobi(scenario, H, fmu_dir)),
                                       truth).items()}
    n = crossing_steps(scenario, H)
    assert len(mono.t) == n + 1
    return dict(scenario=scenario, mono=mono, truth=truth, e_j=e_j, n=n,
                elevation=float(np.abs(mono["front_road"]).max()))


@pytest.fixture(scope="module")
def exported(reference, tmp_path_factory):
    """(folder, the SSP as ``vbi-cosim export-ssp --config`` writes it, the same
    with ``--system-outputs`` for the toolbox's container)."""
    import subprocess
    import sys
    from vbi_cosim.config import resolve_scenario
    work = tmp_path_factory.mktemp("interop-matrix")
    config = work / "scenario.toml"
    config.write_text(f'[road]\nclass = "A-B"\n[run]\ntime_step = {H!r}\n')
    assert resolve_scenario(str(config), "teesta") == reference["scenario"]
    exe = shutil.which("vbi-cosim", path=str(Path(sys.executable).parent)) or \
        shutil.which("vbi-cosim")
    ssps = []
    for name, extra in (("system.ssp", []), ("system-outputs.ssp", ["--system-outputs"])):
        done = subprocess.run([exe, "export-ssp", "--config", str(config), "--out",
                               str(work / name), *extra], capture_output=True, text=True,
                              timeout=600)
        assert done.returncode == 0, done.stderr
        ssps.append(work / name)
    yield work, *ssps
    shutil.rmtree(work, ignore_errors=True)


def test_the_expected_coupling_error_is_first_order_in_h(built, reference):
    """The tolerance model: our Jacobi error at h is twice that at h/2."""
    half = _scenario(H / 2)
    fmu_dir = next(iter(built.values())).parent
    e_half = abs(_maxima(half, _our_jacobi(half, H / 2, fmu_dir))["midspan"]
                 / _maxima(half, _monolithic(half))["midspan"] - 1)
    ratio = reference["e_j"]["midspan"] / e_half
    assert 1.7 < ratio < 2.3, (reference["e_j"], e_half)
    assert 5e-4 < reference["e_j"]["midspan"] < 3e-3       # measured 1.29e-3


def _check_row(run: hosts.HostRun, reference):
    """The row's assertions; the message carries the row of the table."""
    scenario, n = reference["scenario"], reference["n"]
    t = np.arange(1, n + 1) * H
    for label in ("midspan", "front", "rear"):
        assert len(run.signals[label]) == n, (run.host, label, len(run.signals[label]))
        assert np.all(np.isfinite(run.signals[label])), (run.host, label)
    got = _on_span_maxima(scenario, t, run.signals["midspan"], run.signals["front"],
                          run.signals["rear"])
    rel = _rel(got, reference["truth"])
    row = (f"{run.host} {run.version}: midspan {got['midspan'] * 1e3:.4f} mm, front "
           f"{got['front'] / 1e3:.3f} kN, rear {got['rear'] / 1e3:.3f} kN; rel. to "
           f"monolithic {', '.join(f'{k} {v:+.2e}' for k, v in rel.items())}")
    if "front_elevation" in run.signals:      # what the host applied: the road
        applied = float(np.abs(run.signals["front_elevation"]).max())
        row += f"; road under the front wheel max {applied * 1e3:.3f} mm"
        # abs: the ecos command line writes its CSV with 6 decimals (metres)
        assert applied == pytest.approx(reference["elevation"], rel=1e-6, abs=1e-6), \
            f"the host did not run the scenario's road: {row}"
    for k, e in rel.items():
        assert abs(e) <= 2 * reference["e_j"][k] + 1e-4, (k, row)
    print(row)


def test_a_host_that_ran_the_default_road_fails_the_row(built, reference, exported):
    """Sensitivity: the same system with the FMUs' default smooth road (what a
    host that ignores the SSD runs today) misses the tolerance."""
    import dataclasses as dc
    smooth = dc.replace(reference["scenario"],
                        road=dc.replace(reference["scenario"].road, road_class="none"))
    r = _our_jacobi(smooth, H, next(iter(built.values())).parent)
    rel = _rel(_maxima(smooth, r), reference["truth"])
    assert rel["front"] < -0.05 and rel["midspan"] < -0.01, rel
    assert any(abs(e) > 2 * reference["e_j"][k] + 1e-4 for k, e in rel.items())


def _need(module, dist):
    pytest.importorskip(module, reason=f"{dist} not installed (pip install {dist})")


def test_libcosimpy(reference, exported):
    _need("libcosimpy", "libcosimpy")
    work, ssp, _ = exported
    _check_row(hosts.run_libcosim(ssp, H, reference["n"], work / "libcosim"), reference)


def test_fmpy_ssp(reference, exported):
    _need("fmpy.ssp.simulation", "fmpy")
    work, ssp, _ = exported
    _check_row(hosts.run_fmpy_ssp(ssp, H, reference["n"], work / "fmpy-ssp"), reference)


def test_our_master_run_ssp(reference, exported):
    work, ssp, _ = exported
    _check_row(hosts.run_our_master(ssp, H, reference["n"], work / "run-ssp"), reference)


def _need_ecos():
    why = hosts.ecos_missing()
    if why:
        pytest.skip(why)


ECOS_OFF = ("ecos 0.7.2 runs the scenario (its road is applied) but its contact-force "
            "maxima are +0.9 % (front) and +0.7 % (rear) off the monolithic ones, beyond "
            "the Jacobi tolerance (+1.5e-4; its midspan error equals ours): not explained")


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=ECOS_OFF)
def test_ecospy_library(reference, exported):
    _need_ecos()
    work, ssp, _ = exported
    _check_row(hosts.run_ecospy(ssp, H, reference["n"], work / "ecospy"), reference)


def test_fmucontainer_from_the_ssp_run_by_fmpy(reference, exported):
    _need("fmu_manipulation_toolbox", "fmu-manipulation-toolbox")
    work, _, with_outputs = exported
    _check_row(hosts.run_container_ssp(with_outputs, H, reference["n"],
                                       work / "container-ssp"), reference)


def test_fmucontainer_from_the_fmus_with_start_values_run_by_fmpy(built, reference,
                                                                   exported):
    """The toolbox's own description format, with the scenario's values as START
    rules: the container host is given the scenario explicitly."""
    _need("fmu_manipulation_toolbox", "fmu-manipulation-toolbox")
    work, _, _ = exported
    fmus, parameters, connections = _plan_fmus(reference["scenario"])
    run = hosts.run_container_csv(fmus, parameters, connections, H, reference["n"],
                                  work / "container-csv")
    _check_row(run, reference)


# --- native hosts: FMUs linked to libpython ----------------------------------------

@pytest.fixture(scope="module")
def linked(reference, exported):
    """The SSP of ``export-ssp --native-host`` (FMUs made loadable by native
    hosts) and its FMUs {model identifier: path}, extracted."""
    import zipfile
    from vbi_cosim.fmus.ssp_export import write_ssp
    work, _, _ = exported
    folder = work / "linked"
    folder.mkdir()
    try:
        ssp = write_ssp(folder / "system.ssp", reference["scenario"], native_host=True)
    except RuntimeError as why:             # a static-build Python, no patchelf
        pytest.skip(str(why))
    fmus = {}
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith(".fmu"):
                path = folder / Path(name).name
                path.write_bytes(z.read(name))
                fmus[path.stem.split("_")[0]] = path
    return fmus, ssp


def _truth_of_the_applied_road(run, reference):
    """The reference of the road the host ran: the scenario's (A-B), or the FMUs'
    default smooth road when the host ignored the SSD (zero elevation)."""
    if float(np.abs(run.signals["front_elevation"]).max()) > 0:
        return reference
    smooth = dataclasses.replace(reference["scenario"], road=dataclasses.replace(
        reference["scenario"].road, road_class="none"))
    return dict(reference, scenario=smooth, elevation=0.0,
                truth=_maxima(smooth, _monolithic(smooth)))


@pytest.fixture(scope="module")
def ecos_cli_run(reference, linked, exported):
    """One run of the ecos command line on the SSP of the linked FMUs."""
    _need_ecos()
    work, _, _ = exported
    return hosts.run_ecos_cli(linked[1], H, reference["n"], work / "ecos-cli")


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=ECOS_OFF)
def test_ecos_command_line(reference, ecos_cli_run):
    _check_row(ecos_cli_run, reference)


def test_ecos_command_line_runs_the_linked_fmus_without_any_variable_for_python(
        reference, ecos_cli_run):
    """The native host: no PYTHONHOME, PYTHONPATH, LD_PRELOAD (the runner removes
    them from the child's environment; LD_LIBRARY_PATH only names ecos's own
    libtbb). It loads the FMUs, runs every step with finite outputs and applies
    the scenario's road (its numbers: test_ecos_command_line)."""
    for label in ("midspan", "front", "rear"):
        values = ecos_cli_run.signals[label]
        assert len(values) == reference["n"] and np.all(np.isfinite(values)), label
    applied = float(np.abs(ecos_cli_run.signals["front_elevation"]).max())
    assert applied == pytest.approx(reference["elevation"], abs=1e-6)


def test_a_python_host_still_runs_the_linked_fmus_with_its_own_libpython(
        reference, linked, exported):
    """fmpy.ssp in this (shared-build) Python: the DT_NEEDED soname is satisfied by
    the library this interpreter already loaded, so one libpython is mapped, and
    the numbers are right for the road it ran."""
    import sysconfig
    work, _, _ = exported
    run = hosts.run_fmpy_ssp(linked[1], H, reference["n"], work / "fmpy-ssp-linked")
    mapped = {line.split()[-1] for line in open("/proc/self/maps") if "libpython" in line}
    own = (sysconfig.get_config_var("LIBDIR") + "/" + sysconfig.get_config_var("INSTSONAME"))
    assert {Path(p).resolve() for p in mapped} == {Path(own).resolve()}, mapped
    _check_row(run, _truth_of_the_applied_road(run, reference))


def test_link_libpython_writes_the_dependency_and_keeps_the_fmu_valid(linked):
    import subprocess
    import zipfile
    from fmpy import read_model_description
    import sysconfig
    from vbi_cosim.fmus import native_host
    from vbi_cosim.fmus.native_host import patchelf_command
    fmus, _ = linked
    for model, path in fmus.items():
        read_model_description(str(path), validate=True)
        before = path.read_bytes()
        assert native_host.link_libpython(path) == path and path.read_bytes() == before
        with zipfile.ZipFile(path) as z:
            binary = z.read(f"binaries/linux64/{model}.so")
        so = path.with_suffix(".so")
        so.write_bytes(binary)
        needed = subprocess.run([patchelf_command(), "--print-needed", str(so)], check=True,
                                capture_output=True, text=True).stdout.split()
        rpath = subprocess.run([patchelf_command(), "--print-rpath", str(so)], check=True,
                               capture_output=True, text=True).stdout.strip()
        so.unlink()
        assert sysconfig.get_config_var("INSTSONAME") in needed
        assert rpath == sysconfig.get_config_var("LIBDIR")


def test_link_libpython_refuses_a_static_build_and_says_what_is_missing(built, tmp_path,
                                                                        monkeypatch):
    import sysconfig
    from vbi_cosim.fmus import native_host
    fmu = tmp_path / "RoadProfile.fmu"
    shutil.copy2(built["RoadProfile"], fmu)
    before = fmu.read_bytes()
    real = sysconfig.get_config_var
    monkeypatch.setattr(sysconfig, "get_config_var",
                        lambda k: 0 if k == "Py_ENABLE_SHARED" else real(k))
    with pytest.raises(RuntimeError, match="shared-library build"):
        native_host.link_libpython(fmu)
    monkeypatch.setattr(sysconfig, "get_config_var", real)
    monkeypatch.setattr(native_host.shutil, "which", lambda *a, **k: None)
    with pytest.raises(RuntimeError, match="pip install patchelf"):
        native_host.link_libpython(fmu)
    assert fmu.read_bytes() == before


def test_fmpy_driving_the_three_fmus(reference, exported):
    """fmpy as a user's script uses it: three FMU2Slave objects, the scenario's
    values set as parameters, a Jacobi loop (the runner's docstring)."""
    work, _, _ = exported
    fmus, parameters, connections = _plan_fmus(reference["scenario"])
    run = hosts.run_fmpy_components(fmus, parameters, connections, hosts.SIGNALS, H,
                                    reference["n"], work / "fmpy-system")
    _check_row(run, reference)


def test_input_timing_over_a_sharp_bump_in_fmpy(tmp_path):
    """What a Jacobi host sees against the continuous (monolithic) reference: a
    20 mm x 0.5 m cosine bump at x = 2 m on the span, 5 m approach, h = 1 ms,
    fmpy driving the three FMUs. The inputs set before doStep(t, h) act over that
    step (one step), and the road FMU's elevation reported at t + h is the one
    under the axle position it was given at t (one more): the front contact force
    equals the monolithic one two steps earlier, to 0.02 % of its peak. Pointwise
    that is a deviation of 11.5 % of the peak (5.8 % per step); the peak itself
    moves by < 0.02 %. Measured, same bump: 5.8 % at h = 0.5 ms; substeps = 4
    changes nothing (the lag is in the inputs, not in the integration)."""
    from vbi_cosim.core.presets import teesta
    x = np.arange(-12.0, 70.0, 0.01)
    bump = np.where(np.abs(x - 2.0) < 0.25, 0.01 * (1 + np.cos(2 * np.pi * (x - 2.0) / 0.5)),
                    0.0)
    profile = tmp_path / "bump.csv"
    profile.write_text("x,elevation\n" + "".join(f"{a!r},{b!r}\n" for a, b in
                                                 zip(x.tolist(), bump.tolist())))
    s = teesta()
    s = dataclasses.replace(s, road=dataclasses.replace(s.road, profile=str(profile),
                                                        approach=5.0),
                            run=dataclasses.replace(s.run, time_step=0.001))
    n = 450                                   # the rear axle is past the bump
    mono = np.asarray(_monolithic(s)["front_force"])[:n + 1]
    fmus, parameters, connections = _plan_fmus(s)
    run = hosts.run_fmpy_components(fmus, parameters, connections, hosts.SIGNALS, 0.001, n,
                                    tmp_path / "fmpy")
    host, peak = run.signals["front"], np.abs(mono).max()
    dev = {lag: np.abs(host[lag:] - mono[1:n + 1 - lag]).max() / peak for lag in range(4)}
    print("front contact force, max deviation / peak by lag [steps]:", dev,
          "peak", peak, "static", mono[0])
    assert peak > 1.3 * abs(mono[0])          # a sharp bump: +40 % over the static load
    assert dev[2] < 2e-4, dev                 # two steps late, nothing else
    assert dev[1] > 0.03 and dev[0] > 0.06, dev
    assert abs(np.abs(host).max() / peak - 1) < 2e-4


# --- any vehicle: the PlanarVehicle FMU (the 5-axle truck) -------------------------
FIVE_AXLE_SIGNALS = {"midspan": ("bridge", "midspan_deflection"),
                     **{f"axle{i}": ("vehicle", f"axle{i}_contact_force")
                        for i in range(1, 6)}}


def _five_axle_maxima(scenario, r_or_t, signals=None):
    """|midspan| maximum and each axle's |contact force| maximum while it is on
    the span, from a Result or from (times, {label: samples})."""
    from vbi_cosim.core.crossing import traffic_model, wheel_kinematics
    if signals is None:
        t = r_or_t.t
        signals = {"midspan": r_or_t["midspan_displacement"],
                   **{f"axle{i}": r_or_t[f"axle{i}_force"] for i in range(1, 6)}}
    else:
        t = r_or_t
    model, _, wheels = traffic_model(scenario)
    x = wheel_kinematics(scenario, wheels, model).positions(np.asarray(t))
    out = {"midspan": float(np.abs(signals["midspan"]).max())}
    for i in range(1, 6):
        on = (x[:, i - 1] >= 0) & (x[:, i - 1] <= scenario.bridge.span)
        out[f"axle{i}"] = float(np.abs(np.asarray(signals[f"axle{i}"])[on]).max())
    return out


def _five_axle_reference(scenario, ssp):
    """The row reference of a 5-axle SSP: the monolithic maxima and the expected
    Jacobi error e_J of our master at the same step."""
    from vbi_cosim.master.vbi import crossing_steps, simulate
    h = scenario.run.time_step
    truth = _five_axle_maxima(scenario, _monolithic(scenario))
    with tempfile.TemporaryDirectory(prefix="vbi-interop-") as tmp, \
            hosts.private_temp(Path(tmp)):
        ours = simulate(scenario, coupling="jacobi", extrapolation="constant",
                        roughness_from="fmu")
    e_j = {k: abs(v) for k, v in _rel(_five_axle_maxima(scenario, ours), truth).items()}
    return dict(scenario=scenario, ssp=ssp, h=h, n=crossing_steps(scenario, h), truth=truth,
                e_j=e_j)


@pytest.fixture(scope="module")
def five_axle_reference(five_axle_ssp):
    """The 5-axle scenario's SSP (conftest: class A-B, 5 ms; e_J measured: midspan
    5.0e-4, axle forces 3.8e-5 .. 4.3e-3, half of that or less at 2.5 ms)."""
    return _five_axle_reference(*five_axle_ssp)


@pytest.fixture(scope="module")
def five_axle_smooth_reference(five_axle_ssp, tmp_path_factory):
    """The same truck on the smooth deck, its SSP with the road FMU, for
    fmpy.ssp, which starts every connector at 0 (no initialisation pass): on the
    scenario's rough road it starts the truck in equilibrium on a flat road and
    steps it onto the road's 9 mm at x = -3 m at t = h, a start-up bounce that
    the truck's lightly damped suspensions carry onto the span (measured: midspan
    +8 %). The road FMU stays in: without it the vehicle's road inputs are
    unconnected, and fmpy.ssp 0.3.32 then reports them carrying other connectors'
    values (the bridge's p1_deflection and p1_slope, measured) and the run is
    2 % off; with every input connected it equals our Jacobi run to 1e-13."""
    from vbi_cosim.fmus.ssp_export import write_ssp
    scenario = five_axle_ssp[0]
    smooth = dataclasses.replace(scenario, road=dataclasses.replace(scenario.road,
                                                                    road_class="none"))
    ssp = write_ssp(tmp_path_factory.mktemp("eu5-smooth") / "eu5.ssp", smooth)
    return _five_axle_reference(smooth, ssp)


@pytest.mark.parametrize("host", ["libcosimpy", "fmpy.ssp", "fmpy"])
def test_the_five_axle_truck_in(host, request, tmp_path):
    """A row per host for the PlanarVehicle system (vehicle, ModalBridge with 5
    contact points and deck rates, RoadProfile with 5 points and slopes): the same
    tolerance model as the half-car rows, 2 e_J + 1e-4 on the on-span maxima.
    libcosim runs the exported SSP, fmpy.ssp that of the smooth deck
    (``five_axle_smooth_reference`` says why), fmpy drives the FMUs of the rough
    deck in a user's loop."""
    ref = request.getfixturevalue("five_axle_smooth_reference" if host == "fmpy.ssp"
                                  else "five_axle_reference")
    if host == "fmpy.ssp":
        _need("fmpy.ssp.simulation", "fmpy")
        run = hosts.run_fmpy_ssp(ref["ssp"], ref["h"], ref["n"], tmp_path / "host",
                                 signals=FIVE_AXLE_SIGNALS)
    elif host == "libcosimpy":
        _need("libcosimpy", "libcosimpy")
        run = hosts.run_libcosim(ref["ssp"], ref["h"], ref["n"], tmp_path / "host",
                                 signals=FIVE_AXLE_SIGNALS)
    else:
        from vbi_cosim.fmus import system_plan
        from vbi_cosim.fmus.build import ensure_specs
        vbi = system_plan.plan(ref["scenario"], roughness_from="fmu")
        paths = ensure_specs([p.spec for p in vbi.parts])
        run = hosts.run_fmpy_components(
            {p.name: paths[p.spec.name] for p in vbi.parts},
            {p.name: p.parameters for p in vbi.parts}, vbi.connections, FIVE_AXLE_SIGNALS,
            ref["h"], ref["n"], tmp_path / "host")
    assert set(run.signals) == set(FIVE_AXLE_SIGNALS)
    t = np.arange(1, ref["n"] + 1) * ref["h"]
    rel = _rel(_five_axle_maxima(ref["scenario"], t, run.signals), ref["truth"])
    row = f"{run.host} {run.version}, 5-axle truck ({ref['scenario'].road.road_class}): " \
        + ", ".join(f"{k} {v:+.2e}" for k, v in rel.items())
    for k, e in rel.items():
        assert abs(e) <= 2 * ref["e_j"][k] + 1e-4, (k, row)
    print(row)
