"""The VBI system through the master: iterated coupling = monolithic Newmark at
the same step; Jacobi/Gauss-Seidel orders; FMU = in-process; roughness from
the master = RoadProfile FMU; the CLI commands end to end."""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

H = 0.01
NAMES = ("midspan_displacement", "front_displacement", "rear_displacement", "front_force",
         "rear_force", "front_position", "rear_road", "y_s", "theta", "y_t1", "y_t2")


def scenario(road_class="none", h=H):
    from vbi_cosim.core import presets
    s = presets.teesta()
    return dataclasses.replace(s, run=dataclasses.replace(s.run, time_step=h),
                               road=dataclasses.replace(s.road, road_class=road_class, seed=3))


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    from vbi_cosim.fmus.build import ensure_fmus
    out = tmp_path_factory.mktemp("vbi_fmus")
    ensure_fmus(out)
    return out


def rel_error(a, b):
    scale = np.max(np.abs(b))
    return np.max(np.abs(a - b)) / scale if scale > 0 else np.max(np.abs(a - b))


@pytest.mark.parametrize("road,roughness_from", [("none", "master"), ("C", "master"),
                                                 ("C", "fmu")])
def test_iterative_equals_monolithic(fmu_dir, road, roughness_from):
    from vbi_cosim.master.vbi import simulate
    from vbi_cosim.core.monolithic import simulate as monolithic
    s = scenario(road)
    mono = monolithic(s)
    r = simulate(s, coupling="iterative", tolerance=1e-10, roughness_from=roughness_from,
                 fmu_dir=fmu_dir)
    assert r.success, r.message
    assert np.array_equal(r.t, mono.t) or np.allclose(r.t, mono.t, rtol=0, atol=1e-12)
    for name in NAMES:
        if name == "rear_road" and road == "none":
            assert np.all(r[name] == 0.0)
            continue
        assert rel_error(r[name], mono[name]) < 1e-8, name
    assert r.info["coupling"] == "iterative" and r.info["iterations"]["max"] < 20


def test_roughness_from_master_equals_road_fmu(fmu_dir):
    from vbi_cosim.master.vbi import simulate
    s = scenario("C")
    a = simulate(s, coupling="jacobi", extrapolation="linear", roughness_from="master",
                 slaves="in-process", fmu_dir=fmu_dir)
    b = simulate(s, coupling="jacobi", extrapolation="linear", roughness_from="fmu",
                 slaves="in-process", fmu_dir=fmu_dir)
    for name in NAMES:
        assert rel_error(a[name], b[name]) < 1e-12, name


def test_fmu_and_in_process_bit_identical_vbi(fmu_dir):
    from vbi_cosim.master.vbi import simulate
    s = scenario("C")
    a = simulate(s, coupling="gauss-seidel", extrapolation="quadratic", fmu_dir=fmu_dir)
    b = simulate(s, coupling="gauss-seidel", extrapolation="quadratic", slaves="in-process",
                 fmu_dir=fmu_dir)
    for name in a.keys():
        assert np.array_equal(a[name], b[name]), name
    print(f"\nVBI Gauss-Seidel seconds per macro step: FMU {a.info['seconds_per_step']:.2e}, "
          f"in-process {b.info['seconds_per_step']:.2e}")


def test_validate_command_orders(tmp_path):
    """`vbi-cosim validate` end to end; coupling-error orders on the smooth road."""
    done = subprocess.run([sys.executable, "-m", "vbi_cosim.cli.main", "validate",
                           "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert "gauss-seidel" in done.stdout and "iterative" in done.stdout
    study = json.loads((tmp_path / "validation.json").read_text())
    assert (tmp_path / "convergence.png").stat().st_size > 10_000
    o = study["orders"]
    # midspan deflection (a bridge state): the theory's orders for every scheme and order
    for scheme in ("jacobi", "gauss-seidel", "gauss-seidel vehicle-first"):
        for extrapolation, p in (("constant", 1), ("linear", 2), ("quadratic", 3)):
            got = o[f"{scheme}/{extrapolation}"]["midspan_error"][0]
            assert p - 0.2 < got < p + 0.2, (scheme, extrapolation, got)
    # contact forces: theory's orders only when the vehicle gets the fresh deflection
    # (Gauss-Seidel, bridge first); extrapolating the deflection under a wheel across
    # the kink at axle entry/exit limits the max-norm force error to order 1
    for extrapolation, p in (("constant", 1), ("linear", 2), ("quadratic", 3)):
        got = o[f"gauss-seidel/{extrapolation}"]["force_error"][0]
        assert p - 0.3 < got < p + 0.3, (extrapolation, got)
        assert 0.7 < o[f"jacobi/{extrapolation}"]["force_error"][0] < 1.3
    assert study["iterative"]["midspan_error"] < 1e-8
    assert study["iterative"]["force_error"] < 1e-8


def test_run_ssp_command_matches_scripted_system(fmu_dir, tmp_path):
    """The SSP the FMU package exports, run by `vbi-cosim run-ssp` (Jacobi), equals
    the scripted VBI system with the RoadProfile FMU (Jacobi, same step)."""
    from vbi_cosim.master.vbi import crossing_steps, simulate
    ssp = tmp_path / "system.ssp"
    cli = [sys.executable, "-m", "vbi_cosim.cli.main"]
    done = subprocess.run(cli + ["export-ssp", "--out", str(ssp), "--fmu-dir", str(fmu_dir)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    s = scenario("none", h=1e-3)  # the exported SSP is the preset at its own dt
    n = crossing_steps(s, H)
    done = subprocess.run(cli + ["run-ssp", str(ssp), "--stop-time", repr(n * H), "--step",
                                 repr(H), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = np.genfromtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", names=True)
    r = simulate(s, coupling="jacobi", step=H, roughness_from="fmu", fmu_dir=fmu_dir)
    assert np.allclose(data["t_s"], r.t, rtol=0, atol=1e-12)
    assert np.array_equal(data["bridgemidspan_deflection_m"], r["midspan_displacement"])
    assert np.array_equal(data["vehicleaxle1_contact_force_N"], r["front_force"])


def test_bad_input_messages(tmp_path):
    cli = [sys.executable, "-m", "vbi_cosim.cli.main"]
    done = subprocess.run(cli + ["run-ssp", str(tmp_path / "missing.ssp"), "--step", "0.1",
                                 "--stop-time", "1"], capture_output=True, text=True)
    assert done.returncode == 2 and "no such SSP file" in done.stderr
    done = subprocess.run(cli + ["validate", "--steps", "0.01,0.003"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "steps must halve" in done.stderr


def test_scenario_refused_by_an_fmu_is_bad_input(monkeypatch, no_leaks):
    """An FMU that refuses its parameters in initialisation: one ValueError that
    quotes its log line (the CLI's exit 2), not a CosimError traceback."""
    import vbi_cosim.master.vbi.cosim as cosim
    build = cosim.general_system
    monkeypatch.setattr(cosim, "general_system", lambda *a, **k: build(*a, **k).with_parameters(
        "vehicle", body1_mass=-1.0))
    with pytest.raises(ValueError, match="^the co-simulation could not start: vehicle: "
                                         "fmi2ExitInitializationMode failed at t = 0 s .*body1_mass"):
        cosim.simulate(scenario(), coupling="jacobi", slaves="in-process")


def test_the_convergence_figure_keeps_every_series_visible_and_the_legend_off_the_data():
    from vbi_cosim.master.vbi.validation import convergence_figure
    steps = [0.01, 0.005, 0.0025]
    rows = [dict(scheme=s, extrapolation=e, step=h, midspan_error=1e-2 * h,
                 force_error=1e-3 * h)                 # all nine series on one line
            for s in ("jacobi", "gauss-seidel", "gauss-seidel vehicle-first")
            for e in ("constant", "linear", "quadratic") for h in steps]
    fig = convergence_figure({"steps": steps, "rows": rows})
    fig.canvas.draw()
    for ax in fig.axes:
        series = [line for line in ax.get_lines() if line.get_label()[0] != "_"]
        assert len(series) == 9
        looks = {(line.get_color(), line.get_marker(), line.get_linestyle(),
                  line.get_markersize()) for line in series}
        assert len(looks) == 9
    legend, = fig.legends
    box = legend.get_window_extent()
    assert all(not box.overlaps(ax.get_window_extent()) for ax in fig.axes)
