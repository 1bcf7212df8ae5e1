"""The installed ``vbi-cosim`` entry point in a subprocess, on a smaller sample of
hostile inputs (each call costs about a second): exit 0 with finite files, or exit 2
with one line on stderr, no traceback, no output file.

Figures: 15 hypothesis documents + 18 command-line cases + 14 CSV profiles.
"""
from __future__ import annotations

import json
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from .conftest import assert_clean_error, coarse_doc, run_entry_point, to_toml
from .test_config_fuzz import hostile_docs

COARSE = ["--modes", "3", "--dt", "0.01"]


def check_files(out_dir):
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.loads(f.read(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    data = np.loadtxt(os.path.join(out_dir, "timeseries.csv"), delimiter=",", skiprows=1)
    assert data.size and np.all(np.isfinite(data))
    return summary


@settings(max_examples=15, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(doc=hostile_docs())
def test_entry_point_on_hostile_documents(tmp_path_factory, doc):
    tmp = tmp_path_factory.mktemp("ep")
    (tmp / "case.toml").write_text(to_toml(doc), encoding="utf-8")
    rc, out, err = run_entry_point(["simulate", "--config", "case.toml", "--out", "out",
                                    *COARSE], cwd=tmp)
    if rc == 0:
        check_files(tmp / "out")
    else:
        assert_clean_error(rc, out, err, tmp / "out")


ARG_CASES = {
    "speed 0": ["--speed", "0"],
    "speed negative": ["--speed", "-5"],
    "speed nan": ["--speed", "nan"],
    "speed inf": ["--speed", "inf"],
    "speed text": ["--speed", "fast"],
    "dt 0": ["--dt", "0"],
    "dt huge": ["--dt", "100"],
    "dt tiny": ["--dt", "1e-12"],
    "modes 0": ["--modes", "0"],
    "modes too many": ["--modes", "1000"],
    "road class unknown": ["--road", "Q"],
    "seed negative": ["--seed", "-1"],
    "preset unknown": ["--preset", "nope"],
    "config missing": ["--config", "missing.toml"],
    "config is a folder": ["--config", "."],
    "out is a file": ["--out", "afile"],
    "unknown option": ["--frobnicate"],
    "cosim option with monolithic": ["--coupling", "jacobi"],
}


@pytest.mark.parametrize("case", sorted(ARG_CASES))
def test_entry_point_bad_arguments(tmp_path, case):
    (tmp_path / "afile").write_text("x")
    args = ["simulate", *COARSE, *ARG_CASES[case]]
    if "--out" not in args:
        args += ["--out", "out"]
    rc, out, err = run_entry_point(args, cwd=tmp_path)
    if case == "unknown option":                  # argparse: usage line + error line
        assert rc == 2 and "Traceback" not in err and "unrecognized" in err
        return
    assert_clean_error(rc, out, err, tmp_path / "out")


CSV_CASES = {
    "empty": ("", "at least two data rows"),
    "header only": ("x_m,elevation_m\n", "at least two data rows"),
    "one row": ("x,e\n0,0\n", "at least two data rows"),
    "unsorted": ("x,e\n-60,0\n10,0\n0,0\n100,0\n", "strictly increasing"),
    "duplicated x": ("x,e\n-60,0\n0,0\n0,0.001\n100,0\n", "strictly increasing"),
    "nan x": ("x,e\n-60,0\nnan,0\n100,0\n", "non-finite"),
    "inf elevation": ("x,e\n-60,0\n0,inf\n100,0\n", "non-finite"),
    "three columns": ("x,e,z\n-60,0,0\n100,0,0\n", "two columns"),
    "one column": ("x\n-60\n100\n", "two columns"),
    "semicolons": ("x;e\n-60;0\n100;0\n", "not a number"),
    "text garbage": ("hello world\nthis is, not a profile\n", "not a number"),
    "binary": (b"\x89PNG\r\n\x1a\n\xff\xfe\x00\x00", "not UTF-8"),
    "too short": ("x,e\n-60,0\n40,0\n", "supply a longer profile"),
}


@pytest.mark.parametrize("case", sorted(CSV_CASES))
def test_entry_point_bad_measured_profile(tmp_path, case):
    content, expected = CSV_CASES[case]
    sub = tmp_path / "cfg"
    sub.mkdir()
    (sub / "p.csv").write_bytes(content if isinstance(content, bytes)
                                else content.encode())
    (sub / "case.toml").write_text('[road]\nprofile = "p.csv"\n')
    # run from another folder: the profile path is relative to the config file
    rc, out, err = run_entry_point(["simulate", "--config", "cfg/case.toml", "--out", "out",
                                    *COARSE], cwd=tmp_path)
    line = assert_clean_error(rc, out, err, tmp_path / "out")
    assert expected in line, line
    assert "p.csv" in line, line


def test_entry_point_good_measured_profile_runs(tmp_path):
    x = np.arange(-60.0, 120.0, 0.05)
    r = 0.002 * np.sin(2 * np.pi * x / 7.0)
    np.savetxt(tmp_path / "p.csv", np.column_stack([x, r]), delimiter=",",
               header="x_m,elevation_m", comments="")
    (tmp_path / "case.toml").write_text('[road]\nprofile = "p.csv"\n')
    rc, out, err = run_entry_point(["simulate", "--config", "case.toml", "--out", "out",
                                    *COARSE], cwd=tmp_path)
    assert rc == 0, err
    summary = check_files(tmp_path / "out")
    assert summary["impact_factor"]["midspan"] > 0.0


def test_library_measured_profile_messages(tmp_path):
    """The same bad files through the library: ValueError, never numpy's own errors."""
    from vbi_cosim.core.road import measured_profile
    for case, (content, expected) in CSV_CASES.items():
        if case == "too short":
            continue
        path = tmp_path / f"{len(case)}_{case.replace(' ', '_')}.csv"
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        with pytest.raises(ValueError, match=expected):
            measured_profile(str(path))
    with pytest.raises(FileNotFoundError):
        measured_profile(str(tmp_path / "nope.csv"))
    with pytest.raises(ValueError, match="directory"):
        measured_profile(str(tmp_path))
