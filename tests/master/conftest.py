"""Fixtures of the master tests: the test FMUs, built once per session.

The pythonfmu test slaves live in ``tests/master/slaves/`` (unique file stems:
pythonfmu imports a script by its stem), the strict C test FMUs in
``tests/master/strict_fmus/`` (built by :mod:`strict_build`). Helpers shared by
the tests are in modules of their own (:mod:`master_two_mass`,
:mod:`references`, :mod:`strict_build`), never here.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import strict_build
from master_two_mass import SLAVES


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory) -> dict[str, Path]:
    """The three pythonfmu test FMUs (state get/set and serialisation enabled)."""
    from pythonfmu.builder import FmuBuilder
    out = tmp_path_factory.mktemp("master_fmus")
    built = {}
    for stem in ("cosim_test_mass", "cosim_test_spring_mass", "cosim_test_failing"):
        built[stem] = Path(FmuBuilder.build_FMU(SLAVES / f"{stem}.py", dest=out,
                                                canGetAndSetFMUstate=True,
                                                canSerializeFMUstate=True))
    return built


@pytest.fixture(scope="session")
def strict_fmus(tmp_path_factory) -> dict[str, Path]:
    """{"Strict2": path, "Strict3": path}; skipped with the reason if they cannot be built."""
    why = strict_build.why_not_buildable()
    if why is not None:
        pytest.skip(f"strict test FMUs not built: {why}")
    out = tmp_path_factory.mktemp("strict_fmus")
    return {model: strict_build.build(model, out) for model in strict_build.MODELS}


@pytest.fixture
def no_leaks():
    """Asserts that a test leaves no slave instance alive."""
    from vbi_cosim.master.diagnostics import live_instances
    assert live_instances() == []
    yield
    assert live_instances() == []
