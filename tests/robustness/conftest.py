"""Shared helpers of the robustness suite: a coarse, fast scenario document, a TOML
writer for arbitrary (also hostile) values, and the CLI run in-process and through
the installed entry point."""
from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys

import pytest

from vbi_cosim.config import scenario_to_dict
from vbi_cosim.core.params import Bridge, HalfCar, Road, Run, SprungMass
from vbi_cosim.core.presets import teesta
from entry_point import VBI_COSIM

ENTRY_POINT = VBI_COSIM

FIELD_NAMES = sorted({f for cls in (Bridge, HalfCar, SprungMass, Road, Run)
                      for f in cls.__dataclass_fields__}
                     | {"speed_kmh", "class", "model", "wheelbase", "profile"}
                     | {"bridge", "vehicle", "road", "run"})
"""Every name an error message may use to point at the offending input."""


def coarse_doc() -> dict:
    """The Teesta scenario as a TOML document, made cheap to run: 8 elements,
    3 modes, dt = 10 ms, 5 m approach (about 300 steps, some 30 ms)."""
    doc = copy.deepcopy(scenario_to_dict(teesta()))
    doc["bridge"].update(elements=8, modes=3)
    doc["road"].update(approach=5.0)
    doc["run"].update(time_step=0.01)
    return doc


def toml_value(v) -> str:
    """TOML text of a value, including the ones TOML allows but the model must
    reject: nan, inf, huge integers (as long as TOML's int64 allows), tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(doc: dict) -> str:
    lines = []
    for key, value in doc.items():
        if isinstance(value, dict):
            lines.append(f"[{json.dumps(key)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()]
        else:
            lines.insert(0, f"{json.dumps(key)} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def names_a_field(message: str) -> bool:
    return any(name in message for name in FIELD_NAMES)


def assert_clean_error(rc: int, stdout: str, stderr: str, out_dir=None) -> str:
    """Exit status 2, exactly one line on stderr naming a field or file, no traceback,
    and no output file left behind."""
    assert rc == 2, f"exit {rc}\nstdout: {stdout}\nstderr: {stderr}"
    assert "Traceback" not in stderr + stdout, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, f"expected one line, got:\n{stderr}"
    assert lines[0].startswith("vbi-cosim"), lines[0]
    if out_dir is not None and os.path.isdir(out_dir):
        assert not os.listdir(out_dir), f"partial output: {os.listdir(out_dir)}"
    return lines[0]


def run_entry_point(args, cwd, timeout=120):
    """The installed ``vbi-cosim`` in a subprocess: (exit status, stdout, stderr)."""
    assert ENTRY_POINT, "the vbi-cosim entry point is not installed (pip install .)"
    p = subprocess.run([ENTRY_POINT, *args], cwd=cwd, capture_output=True, text=True,
                       timeout=timeout, stdin=subprocess.DEVNULL)
    return p.returncode, p.stdout, p.stderr


def run_in_process(args, capsys):
    """``vbi_cosim.cli.main.main(args)`` in this process: (status, stdout, stderr)."""
    from vbi_cosim.cli.main import main
    try:
        rc = main(list(args))
    except SystemExit as exc:                      # argparse errors
        rc = exc.code
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.fixture
def python():
    return sys.executable
