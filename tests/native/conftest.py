"""Fixtures of the native FMU tests: scenarios and their native FMUs, built once
per session (the kernel itself is compiled once into the FMU cache)."""
from __future__ import annotations

import pytest

from native_helpers import scenarios


@pytest.fixture(scope="session")
def cases(tmp_path_factory):
    return scenarios(tmp_path_factory.mktemp("native-scenarios"))


@pytest.fixture(scope="session")
def native_fmus(cases, tmp_path_factory):
    """{(scenario, FMI version): {component: FMU path}}, built on first use."""
    from vbi_cosim.fmus.native import system
    built = {}

    def get(name, version):
        key = (name, version)
        if key not in built:
            out = tmp_path_factory.mktemp(f"native-{name}-{version}")
            built[key] = system.build_fmus(cases[name], out, version)
        return built[key]
    return get
