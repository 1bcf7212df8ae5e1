"""The native FMUs as an option of the co-simulation solver and of the SSP export:
``solve(s, "cosim", fmus="native")`` and ``vbi-cosim simulate --method cosim
--native`` are the monolithic solver (iterated coupling, 1e-9); ``export-ssp
--native`` writes the SSD of the pythonfmu export (``fmus.ssp_export.write_ssp``,
its FMU builds stubbed: the SSD does not depend on their bytes), with no system
outputs unless asked for."""
from __future__ import annotations

import subprocess
import sys
import zipfile

import numpy as np
import pytest

from native_helpers import needs_gcc, rel_error

pytestmark = needs_gcc


def _worst(r, mono):
    names = [k for k in mono.keys() if k in r.keys() and k != "q"]
    assert len(names) >= 14, names
    return max(((k, rel_error(r[k], mono[k])) for k in names), key=lambda kv: kv[1])


@pytest.mark.parametrize("name,roughness_from", [("half-car-AB", "master"),
                                                  ("eu-5-axle", "fmu")])
def test_cosim_solver_with_native_fmus_is_the_monolithic_solver(cases, tmp_path, name,
                                                                 roughness_from):
    from vbi_cosim.solvers import solve
    s = cases[name]
    r = solve(s, "cosim", fmus="native", roughness_from=roughness_from, fmu_dir=tmp_path)
    assert r.success, r.message
    assert r.info["fmus"] == "native"
    built = sorted(tmp_path.glob("*.fmu"))                 # the native FMUs, no pythonfmu
    assert built and all("resources/vbi_native.dat" in zipfile.ZipFile(p).namelist()
                         for p in built)
    assert any(p.name.startswith("RoadProfile") for p in built) == (roughness_from == "fmu")
    mono = solve(s, "monolithic")
    np.testing.assert_allclose(r.t, mono.t, rtol=0, atol=1e-12)
    worst = _worst(r, mono)
    assert worst[1] < 1e-9, worst


def test_cosim_solver_refuses_a_bad_fmus_option(cases):
    from vbi_cosim.solvers import solve
    with pytest.raises(ValueError, match="fmus 'c' must be 'pythonfmu' or 'native'"):
        solve(cases["half-car-AB"], "cosim", fmus="c")
    with pytest.raises(ValueError, match="slaves 'in-process'"):
        solve(cases["half-car-AB"], "cosim", fmus="native", slaves="in-process")


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "vbi_cosim.cli.main", *args],
                          capture_output=True, text=True, timeout=300, **kw)


def test_simulate_method_cosim_native_is_the_monolithic_solver(tmp_path):
    from vbi_cosim.config import resolve_scenario
    from vbi_cosim.solvers import solve
    cfg = tmp_path / "s.toml"
    cfg.write_text('[bridge]\nmodes = 4\nelements = 20\n[road]\napproach = 3.0\n'
                   'class = "A-B"\nseed = 3\n[run]\ntime_step = 0.01\n')
    done = _cli("simulate", "--config", str(cfg), "--method", "cosim", "--native",
                "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    data = np.genfromtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", names=True)
    mono = solve(resolve_scenario(str(cfg)), "monolithic")
    header, rows = mono.columns()
    assert np.allclose(data["t_s"], rows[:, 0], rtol=0, atol=1e-12)
    compared = [c for c in header[1:] if c in data.dtype.names and not c.startswith("q")]
    assert len(compared) >= 14, compared
    for column in compared:          # iterated 1e-9, the CSV's 10 digits 5e-10
        assert rel_error(data[column], rows[:, header.index(column)]) < 1e-8, column
    done = _cli("simulate", "--config", str(cfg), "--native", "--out", str(tmp_path / "m"))
    assert done.returncode == 2 and "--native: only with --method cosim" in done.stderr


def _ssd(path) -> bytes:
    with zipfile.ZipFile(path) as z:
        return z.read("SystemStructure.ssd")


@pytest.mark.parametrize("name", ["half-car-AB", "two-lane-meeting"])
def test_native_ssp_has_the_ssd_of_the_pythonfmu_export(cases, tmp_path, monkeypatch, name):
    from vbi_cosim.fmus import ssp_export
    from vbi_cosim.fmus.native.ssp import write_native_ssp
    stub = tmp_path / "stub.fmu"
    stub.write_bytes(b"not built")
    monkeypatch.setattr(ssp_export, "ensure_specs",
                        lambda specs, *a, **k: {spec.name: stub for spec in specs})
    s = cases[name]
    for outputs in (False, True):
        twin = ssp_export.write_ssp(tmp_path / f"twin-{outputs}.ssp", s, system_outputs=outputs)
        native = write_native_ssp(tmp_path / f"native-{outputs}.ssp", s, system_outputs=outputs)
        assert _ssd(native) == _ssd(twin)
        with zipfile.ZipFile(native) as z:
            fmus = sorted(n for n in z.namelist() if n.endswith(".fmu"))
        with zipfile.ZipFile(twin) as z:
            assert fmus == sorted(n for n in z.namelist() if n.endswith(".fmu"))
        assert (b'kind="output"' in _ssd(native).split(b"<ssd:Elements>")[0]) == outputs
