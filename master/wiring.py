"""The connections of a running system, resolved to value references.

A :class:`Wiring` holds, per slave, the outputs read once per communication
point and the connected inputs written once per step, the latest outputs, and
the extrapolation history of the connection values. Coupling algorithms use
it; observers read ``outputs`` and ``text`` only.

What is read: the sources of the connections and the outputs the observers
ask for (``read``: "component.variable" ports, None for every output), nothing
else; each slave's outputs of one type with one vector call prepared once
(the slave's ``real_reader`` / ``value_reader``), so a step costs one FMI call
per slave and type read, and one per slave and type written.

Types: every numeric output (floats, integers, enumerations, Booleans) is
carried as float64 in ``y`` (integers exactly up to 2**53); String and Binary
outputs in ``text``. A connection joins equal types only
(:func:`master.model.connectable`); a non-float connection always holds the
latest value (no extrapolation), a String/Binary one the value last read.

Per macro step nothing is resolved again: every slave reads its outputs into
its slice of one flat buffer ``y`` (``outputs[name]`` are views of it), the
connection values are one fancy index of ``y`` and each slave's inputs one
fancy index of the connection vector.

Divergence: a float output read that is not finite, exceeds
``divergence_limit`` in magnitude, or grows by more than ``divergence_factor``
over its *initial scale* (``|y|`` at the start time, after initialisation, but
at least ``divergence_floor`` in the variable's unit, or its declared
``nominal`` magnitude if larger) stops the run, naming the variable and the
time. A legitimate signal does not grow by a million from where it started;
an unstable explicit coupling grows exponentially from the first step, so this
stops it within a few orders of magnitude instead of 30.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from vbi_cosim.master.errors import CosimError
from vbi_cosim.master.extrapolation import Extrapolator, order_of
from vbi_cosim.master.model import FLOAT_TYPES, NUMERIC_TYPES, TEXT_TYPES, connectable
from vbi_cosim.master.system import Connection, split_port

#: the double-precision float type of each FMI version (read first, by real_reader)
_DOUBLE = ("Real", "Float64")
#: whether every element of a Boolean array is true (the ufunc itself: no wrapper)
_ALL = np.logical_and.reduce


def check_connection(conn: Connection, infos) -> tuple:
    """The (source, target) variables of a connection, or ValueError naming
    both ends: unknown variables, wrong causalities, different types."""
    sc, sv = split_port(conn.source)
    dc, dv = split_port(conn.target)
    ends = f"connection {conn.source} -> {conn.target}"
    try:
        svar = infos[sc].variable(sv)
        dvar = infos[dc].variable(dv)
    except ValueError as exc:
        raise ValueError(f"{ends}: {exc}") from None
    if svar.causality != "output":
        raise ValueError(f"{ends}: the source {conn.source} is not an output ({svar.causality})")
    if dvar.causality != "input":
        raise ValueError(f"{ends}: the target {conn.target} is not an input ({dvar.causality})")
    if not connectable(svar.type, dvar.type):
        raise ValueError(f"{ends}: {conn.source} is {svar.type} but {conn.target} is "
                         f"{dvar.type}; only equal types can be connected")
    return svar, dvar


@dataclass(frozen=True)
class Link:
    """One resolved connection: source output index -> target input index."""
    source: str
    source_index: int
    target: str
    target_index: int
    port_from: str
    port_to: str


def outputs_to_read(infos: Mapping, connections: Sequence[Connection], read=None) -> dict:
    """{component: output names to read, in value-reference order}: the
    connections' sources and the ports of ``read`` ("component.variable"; None:
    every output). A port that is no output is left to whoever asked for it."""
    wanted = {n: set() for n in infos}
    for conn in connections:
        sc, sv = split_port(conn.source)
        wanted[sc].add(sv)
    for port in (read or ()):
        comp, _, var = port.partition(".")
        if comp in wanted:
            wanted[comp].add(var)
    return {n: [v for v in info.names("output") if read is None or v in wanted[n]]
            for n, info in infos.items()}


def _by_type(names: list, variables) -> list:
    """The numeric names grouped by type: the double reals first, then the other
    types in first-seen order (each group contiguous, read with one call)."""
    types = [variables[v].type for v in names]
    order = [t for t in _DOUBLE if t in types]
    order += [t for t in dict.fromkeys(types) if t in NUMERIC_TYPES and t not in _DOUBLE]
    return [v for t in order for v in names if variables[v].type == t]


class Wiring:
    """Resolved connections and the interface values of a running system.

    Args:
        slaves: running slaves by component name, in system order.
        connections: the system's connections.
        extrapolation: default extrapolation for connections without their own.
        divergence_limit: an output with ``|y|`` above this counts as diverged.
        divergence_factor: an output with ``|y|`` above this factor times its
            initial scale counts as diverged (None: no relative check).
        divergence_floor: least initial scale (variable's unit), so an output
            starting at zero is judged against factor x floor.
        read: the ports ("component.variable") read beside the connections'
            sources (None: every output of every slave).
    """

    def __init__(self, slaves: Mapping[str, object], connections: Sequence[Connection],
                 extrapolation: str = "constant", divergence_limit: float = 1e30,
                 divergence_factor: float | None = 1e6, divergence_floor: float = 1e-3,
                 read=None):
        self.slaves = dict(slaves)
        self.names = list(self.slaves)
        self.divergence_limit = float(divergence_limit)
        self.divergence_factor = None if divergence_factor is None else float(divergence_factor)
        self.divergence_floor = float(divergence_floor)
        infos = {n: s.info for n, s in self.slaves.items()}
        self._lay_out_outputs(outputs_to_read(infos, connections, read))
        self._connect(connections, infos, extrapolation)
        self._make_readers()
        self._make_writers()
        self._prepare_checks()

    # -- construction, one job each
    def _lay_out_outputs(self, to_read: dict) -> None:
        """``out_names``/``out_vrs``/``out_types`` (numeric, by type), the text
        outputs, and the flat buffer ``y`` with each slave's slice."""
        self.out_names: dict[str, list[str]] = {}
        self.out_vrs: dict[str, list[int]] = {}
        self.out_types: dict[str, list[str]] = {}
        self.text_names: dict[str, list[str]] = {}
        self.text: dict[str, dict[str, object]] = {}
        for name, slave in self.slaves.items():
            variables = slave.info.variables
            numeric = _by_type(to_read[name], variables)
            self.out_names[name] = numeric
            self.out_vrs[name] = [variables[v].vr for v in numeric]
            self.out_types[name] = [variables[v].type for v in numeric]
            self.text_names[name] = [v for v in to_read[name] if variables[v].type in TEXT_TYPES]
            self.text[name] = {v: None for v in self.text_names[name]}
        offsets, start = {}, 0
        for n in self.names:
            offsets[n] = start
            start += len(self.out_vrs[n])
        self.y = np.full(start, np.nan)
        self._slices = {n: slice(offsets[n], offsets[n] + len(self.out_vrs[n]))
                        for n in self.names}
        self.outputs: dict[str, np.ndarray] = {n: self.y[self._slices[n]] for n in self.names}

    def _connect(self, connections, infos, extrapolation: str) -> None:
        """The links (numeric connections, each source's index in ``y``), the
        inputs each slave gets, the text connections and the extrapolator."""
        self.in_vrs: dict[str, list[int]] = {n: [] for n in self.names}
        self.in_names: dict[str, list[str]] = {n: [] for n in self.names}
        self.in_types: dict[str, list[str]] = {n: [] for n in self.names}
        self._text_links: dict[str, list[tuple]] = {n: [] for n in self.names}
        #: every connection as (source component, variable, target component,
        #: variable), String/Binary ones included (for the feedthrough graph)
        self.ports: list[tuple[str, str, str, str]] = []
        links, orders, floats = [], [], []
        for conn in connections:
            svar, dvar = check_connection(conn, infos)
            sc, sv = split_port(conn.source)
            dc, dv = split_port(conn.target)
            self.ports.append((sc, sv, dc, dv))
            if svar.type in TEXT_TYPES:
                self._text_links[dc].append((sc, sv, dvar.type, dvar.vr))
                continue
            self.in_vrs[dc].append(dvar.vr)
            self.in_names[dc].append(dv)
            self.in_types[dc].append(dvar.type)
            links.append(Link(sc, self.out_names[sc].index(sv), dc, len(self.in_vrs[dc]) - 1,
                              conn.source, conn.target))
            is_float = svar.type in FLOAT_TYPES
            orders.append(order_of(conn.extrapolation or extrapolation) if is_float else 0)
            floats.append(is_float)
        self.links = links
        #: per connection: True for a float, False for an integer/Boolean one
        self.float_links = np.array(floats, dtype=bool)
        self.extrapolator = Extrapolator(orders)
        self._src = np.array([self.flat_index(l.source, l.source_index) for l in links],
                             dtype=np.intp)
        self._into = {n: [i for i, l in enumerate(links) if l.target == n] for n in self.names}
        self._gather = {}      # per slave: the connection feeding each input, in input order
        for n in self.names:
            idx = np.empty(len(self.in_vrs[n]), dtype=np.intp)
            for i in self._into[n]:
                idx[links[i].target_index] = i
            self._gather[n] = idx

    def _make_readers(self) -> None:
        self._readers = {n: _reader(self.slaves[n], self.out_vrs[n], self.out_types[n],
                                    self.outputs[n], self.text_names[n], self.text[n])
                         for n in self.names}
        self._read_calls = [r for r in self._readers.values() if r is not None]

    def _make_writers(self) -> None:
        self._writers = {n: _writer(self.slaves[n], self.in_vrs[n], self.in_types[n],
                                    self._text_links[n], self.text)
                         for n in self.names}
        self._in_buf = {n: np.empty(len(self.in_vrs[n])) for n in self.names}

    def _prepare_checks(self) -> None:
        """Per float output read: its limit (see :meth:`_track`); integers and
        Booleans are never judged."""
        size = self.y.size
        self._limit = np.full(size, self.divergence_limit)
        self._float = np.array([t in FLOAT_TYPES for n in self.names for t in self.out_types[n]],
                               dtype=bool)
        self._limit[~self._float] = np.inf
        self._points = 0                                      # communication points read
        self._scale = np.zeros(size)
        self._floor = self._scale_floors()
        self._mag, self._ok = np.empty(size), np.empty(size, dtype=bool)

    # -- connection values (one entry per link)
    def connection_values(self) -> np.ndarray:
        """Current source outputs, one per connection (a new array)."""
        return self.y[self._src]

    def flat_index(self, name: str, i: int) -> int:
        """Position of output ``i`` of slave ``name`` in the flat buffer ``y``."""
        return self._slices[name].start + i

    def links_into(self, name: str) -> list[int]:
        """Indices of the connections feeding slave ``name``."""
        return self._into[name]

    def set_inputs(self, name: str, values: np.ndarray) -> None:
        """Write the connected inputs of one slave (one vector call per type) from
        connection values ``values`` (one per connection)."""
        write = self._writers[name]
        if write is not None:
            buf = self._in_buf[name]
            values.take(self._gather[name], out=buf)
            write(buf)

    def read_outputs(self, name: str, t: float) -> np.ndarray:
        """Read the outputs of one slave (one vector call per type) and check them."""
        read = self._readers[name]
        if read is not None:
            read()
        self._check(self._slices[name], t)
        return self.outputs[name]

    def read_all(self, t: float) -> None:
        """Read every slave's outputs (one vector call per slave and type), then
        check all."""
        for read in self._read_calls:
            read()
        np.less_equal(np.abs(self.y, out=self._mag), self._limit, out=self._ok)  # NaN: False
        if not _ALL(self._ok):
            self._check(slice(0, self.y.size), t)

    def accept(self) -> None:
        """The outputs now in ``y`` are the step's result: push the connection
        values to the extrapolation history (and learn the initial scales)."""
        self.extrapolator.push_from(self.y, self._src)
        if self._points < 1 and self.divergence_factor is not None:
            self._track()

    def _check(self, sl: slice, t: float) -> None:
        y = self.y[sl]
        mag, ok = self._mag[sl], self._ok[sl]
        np.abs(y, out=mag)
        np.less_equal(mag, self._limit[sl], out=ok)      # False for NaN as well
        if ok.all():
            return
        bad = np.flatnonzero(~(np.abs(y) <= self._limit[sl]))
        offset = sl.start or 0
        owner = next(n for n in self.names
                     if self._slices[n].start <= offset + bad[0] < self._slices[n].stop)
        own = self._slices[owner]
        local = [offset + i - own.start for i in bad if own.start <= offset + i < own.stop]
        yo = self.y[own]
        names = [f"{self.out_names[owner][i]} = {float(yo[i])!r}" for i in local]
        if not np.isfinite(yo[local]).all():
            what = "non-finite"
        elif (np.abs(yo[local]) > self.divergence_limit).any():
            what = "diverged"
        else:
            what = "diverged"
            scale = np.maximum(self._scale[own][local], self._floor[own][local])
            names = [f"{n} (grew beyond {self.divergence_factor:g} x its initial "
                     f"scale {s:.3g})" for n, s in zip(names, scale)]
        raise CosimError(owner, "fmi2GetReal", t, f"{what} output: " + ", ".join(names),
                         status="output check", log=list(self.slaves[owner].log))

    def _scale_floors(self) -> np.ndarray:
        """Per output: the least initial scale, ``divergence_floor`` or the
        variable's declared nominal magnitude if larger (an output that starts
        at zero and is declared of order nominal may grow to factor x nominal)."""
        floors = []
        for n in self.names:
            variables = self.slaves[n].info.variables
            for v in self.out_names[n]:
                nominal = getattr(variables[v], "nominal", None)
                floors.append(max(self.divergence_floor,
                                  abs(nominal) if nominal is not None else 0.0))
        return np.array(floors, dtype=float)

    def _track(self) -> None:
        """Initial scales from the first accepted point (the end of
        initialisation); from then on the per-output limit is
        min(divergence_limit, factor x max(scale, floor))."""
        np.maximum(self._scale, np.abs(self.y), out=self._scale)
        self._points += 1
        np.minimum(self.divergence_limit,
                   self.divergence_factor * np.maximum(self._scale, self._floor),
                   out=self._limit)
        self._limit[~self._float] = np.inf


def _groups(vrs, types):
    """(type, start, stop, value references) per run of one type, in order."""
    groups, start = [], 0
    for i in range(1, len(types) + 1):
        if i == len(types) or types[i] != types[start]:
            groups.append((types[start], start, i, list(vrs[start:i])))
            start = i
    return groups


def _reader(slave, vrs, types, out: np.ndarray, text_names, text: dict):
    """A function filling ``out`` with the slave's numeric outputs ``vrs`` (each
    type a contiguous run, read by one prepared reader) and ``text`` with its
    String/Binary ones; None when there is nothing to read."""
    readers = [slave.real_reader(refs, out[a:b]) if t in _DOUBLE
               else slave.value_reader(t, refs, out[a:b])
               for t, a, b, refs in _groups(vrs, types)]
    info = slave.info
    text_groups = {}
    for v in text_names:
        text_groups.setdefault(info.variables[v].type, []).append(v)
    if not text_groups:
        if len(readers) <= 1:
            return readers[0] if readers else None

        def read():
            for r in readers:
                r()
        return read

    def read_with_text():
        for r in readers:
            r()
        for t, names in text_groups.items():
            values = slave.get_values(t, [info.variables[v].vr for v in names])
            for name, value in zip(names, values):
                text[name] = value
    return read_with_text


def _writer(slave, vrs, types, text_links, text: dict):
    """A function writing a float vector (one value per connected numeric
    input, in input order) to the slave, one prepared writer per type, and its
    String/Binary inputs from ``text``; None when nothing is connected."""
    rank = {t: (t not in _DOUBLE, t) for t in types}        # doubles first, then by type
    order = np.array(sorted(range(len(types)), key=lambda i: rank[types[i]]), dtype=np.intp)
    sorted_types = [types[i] for i in order]
    sorted_vrs = [vrs[i] for i in order]
    writers = []
    for t, a, b, refs in _groups(sorted_vrs, sorted_types):
        write = slave.real_writer(refs) if t in _DOUBLE else slave.value_writer(t, refs)
        writers.append((write, np.array(order[a:b], dtype=np.intp)))
    if not text_links:
        if not writers:
            return None
        if len(writers) == 1 and np.array_equal(writers[0][1], np.arange(len(vrs))):
            return writers[0][0]

    def write(values):
        for w, idx in writers:
            w(values[idx])
        for source, var, t, vr in text_links:
            value = text[source][var]
            if value is not None:
                slave.set_values(t, [vr], [value])
    return write
