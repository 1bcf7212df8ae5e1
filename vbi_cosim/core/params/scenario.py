"""One crossing (``Scenario``): the bridge, the vehicles on it (``TrafficVehicle``),
the road and the run."""
from __future__ import annotations

from dataclasses import dataclass, fields

from .bridge import Bridge
from .checks import (LENGTH_RANGE, MAX_DENSE_WORK, MAX_SPEED, MAX_STEPS, MAX_STEP_MODES,
                     check, positive, within)
from .run import Road, Run
from .vehicles import HalfCar, PlanarVehicle, SprungMass, Vehicle


DIRECTIONS = (1, -1)
"""Travel directions: +1 toward +x (enters at the left support), -1 toward -x."""


@dataclass(frozen=True)
class TrafficVehicle:
    """One vehicle of the traffic on the deck (``Scenario.traffic``).

    Its front axle is at ``start`` at t = 0 and moves at ``speed`` in ``direction``:
    x_front(t) = start + direction speed t, and axle i is ``axle_offset[i]`` behind
    the front axle in the direction of travel, x_i(t) = x_front(t) - direction
    offset_i. Vehicles in one ``lane`` run over the same roughness realisation
    (``road.lane_road``). Give ``start`` or ``headway``, not both (neither: the
    first vehicle of its lane and direction starts ``Road.approach`` before the
    deck, see ``Scenario.vehicles``)."""

    vehicle: Vehicle
    """The vehicle (``HalfCar``, ``PlanarVehicle`` or ``SprungMass``)."""
    speed: float | None = None
    """Speed [m/s] > 0; None: ``Run.speed``."""
    direction: int = 1
    """+1 travels toward +x, -1 toward -x."""
    lane: int = 0
    """Lane number >= 0 (lane 0 is the scenario's ``Road``)."""
    start: float | None = None
    """Front-axle position at t = 0 [m] (x = 0 at the left support)."""
    headway: float | None = None
    """Distance [m] of the front axle behind the front axle of the previous vehicle
    of the same lane and direction in ``Scenario.traffic``; must exceed that
    vehicle's wheelbase (the axles do not overlap)."""

    def __post_init__(self):
        if not isinstance(self.vehicle, (HalfCar, SprungMass, PlanarVehicle)):
            raise ValueError(f"TrafficVehicle.vehicle = {self.vehicle!r}: expected a "
                             "HalfCar, PlanarVehicle or SprungMass")
        if self.speed is not None:
            positive(self, "speed")
            check("TrafficVehicle", "speed", self.speed, high=MAX_SPEED, high_open=False)
        if isinstance(self.direction, bool) or self.direction not in DIRECTIONS:
            raise ValueError(f"TrafficVehicle.direction = {self.direction!r}: must be +1 "
                             "(toward +x) or -1 (toward -x)")
        object.__setattr__(self, "direction", int(self.direction))
        if isinstance(self.lane, bool) or not isinstance(self.lane, int) or self.lane < 0:
            raise ValueError(f"TrafficVehicle.lane = {self.lane!r}: must be a non-negative "
                             "integer")
        if self.start is not None and self.headway is not None:
            raise ValueError(f"TrafficVehicle.start = {self.start!r}, headway = "
                             f"{self.headway!r}: give start or headway, not both")
        if self.start is not None:
            check("TrafficVehicle", "start", self.start, low=-LENGTH_RANGE[1],
                  high=LENGTH_RANGE[1], low_open=False, high_open=False)
        if self.headway is not None:
            positive(self, "headway")
            within(self, LENGTH_RANGE, "headway")


def resolve_traffic(traffic: tuple, bridge: "Bridge", road: "Road", run: "Run") -> tuple:
    """The traffic with every speed and start filled in (``Scenario.vehicles``)."""
    resolved, last = [], {}                          # (lane, direction) -> previous
    for k, tv in enumerate(traffic):
        key = (tv.lane, tv.direction)
        previous = last.get(key)
        if tv.start is not None:
            start = float(tv.start)
        elif tv.headway is not None:
            if previous is None:
                raise ValueError(f"Scenario.traffic[{k}].headway = {tv.headway!r}: no "
                                 f"previous vehicle in lane {tv.lane}, direction "
                                 f"{tv.direction:+d}; give start")
            if not tv.headway > previous.vehicle.wheelbase:
                raise ValueError(f"Scenario.traffic[{k}].headway = {tv.headway!r}: must "
                                 "exceed the wheelbase of the vehicle ahead, "
                                 f"{previous.vehicle.wheelbase:g} m (the axles would overlap)")
            start = previous.start - tv.direction * tv.headway
        elif previous is None:
            start = -road.approach if tv.direction == 1 else bridge.span + road.approach
        else:
            raise ValueError(f"Scenario.traffic[{k}]: vehicle {k + 1} follows another in "
                             f"lane {tv.lane}, direction {tv.direction:+d}; give its start "
                             "or headway")
        speed = run.speed if tv.speed is None else tv.speed
        last[key] = TrafficVehicle(tv.vehicle, speed=speed, direction=tv.direction,
                                   lane=tv.lane, start=start)
        resolved.append(last[key])
    return tuple(resolved)


def travel_distance(tv: TrafficVehicle, span: float) -> float:
    """Distance [m] a resolved vehicle travels until its last axle leaves the deck
    [0, span]: span + wheelbase - start toward +x, start + wheelbase toward -x."""
    if tv.direction == 1:
        return -tv.start + span + tv.vehicle.wheelbase
    return tv.start + tv.vehicle.wheelbase


@dataclass(frozen=True)
class Scenario:
    """One crossing: bridge, vehicle(s), road and run settings.

    ``traffic`` empty: one vehicle, ``vehicle``, at ``Run.speed`` toward +x from
    x = -approach. Otherwise the vehicles of ``traffic`` (``TrafficVehicle``), and
    ``vehicle`` must be ``traffic[0].vehicle``."""

    bridge: Bridge
    vehicle: Vehicle
    road: Road
    run: Run
    traffic: tuple = ()
    """Several vehicles (``TrafficVehicle``); empty: ``vehicle`` alone."""

    def __post_init__(self):
        if not isinstance(self.traffic, (tuple, list)) or not all(
                isinstance(tv, TrafficVehicle) for tv in self.traffic):
            raise ValueError(f"Scenario.traffic = {self.traffic!r}: expected a list of "
                             "TrafficVehicle")
        object.__setattr__(self, "traffic", tuple(self.traffic))
        if self.traffic and self.traffic[0].vehicle != self.vehicle:
            raise ValueError("Scenario.vehicle: must be traffic[0].vehicle, the first "
                             "vehicle of Scenario.traffic")
        vehicles = self.vehicles
        for k, tv in enumerate(vehicles):
            if tv.vehicle.wheelbase >= self.bridge.span:
                name = "vehicle" if not self.traffic else f"traffic[{k}].vehicle"
                raise ValueError(f"{name} wheelbase = {tv.vehicle.wheelbase:g} m: must be "
                                 f"shorter than Bridge.span = {self.bridge.span:g} m")
            if travel_distance(tv, self.bridge.span) <= 0.0:
                raise ValueError(f"Scenario.traffic[{k}].start = {tv.start!r}: the vehicle "
                                 "has left the deck at t = 0 (travelling "
                                 f"{'+x' if tv.direction == 1 else '-x'})")
        # the longest crossing time sets the run; the fastest vehicle the time a
        # wheel spends on the span
        times = [travel_distance(tv, self.bridge.span) / tv.speed for tv in vehicles]
        duration = max(times)
        if self.run.time_step > duration / 10:
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: must be at most a "
                             f"tenth of the crossing time {duration:g} s")
        fastest = max(tv.speed for tv in vehicles)
        on_span = self.bridge.span / fastest
        if self.run.time_step > on_span / 10:
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: must be at most a "
                             f"tenth of the time a wheel spends on Bridge.span, "
                             f"{on_span:g} s (span / speed)")
        steps = (duration + self.run.extra_time) / self.run.time_step
        if steps > MAX_STEPS:
            what = (f"approach + span + wheelbase at {self.run.speed:.6g} m/s" if not
                    self.traffic else "the longest crossing of Scenario.traffic")
            raise ValueError(f"Run.time_step = {self.run.time_step!r}: the run of "
                             f"{duration + self.run.extra_time:.6g} s ({what}, + extra_time) "
                             f"would take {steps:.3g} steps, more than {MAX_STEPS}; use a "
                             "larger time_step, a higher speed or less extra_time")
        if steps * self.bridge.modes > MAX_STEP_MODES:
            raise ValueError(f"Bridge.modes = {self.bridge.modes}: {steps:.3g} steps x "
                             f"{self.bridge.modes} modes exceeds {MAX_STEP_MODES:.3g}; use "
                             "fewer modes or a larger Run.time_step")
        dofs = self.bridge.modes + sum(tv.vehicle.n_dof for tv in vehicles)
        work = steps * dofs ** 3
        # only the coupled system is dense: moving forces (vbi off) solve independent
        # modal equations, steps x modes, guarded above
        if self.run.vbi and work > MAX_DENSE_WORK:
            raise ValueError(f"Bridge.modes = {self.bridge.modes}: {steps:.3g} steps of a "
                             f"dense {dofs}-DOF coupled system cost {work:.3g} > "
                             f"{MAX_DENSE_WORK:.3g}; use fewer modes or a larger "
                             "Run.time_step (moving forces, vbi off, are not limited so)")
        lines = self.bridge.lane_lines
        for k, tv in enumerate(vehicles):
            if lines and tv.lane >= len(lines):
                name = "vehicle" if not self.traffic else f"traffic[{k}]"
                raise ValueError(f"Scenario.{name}.lane = {tv.lane}: the deck has "
                                 f"{len(lines)} lane(s) (Bridge.lanes), numbered from 0")
        if self.run.method == "cosim" and self.bridge.girders is not None:
            raise ValueError("Run.method = 'cosim': the bridge FMUs model line bridges; a "
                             "deck (Bridge.girders) runs monolithic only")
        if self.run.method == "cosim" and any(isinstance(tv.vehicle, SprungMass)
                                              for tv in vehicles):
            raise ValueError("Run.method = 'cosim': the vehicle FMUs model planar vehicles "
                             "and the half-car; a sprung mass runs monolithic only")

    @property
    def vehicles(self) -> tuple:
        """The vehicles with speed [m/s] and start [m] resolved (``TrafficVehicle``,
        ``headway`` None): ``vehicle`` at ``Run.speed`` from x = -approach when
        ``traffic`` is empty. A vehicle without start or headway is the first of its
        lane and direction and starts ``Road.approach`` before the deck: at
        -approach toward +x, at span + approach toward -x; a headway puts its front
        axle that far behind the previous one's of the same lane and direction."""
        traffic = self.traffic or (TrafficVehicle(self.vehicle),)
        return resolve_traffic(traffic, self.bridge, self.road, self.run)


def field_names(cls) -> list[str]:
    return [f.name for f in fields(cls)]
