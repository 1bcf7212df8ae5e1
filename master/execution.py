"""The run loop: a system, an algorithm and observers over a fixed step grid.

Time is counted, never accumulated: t_n = t0 + n h for n < N and t_N is the
stop time itself (N = (stop - t0) / h must be an integer to 1e-9).

What a caller may rely on:

* Errors before the time loop raise, and nothing is left alive. Bad input
  raises ValueError before any FMU is called: from ``Execution(...)`` (options,
  a missing stop time or step, an FMU the master cannot run, a parameter of an
  FMU that is unknown, of the wrong type, outside its declared min/max or not
  settable, a connection between different types or causalities) or from
  :meth:`Execution.run` (the same checks for in-process and function slaves,
  whose descriptions exist only once they are created). A slave that fails to
  instantiate, set up or initialise raises :class:`master.errors.CosimError`
  from :meth:`Execution.run`, naming the component and the FMI function.
* From the first step on, a failure (a slave's error/fatal/discard or
  exception, a non-finite or diverged output, non-convergence) stops the run
  and :meth:`Execution.run` returns the Result up to the last complete
  communication point with ``success`` False, ``status`` -1 and the error as
  ``message`` (``info["error"]``: component, function, time, log).
* A slave's termination request (:class:`master.errors.TerminationRequest`)
  ends the run normally at the time it gives, with the outputs read then as
  the last point: ``success`` True, ``status`` 1, a message naming the slave
  and the time, ``info["terminated_by"]``. The other slaves are not stepped
  further: in a system of several, their outputs in that point are those
  they have then (at the end of the step if they took it, else at its start).
* Every slave instance is terminated (where the FMI state machine allows it)
  and freed on every path. The error reported is always the first one; a
  failure while cleaning up after it is listed in ``info["cleanup_errors"]``
  (or, before the time loop, as a note on the exception) and never replaces it.
"""
from __future__ import annotations

import time as _time
from pathlib import Path

from vbi_cosim.master.algorithms import Algorithm, make_algorithm
from vbi_cosim.master.errors import CosimError, TerminationRequest
from vbi_cosim.master.model import ModelInfo, read_fmu_info
from vbi_cosim.master.observers import Observer, TimeSeriesRecorder, build_result
from vbi_cosim.master.fmu_slaves import fmu_slave
from vbi_cosim.master.in_process import InProcessSlave
from vbi_cosim.master.system import System
from vbi_cosim.master.wiring import Wiring, check_connection

_EXPERIMENT = {"startTime": "start time", "stopTime": "stop time", "stepSize": "step"}


def step_count(start_time: float, stop_time: float, step: float) -> int:
    """N with t0 + N h = stop (ValueError if not an integer to 1e-9)."""
    if not step > 0:
        raise ValueError(f"step must be > 0, got {step}")
    if not stop_time > start_time:
        raise ValueError(f"stop time {stop_time} must be after start time {start_time}")
    ratio = (stop_time - start_time) / step
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ValueError(f"(stop - start) / step = {ratio:.12g} is not an integer; "
                         "choose a step that divides the interval")
    return n


def runs_as_fmu(component, prefer: str = "fmu") -> bool:
    """Whether a component runs as its FMU (by ``prefer``, when it has both)."""
    return component.factory is None and component.fmu is not None and (
        prefer == "fmu" or component.slave_class is None)


def make_slave(component, prefer: str = "fmu", unzip_root: Path | None = None,
               info: ModelInfo | None = None):
    """Instantiate the slave of one component (FMU or in-process, by ``prefer``)."""
    if component.factory is not None:
        return component.factory(component.name)
    if runs_as_fmu(component, prefer):
        unzip = None if unzip_root is None else Path(unzip_root) / component.name
        return fmu_slave(component.fmu, component.name, unzip_dir=unzip, info=info)
    return InProcessSlave(component.slave_class, component.name,
                          resources=component.fmu.parent if component.fmu else None)


def check_parameters(component, info: ModelInfo) -> dict:
    """A component's parameters checked against its model description
    (ValueError naming the component, the variable and the bound)."""
    try:
        return info.check_parameters(component.parameters)
    except ValueError as exc:
        raise ValueError(f"component {component.name!r}: {exc}") from None


def default_experiment(system: System, infos, given=()) -> tuple[dict, dict]:
    """startTime/stopTime/stepSize from the system (an SSP's DefaultExperiment)
    or else from the FMUs' DefaultExperiment, and where each came from, for the
    keys not in ``given`` (the caller's values win; the defaults of a given key
    are not looked at). FMUs that declare different values for a key not given
    raise ValueError."""
    values, sources = {}, {}
    for key in _EXPERIMENT:
        if key in given:
            continue
        if key in system.default_experiment:
            values[key] = float(system.default_experiment[key])
            sources[key] = "the system's DefaultExperiment"
            continue
        declared = {name: info.default_experiment[key] for name, info in infos.items()
                    if key in info.default_experiment}
        if len(set(declared.values())) > 1:
            raise ValueError(f"the FMUs' DefaultExperiment {key} differ ("
                             + ", ".join(f"{n}: {v:g}" for n, v in declared.items())
                             + f"); give the {_EXPERIMENT[key]}")
        if declared:
            name, value = next(iter(declared.items()))
            values[key], sources[key] = value, f"the DefaultExperiment of {name}"
    return values, sources


class Execution:
    """One run of a :class:`System`.

    Args:
        system: the system structure.
        step: communication step h [s].
        stop_time: end time [s].
        start_time: t0 [s].
            Each of the three, when None, comes from the system's
            DefaultExperiment (an SSP's), else from the DefaultExperiment of
            the components that run as FMUs (which must agree), else (start
            time only) 0; a missing stop time or step raises ValueError saying
            which. ``info["experiment_source"]`` says where each came from.
        coupling: an :class:`Algorithm` or its name; ``coupling_options`` (e.g.
            ``tolerance``, ``max_iterations`` of the iterated coupling) go to it,
            and an option it does not accept raises ValueError naming it.
        extrapolation: default input extrapolation ("constant", "linear", "quadratic").
        observers: extra read-only observers (a recorder is always attached).
        prefer: "fmu" or "in-process" for components that have both.
        setup_tolerance: the integration tolerance given to every slave's
            ``fmi2SetupExperiment`` (None: undefined); not the coupling's
            ``tolerance``.
        divergence_limit: outputs beyond this magnitude stop the run.
        divergence_factor: outputs growing by more than this factor over their
            initial scale stop the run (None: off); ``divergence_floor`` is the
            least initial scale, in each variable's unit (see
            :class:`master.wiring.Wiring`).

    Use as a context manager or call :meth:`run` (which closes everything).
    """

    def __init__(self, system: System, *, step: float | None = None, stop_time: float | None = None,
                 start_time: float | None = None, coupling="jacobi", extrapolation="constant",
                 observers=(), prefer: str = "fmu", setup_tolerance: float | None = None,
                 divergence_limit: float = 1e30, divergence_factor: float | None = 1e6,
                 divergence_floor: float = 1e-3, record=None, unzip_root=None,
                 **coupling_options):
        if prefer not in ("fmu", "in-process"):
            raise ValueError("prefer must be 'fmu' or 'in-process'")
        self.system = system
        #: model descriptions of the components that run as FMUs, read (and
        #: checked: FMI version, interface, clocks) before any FMU is called
        self.infos: dict[str, ModelInfo] = {
            c.name: read_fmu_info(c.fmu) for c in system.components if runs_as_fmu(c, prefer)}
        self._parameters = {c.name: check_parameters(c, self.infos[c.name])
                            for c in system.components if c.name in self.infos}
        given = {"startTime": start_time, "stopTime": stop_time, "stepSize": step}
        de, sources = default_experiment(system, self.infos,
                                         [k for k, v in given.items() if v is not None])
        missing = [key for key in ("stopTime", "stepSize") if given[key] is None and key not in de]
        if missing:
            raise ValueError(
                "no " + " and no ".join(_EXPERIMENT[k] for k in missing) + ": give "
                + " and ".join("stop_time" if k == "stopTime" else "step" for k in missing)
                + " (neither the system nor any FMU declares a DefaultExperiment "
                + " or ".join(missing) + ")")
        self.experiment_source = {k: ("given" if given[k] is not None else sources.get(k, "default"))
                                  for k in _EXPERIMENT}
        self.start_time = float(start_time if start_time is not None else de.get("startTime", 0.0))
        self.stop_time = float(stop_time if stop_time is not None else de["stopTime"])
        self.h = float(step if step is not None else de["stepSize"])
        self.n_steps = step_count(self.start_time, self.stop_time, self.h)
        self.algorithm: Algorithm = make_algorithm(coupling, **coupling_options)
        self.extrapolation = extrapolation
        self.recorder = TimeSeriesRecorder(record)
        self.observers: list[Observer] = [self.recorder, *observers]
        if setup_tolerance is not None and not float(setup_tolerance) > 0:
            raise ValueError(f"setup_tolerance must be > 0, got {setup_tolerance}")
        self.prefer, self.setup_tolerance = prefer, setup_tolerance
        self.divergence_limit = divergence_limit
        self.divergence_factor, self.divergence_floor = divergence_factor, divergence_floor
        self.unzip_root = unzip_root
        self.slaves: dict = {}
        self.wiring: Wiring | None = None
        self.step_index = 0
        self.time = self.start_time
        self.done = False
        self.iterations: list[int] = []
        self.terminated_by: TerminationRequest | None = None
        self.cleanup_errors: list[str] = []
        self.wall_time = 0.0
        self.step_wall_time = 0.0

    # -- lifecycle
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self) -> None:
        """Terminate and free every slave instance (each one, whatever fails);
        raises the first failure after all are freed."""
        errors = self._close_all()
        if errors:
            raise errors[0]

    def _close_all(self) -> list[Exception]:
        errors = []
        for slave in reversed(list(self.slaves.values())):
            try:
                slave.close()
            except Exception as exc:  # noqa: BLE001 - keep freeing the others
                errors.append(exc)
        self.slaves = {}
        return errors

    def _instantiate(self):
        """Create every slave, checking the in-process slaves' parameters and
        every connection before the first FMU call (fmi2Instantiate)."""
        comps = self.system.components
        created = {}
        for comp in comps:
            if comp.name not in self.infos:
                created[comp.name] = make_slave(comp, self.prefer, self.unzip_root)
                self.slaves[comp.name] = created[comp.name]
        infos = {**self.infos, **{n: s.info for n, s in created.items()}}
        for comp in comps:
            if comp.name in created:
                self._parameters[comp.name] = check_parameters(comp, infos[comp.name])
        for conn in self.system.connections:
            check_connection(conn, infos)
        for comp in comps:
            if comp.name in self.infos:
                self.slaves[comp.name] = make_slave(comp, self.prefer, self.unzip_root,
                                                    info=self.infos[comp.name])
        self.slaves = {c.name: self.slaves[c.name] for c in comps}

    def _initialize(self):
        t0 = self.start_time
        slaves = self.slaves
        for slave in slaves.values():
            slave.setup(t0, self.stop_time, self.setup_tolerance)
        for comp in self.system.components:
            if self._parameters.get(comp.name):
                slaves[comp.name].set_parameters(self._parameters[comp.name])
        for slave in slaves.values():
            slave.enter_initialization()
        self.wiring = w = Wiring(slaves, self.system.connections, self.extrapolation,
                                 self.divergence_limit, self.divergence_factor,
                                 self.divergence_floor, read=self._ports_read())
        # propagate connected values through feedthrough chains (one pass per component)
        try:
            for _ in range(len(slaves)):
                w.read_all(t0)
                values = w.connection_values()
                for name in w.names:
                    w.set_inputs(name, values)
        except CosimError as check:
            if check.status != "output check":
                raise
            # values read in initialisation mode are provisional: a slave that
            # refuses to leave it (a bad parameter) has the real error
            for slave in slaves.values():
                slave.exit_initialization()
            raise
        for slave in slaves.values():
            slave.exit_initialization()
        w.read_all(t0)
        w.accept()
        self.algorithm.prepare(w)

    def _ports_read(self):
        """What the observers read beside the connections: the union of their
        ``ports``, or None (every output) if one of them reads everything."""
        ports = []
        for obs in self.observers:
            if obs.ports is None:
                return None
            ports.extend(obs.ports)
        return ports

    def time_at(self, n: int) -> float:
        """t_n = t0 + n h, and exactly the stop time for n = N."""
        return self.stop_time if n == self.n_steps else self.start_time + n * self.h

    def run(self):
        """Run to the stop time (or a slave's termination request).

        Returns the Result; raises before the time loop (see the module
        docstring for what is raised and what is returned).
        """
        begin = _time.perf_counter()
        try:
            self._instantiate()
            self._initialize()
            for obs in self.observers:
                obs.started(self)
        except BaseException as exc:
            for cleanup in self._close_all():
                if hasattr(exc, "add_note"):
                    exc.add_note(f"while cleaning up: {cleanup}")
            self.wall_time = _time.perf_counter() - begin
            for obs in self.observers:
                obs.finished(self, exc)
            raise
        error = None
        try:
            error = self._loop()
        finally:
            cleanup = self._close_all()
            if error is None and cleanup and self.terminated_by is None:
                error = cleanup.pop(0)
            self.cleanup_errors = [str(e) for e in cleanup]
            self.wall_time = _time.perf_counter() - begin
            for obs in self.observers:
                obs.finished(self, error)
        return build_result(self.recorder, self, error)

    def _loop(self) -> CosimError | None:
        """The time loop; returns the error that stopped it, if any."""
        stepping = _time.perf_counter()
        try:
            for n in range(self.n_steps):
                t = self.time_at(n)
                h = self.time_at(n + 1) - t
                try:
                    self.iterations.append(self.algorithm.step(self.wiring, t, h))
                    self.time = self.time_at(n + 1)
                except TerminationRequest as request:
                    self.terminated_by = request
                    self.iterations.append(1)
                    self.time = request.time
                    self.wiring.read_all(request.time)
                self.step_index = n + 1
                self.done = self.step_index == self.n_steps or self.terminated_by is not None
                for obs in self.observers:
                    obs.stepped(self)
                if self.terminated_by is not None:
                    break
        except CosimError as exc:
            return exc
        finally:
            self.step_wall_time = _time.perf_counter() - stepping
        return None

    def statistics(self) -> dict:
        """Run metadata for Result.info (coupling, step, iterations, timing)."""
        it = self.iterations
        stats = {"method": "cosim", **self.algorithm.describe(), "step": self.h,
                 "start_time": self.start_time, "stop_time": self.stop_time,
                 "extrapolation": self.extrapolation, "steps_taken": self.step_index,
                 "iterations": {"total": int(sum(it)), "mean": (sum(it) / len(it)) if it else 0.0,
                                "max": int(max(it)) if it else 0},
                 "experiment_source": dict(self.experiment_source),
                 "wall_time_s": self.wall_time,
                 "seconds_per_step": self.step_wall_time / self.step_index if self.step_index else None}
        return stats


def simulate(system: System, *, step=None, stop_time=None, **options):
    """Run a system once: ``Execution(system, step=..., stop_time=..., **options).run()``."""
    return Execution(system, step=step, stop_time=stop_time, **options).run()
