"""What `pip install` puts into site-packages: one import package, vbi_cosim, with
the folders fmus/ and master/ of the repository as vbi_cosim.fmus and
vbi_cosim.master (other projects own the names `fmus` and `master`)."""
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MAPPED = {"fmus": "vbi_cosim.fmus", "master": "vbi_cosim.master"}


def _declared():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    return set(config["packages"]), config["package-dir"]


def _package_folders():
    names = set()
    for top in ("vbi_cosim", "fmus", "master"):
        for init in (REPO / top).rglob("__init__.py"):
            if "build" in init.relative_to(REPO).parts:
                continue
            parts = init.parent.relative_to(REPO).parts
            head = MAPPED.get(parts[0], parts[0])
            names.add(".".join((head,) + parts[1:]))
    return names


def test_every_package_folder_is_declared_under_vbi_cosim():
    packages, folders = _declared()
    assert packages == _package_folders()
    assert folders == {v: k for k, v in MAPPED.items()}
    assert {p.split(".")[0] for p in packages} == {"vbi_cosim"}


def test_the_wheel_installs_only_vbi_cosim(tmp_path):
    source = tmp_path / "source"             # pip builds in the tree: not in the checkout
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, source / name)
    for folder in ("vbi_cosim", "fmus", "master"):
        shutil.copytree(REPO / folder, source / folder,
                        ignore=shutil.ignore_patterns("build", "__pycache__"))
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                           "-w", str(tmp_path), str(source)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    wheel, = tmp_path.glob("vbi_cosim-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"vbi_cosim"}, tops
    assert "vbi_cosim/master/execution.py" in names and "vbi_cosim/fmus/build.py" in names
    assert not any("/fmus/build/" in n for n in names)
    entry = zipfile.ZipFile(wheel).read(next(n for n in names
                                             if n.endswith("entry_points.txt"))).decode()
    assert "run-ssp = vbi_cosim.master.cli_run_ssp:register" in entry


def test_an_fmu_packs_exactly_the_physics_core():
    """The core files an FMU packs are the modules of vbi_cosim/core, no more: no
    study, CLI, batched Monte Carlo, FMU build or master."""
    from vbi_cosim.fmus import packing
    root = packing.core_dir()
    packed = {p.relative_to(root).as_posix() for p in packing.core_files()}
    assert packed == {"__init__.py", "presets.py", "beam.py", "modal.py",
                      "modes_file.py", "load_effects.py", "vehicle.py", "road.py",
                      "newmark.py", "crossing.py", "coupled.py", "subsystems.py",
                      "unilateral.py", "monolithic.py", "results.py", "grillage.py",
                      "params/__init__.py", "params/checks.py", "params/bridge.py",
                      "params/deck.py", "params/vehicles.py", "params/run.py",
                      "params/scenario.py"}
    assert all(packing.core_dir() in p.parents for p in packing.core_files())


def test_the_core_imports_nothing_outside_itself():
    """Every import in vbi_cosim/core is relative within the core or of numpy / scipy
    / the standard library: what an FMU packs runs on its own."""
    import ast
    allowed = {"numpy", "scipy"} | set(sys.stdlib_module_names)
    core = REPO / "vbi_cosim" / "core"
    for path in core.rglob("*.py"):
        depth = len(path.relative_to(core).parts)      # 1: core/x.py, 2: core/params/x.py
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level > depth:
                raise AssertionError(f"{path}: import from outside the core")
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) and node.level == 0
                     else [])
            for name in names:
                assert name.split(".")[0] in allowed, (path.name, name)


def test_the_source_checkout_has_no_search_path_hook():
    """vbi_cosim's __path__ is its own folder only: fmus/ and master/ are reached
    through the install's mapping, never by extending the package's search path."""
    import vbi_cosim
    assert [Path(p).resolve() for p in vbi_cosim.__path__] == [REPO / "vbi_cosim"]
    import vbi_cosim.fmus
    import vbi_cosim.master
    assert Path(vbi_cosim.fmus.__file__).resolve().parent == REPO / "fmus"
    assert Path(vbi_cosim.master.__file__).resolve().parent == REPO / "master"
    import importlib.util
    for bogus in ("vbi_cosim.vbi_cosim", "vbi_cosim.tests", "vbi_cosim.docs"):
        assert importlib.util.find_spec(bogus) is None, bogus
