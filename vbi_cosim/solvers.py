"""Solvers by name: ``monolithic`` here, others (``cosim``) registered by other
packages in the entry-point group ``vbi_cosim.solvers`` so that the physics core
never imports them. A solver is ``simulate(scenario, **options) -> Result``."""
from __future__ import annotations

from importlib.metadata import entry_points

from .core.params import Scenario
from .core.results import Result

__all__ = ["available", "solve"]


def _monolithic(scenario: Scenario, **options) -> Result:
    """The monolithic Newmark solver (``core.monolithic.simulate``: the tyre model
    of ``scenario.run.contact``)."""
    from .core.monolithic import simulate
    if options:
        raise ValueError(f"monolithic solver: unexpected options {sorted(options)}")
    return simulate(scenario)


def available() -> dict:
    found = {"monolithic": _monolithic}
    for ep in entry_points(group="vbi_cosim.solvers"):
        found.setdefault(ep.name, ep)
    return found


def solve(scenario: Scenario, method: str | None = None, **options) -> Result:
    """Run the scenario with ``method`` (default: ``scenario.run.method``) and return
    its ``Result``. The tyre contact is ``scenario.run.contact``; the scenario is
    handed to the solver unchanged. Raises ValueError for a solver that is not
    installed (the message lists those that are), for options the solver does
    not take, and for the co-simulation of a deck (``Bridge.girders``)."""
    method = scenario.run.method if method is None else method
    if method == "cosim" and scenario.bridge.girders is not None:
        raise ValueError("method 'cosim': the bridge FMUs model line bridges; a deck "
                         "(Bridge.girders) runs monolithic only")
    found = available()
    if method not in found:
        raise ValueError(f"method {method!r}: no such solver installed; "
                         f"available: {', '.join(found)}")
    solver = found[method]
    if not callable(solver):
        solver = solver.load()
    return solver(scenario, **options)
