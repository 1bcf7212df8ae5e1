"""Config fuzzing through the library and the CLI in-process.

A hostile document is the coarse Teesta scenario with random mutations: a key set
to a wrong type, NaN, inf, zero, negative, tiny or huge, or to a plausible value
scaled by up to 1e4 either way; a key or a whole section deleted; unknown keys and
sections added; the vehicle model switched. Every case must either run and give
finite numbers (every array, the whole summary) or raise one ValueError whose
one-line message names a field; nothing else (no TypeError, no LinAlgError, no
MemoryError, no overflow to NaN).

Figures (examples per run of the suite): library 400 hostile + 300 near-valid + 60
over the preset, CLI in-process 150, TOML text garbage 150, named edge cases 16.
"""
from __future__ import annotations

import contextlib
import io
import json
import math
import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from vbi_cosim.config import scenario_from_dict
from vbi_cosim.core.crossing import crossing, step_count
from vbi_cosim.metrics import summary
from vbi_cosim.core.monolithic import simulate, static_crossing
from vbi_cosim.core.presets import teesta

from .conftest import assert_clean_error, coarse_doc, names_a_field, to_toml

NASTY = [0, -1, 1, -0.0, 0.0, 1e-300, 5e-324, 1e300, -1e300, math.nan, math.inf, -math.inf,
         2**63 - 1, -2**63, True, False, "", "abc", "1.0", "none", "H", [], [1.0], {},
         {"a": 1}, 0.5, 1e-9, 1e9]

SPRUNG = {"model": "sprung-mass", "mass": 5750.0, "stiffness": 1.595e6, "damping": 0.0}

# Cost of a run in "dense work" above which the fuzz case is checked up to the set-up
# of the crossing only (recorded as a hypothesis event, not skipped silently).
RUN_BUDGET = 3e7


def plausible(value, draw):
    """A value of the same kind, scaled by 10^[-4, 4] (or a random class/flag)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        scale = 10.0 ** draw(st.floats(-4, 4))
        out = value * scale if value else scale
        return int(round(out)) if isinstance(value, int) else out
    return draw(st.sampled_from(["none", "A", "C", "H", "A-B", "G-H", "Z", "half-car",
                                 "sprung-mass", "monolithic", "full", "sprung-only"]))


@st.composite
def hostile_docs(draw):
    doc = coarse_doc()
    if draw(st.booleans()) and draw(st.booleans()):
        doc["vehicle"] = dict(SPRUNG)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["nasty", "plausible", "plausible", "delete",
                                   "unknown_key", "drop_section", "unknown_section"]))
        section = draw(st.sampled_from(sorted(doc))) if doc else "bridge"
        table = doc.get(section)
        if not isinstance(table, dict) or not table:
            continue
        key = draw(st.sampled_from(sorted(table)))
        if op == "nasty":
            table[key] = draw(st.sampled_from(NASTY))
        elif op == "plausible":
            table[key] = plausible(table[key], draw)
        elif op == "delete":
            del table[key]
        elif op == "unknown_key":
            table[draw(st.sampled_from(["Span", "speed", "road_class", "x", "modes "]))] = 1
        elif op == "drop_section":
            del doc[section]
        else:
            doc[draw(st.sampled_from(["Bridge", "vehicles", "solver"]))] = {"a": 1}
    return doc


@st.composite
def near_valid_docs(draw):
    """Only plausible values, scaled by 10^[-2, 2]: the boundary of the physics."""
    doc = coarse_doc()
    if draw(st.booleans()):
        doc["vehicle"] = dict(SPRUNG)
    for _ in range(draw(st.integers(1, 5))):
        section = draw(st.sampled_from(sorted(doc)))
        key = draw(st.sampled_from(sorted(doc[section])))
        value = doc[section][key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            doc[section][key] = plausible(value, draw)
        else:
            scale = 10.0 ** draw(st.floats(-2, 2))
            out = value * scale if value else scale
            doc[section][key] = int(round(out)) if isinstance(value, int) else out
    return doc


def run_library(doc, base=None):
    """'rejected' (a clean ValueError), 'set-up' (valid, too long to run here) or
    'ran' (finite numbers checked)."""
    try:
        s = scenario_from_dict(doc, base)
        c = crossing(s) if step_count(s) * (s.bridge.modes + 4) ** 3 <= RUN_BUDGET else None
    except ValueError as exc:
        message = str(exc)
        assert message and "\n" not in message, repr(message)
        assert names_a_field(message), message
        return "rejected"
    if c is None:
        return "set-up"
    result = simulate(s, c)
    static = static_crossing(c)
    for name, value in result.arrays.items():
        assert np.all(np.isfinite(value)), f"{name} not finite for {doc}"
    info = summary(result, static)
    json.dumps(info, allow_nan=False)                 # raises on NaN/inf anywhere
    return "ran"


@settings(max_examples=400, deadline=None)
@given(hostile_docs())
def test_library_accepts_or_rejects_cleanly(doc):
    event(run_library(doc))


@settings(max_examples=300, deadline=None)
@given(near_valid_docs())
def test_library_near_valid_runs_finite_or_rejects_cleanly(doc):
    event(run_library(doc))


@settings(max_examples=60, deadline=None)
@given(hostile_docs())
def test_library_over_a_preset_base(doc):
    """The CLI's path: sections missing from the file come from the preset."""
    event(run_library(doc, base=teesta()))


NAMED_CASES = {
    "wheelbase longer than span": ({"bridge": {"span": 4.0}}, "span"),
    "wheelbase equal to span": ({"vehicle": {"front_axle_distance": 45.0,
                                             "rear_axle_distance": 5.0}}, "span"),
    "time step larger than the crossing": ({"run": {"time_step": 10.0}}, "time_step"),
    "more modes than DOFs": ({"bridge": {"modes": 17}}, "modes"),
    "more modes than condensed DOFs": ({"bridge": {"modes": 8,
                                                   "condense_rotations": True}}, "modes"),
    "speed 0": ({"run": {"speed_kmh": 0}}, "speed_kmh"),
    "negative speed": ({"run": {"speed_kmh": -80.0}}, "speed_kmh"),
    "speed nan": ({"run": {"speed_kmh": math.nan}}, "speed_kmh"),
    "span inf": ({"bridge": {"span": math.inf}}, "span"),
    "span 1e9": ({"bridge": {"span": 1e9}}, "span"),
    "dt tiny": ({"run": {"time_step": 1e-9}}, "time_step"),
    "extra time huge": ({"run": {"extra_time": 1e7}}, "time_step"),
    "elements huge": ({"bridge": {"elements": 10**6}}, "elements"),
    "modes huge with small step": ({"bridge": {"elements": 500, "modes": 900},
                                    "run": {"time_step": 1e-4}}, "modes"),
    "unstable explicit-like Newmark": ({"run": {"beta": 0.05, "time_step": 0.01},
                                        "bridge": {"elements": 40, "modes": 40}},
                                       "time_step"),
    "road samples huge": ({"road": {"class": "A", "wavenumber_min": 1e-7}},
                          "wavenumber_min"),
}


@pytest.mark.parametrize("case", sorted(NAMED_CASES))
def test_named_edge_cases_are_rejected_naming_the_field(case):
    changes, field = NAMED_CASES[case]
    doc = coarse_doc()
    for section, values in changes.items():
        doc[section].update(values)
    with pytest.raises(ValueError) as info:
        s = scenario_from_dict(doc)
        crossing(s)
    assert field in str(info.value), str(info.value)
    assert "\n" not in str(info.value)


def run_cli_in_process(args):
    from vbi_cosim.cli.main import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(list(args))
        except SystemExit as exc:
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def check_outputs(out_dir):
    with open(os.path.join(out_dir, "summary.json")) as f:
        json.loads(f.read(), parse_constant=lambda c: pytest.fail(f"{c} in summary.json"))
    data = np.loadtxt(os.path.join(out_dir, "timeseries.csv"), delimiter=",", skiprows=1)
    assert np.all(np.isfinite(data)), "non-finite number in timeseries.csv"


def check_cli_case(text, extra=()):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "case.toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        out_dir = os.path.join(tmp, "out")
        rc, out, err = run_cli_in_process(["simulate", "--config", path, "--out", out_dir,
                                           *extra])
        if rc == 0:
            check_outputs(out_dir)
            assert "Traceback" not in err
            return "ran"
        assert_clean_error(rc, out, err, out_dir)
        return "rejected"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hostile_docs())
def test_cli_in_process_exit_0_with_finite_files_or_exit_2_in_one_line(doc):
    # sections dropped from the file come from the Teesta preset: keep those cheap
    extra = ["--modes", "3"] if "bridge" not in doc else []
    extra += ["--dt", "0.01"] if "run" not in doc else []
    try:
        text = to_toml(doc)
    except TypeError:
        return
    event(check_cli_case(text, extra))


@settings(max_examples=150, deadline=None)
@given(st.one_of(st.text(max_size=200),
                 st.binary(max_size=200).map(lambda b: b.decode("latin-1")),
                 st.sampled_from(["[bridge", "[bridge]\nspan = ", "bridge = 3",
                                  "[run]\nspeed_kmh = '80'", "[[run]]\nx = 1",
                                  "[road]\nclass = 'Q'", "[road]\nprofile = 3",
                                  "[road]\nprofile = '/nonexistent/p.csv'",
                                  "[road]\nprofile = '.'",
                                  "[vehicle]\nmodel = 'bus'", "[bridge]\nspan = 1e999"])))
def test_garbage_toml_text(text):
    event(check_cli_case(text, ["--modes", "3", "--dt", "0.01"]))
