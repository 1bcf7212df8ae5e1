"""The general master stands alone: no module of it imports ``master.vbi``,
``fmus`` or anything bridge-specific, none imports a private name of another
module, and only the adapter modules touch fmpy's or pythonfmu's internals."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

MASTER = Path(__file__).resolve().parents[2] / "master"
GENERAL = sorted(p for p in MASTER.glob("*.py"))
ADAPTERS = {"fmpy_adapter.py", "pythonfmu_adapter.py"}


def imports(path: Path):
    """(module, names) of every import in a file, at any depth (deferred ones too)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module, tuple(a.name for a in node.names)


def test_general_master_imports_no_vbi_code():
    assert len(GENERAL) >= 15
    def bridge_specific(m):
        if m.startswith("vbi_cosim.master"):
            return m.startswith("vbi_cosim.master.vbi")
        return m.split(".")[0] == "vbi_cosim" and m != "vbi_cosim.core.results"
    bad = [(p.name, m) for p in GENERAL for m, _ in imports(p) if bridge_specific(m)]
    assert bad == []


def test_no_private_name_crosses_a_module():
    bad = [(p.relative_to(MASTER).as_posix(), m, n) for p in MASTER.rglob("*.py")
           for m, names in imports(p) for n in names if n.startswith("_") and n != "__version__"]
    assert bad == []


def test_library_internals_only_in_the_adapters():
    """``._functions`` (fmpy) and pythonfmu's ``_get_fmu_state`` & co. appear
    only in their adapter module."""
    internals = ("._functions", "._get_fmu_state", "._set_fmu_state", "._fmu_state_to_bytes",
                 "._fmu_state_from_bytes", "PyErr_Clear")
    bad = [(p.name, x) for p in MASTER.rglob("*.py") if p.name not in ADAPTERS
           for x in internals if x in p.read_text()]
    assert bad == []


def test_a_general_run_loads_nothing_of_the_bridge():
    code = ("import sys\n"
            "from vbi_cosim.master import Execution, FunctionSlave, System\n"
            "s = System().add('f', factory=lambda n: FunctionSlave(n, [], ['y'], lambda u: [2.0]))\n"
            "r = Execution(s, step=0.5, stop_time=1.0).run()\n"
            "assert r.success and list(r['f.y']) == [2.0, 2.0, 2.0]\n"
            "loaded = sorted(m for m in sys.modules if m.split('.')[0] == 'pythonfmu'"
            " or m.startswith(('vbi_cosim.fmus', 'vbi_cosim.master.vbi')))\n"
            "print(loaded)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=MASTER.parent, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
