"""PlanarVehicle FMU: any planar vehicle of ``vbi_cosim`` (one body on any number
of axles, or a tractor-semitrailer; the half-car is one body on two axles).

The structure (bodies, axles per body, whether the tyres have dashpots) is fixed
when the FMU is built (its LAYOUT, ``layouts.planar_layout``); the numbers are
parameters. Inputs set before ``fmi2DoStep(t, h)`` are taken as their values at
t + h (with ``substeps`` > 1 they are interpolated linearly from the values at t).
DOFs are measured from static equilibrium on a rigid smooth road; the contact
force of axle i is F_i = W_i + k_ti (y_ci - y_ti) + c_ti (y_ci' - y_ti') with
y_ci = deck deflection + road elevation under it (up +) and, with tyre dashpots,
y_ci' = dw/dt + direction v (dw/dx + dr/dx) from the rate inputs; F_i > 0 pushes
the deck down. Unilateral tyres (``unilateral_contact``, the default): the force
is never negative, an airborne wheel exerts none and its axle flies until it
touches down, the switch located within the (sub)step. Axle positions:
x_i = x_1(t0) + direction (v (t - t0) - offset_i), offset_i behind the front
axle. Variables: ``interface.planar_vehicle_variables(layout)``.

This module defines the FMU's class; the build writes the pythonfmu entry script
that imports it. In a host's process without a build (the master's in-process
slaves), :func:`with_layout` gives the class of a layout.
"""
import numpy as np
from pythonfmu import Fmi2Slave

from . import interface, layouts, physics, slave_base as base, steppers
from .start_values import LAYOUT


@base.fmu_class
class PlanarVehicle(Fmi2Slave):
    """Planar vehicle (bodies with bounce and pitch, axles with hop) for VBI."""

    description = f"{base.first_paragraph(__doc__)} {base.INPUT_TIMING}"
    layout = None
    """The layout of an in-process class (:func:`with_layout`); None: the build's."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._layout = layouts.checked_planar_layout(
            type(self).layout if type(self).layout is not None else LAYOUT)
        self._n_axles = sum(self._layout["axles_per_body"])
        axles = [f"axle{i}" for i in range(1, self._n_axles + 1)]
        self._deck = [f"{a}_deck_deflection" for a in axles]
        self._road = [f"{a}_road_elevation" for a in axles]
        self._rates = [(f"{a}_deck_deflection_rate", f"{a}_deck_slope", f"{a}_road_slope")
                       for a in axles] if self._layout["contact_rates"] else None
        base.register(self, interface.planar_vehicle_variables(self._layout))

    # ---- hooks: delegate to vbi_cosim
    def _make_core(self):
        names = [v.name for v in self._spec if v.kind == "parameter"]
        p = base.params(self, names)
        physics.params.Run(speed=p["speed"], beta=p["beta"], gamma=p["gamma"])  # validates
        if p["substeps"] < 1:
            raise ValueError(f"substeps = {p['substeps']!r}: must be >= 1")
        if p["direction"] not in (1, -1):
            raise ValueError(f"direction = {p['direction']!r}: must be +1 or -1")
        if not np.isfinite(p["initial_front_axle_position"]):
            raise ValueError("initial_front_axle_position = "
                             f"{p['initial_front_axle_position']!r}: must be finite")
        vehicle = _vehicle(p, self._layout)
        if self._rates is None:
            damped = [i for i, a in enumerate(vehicle.axles, start=1) if a.tyre_damping > 0]
            if damped:
                raise ValueError(f"axle{damped[0]}_tyre_damping = "
                                 f"{p[f'axle{damped[0]}_tyre_damping']!r}: this FMU was "
                                 "built without contact-rate inputs (layout contact_rates "
                                 "false); a tyre dashpot needs them")
        model = physics.vehicle.vehicle_model(vehicle)
        step = base.DEFAULT_STEP / p["substeps"]
        stepper = steppers.VehicleStepper(model, step, p["beta"], p["gamma"],
                                          unilateral=p["unilateral_contact"])
        # kinematics kept with the core, so a state set on a fresh instance has them
        stepper.signed_speed = p["direction"] * p["speed"]
        stepper.axle_shift = -p["direction"] * model.axle_offset
        return stepper

    def _contact(self, core, fraction=1.0):
        """(y_c, y_c') under the axles [m, m/s] at ``fraction`` of the step."""
        u = base.inputs(self, fraction)
        return base.derived(self, u, lambda: self._contact_of(core, u))

    def _contact_of(self, core, u):
        y = np.array([u[d] + u[r] for d, r in zip(self._deck, self._road)])
        if self._rates is None:
            return y, None
        s = core.signed_speed
        return y, np.array([u[w] + s * (u[dw] + u[dr]) for w, dw, dr in self._rates])

    def _start_core(self, core, t0):
        core.start(*self._contact(core))

    def _step_core(self, core, t_next, fraction, dt):
        core.set_dt(dt)
        core.step(*self._contact(core, fraction))

    def _outputs(self, core):
        front = float(self._values["initial_front_axle_position"])
        positions = front + core.signed_speed * (base.time(self) - self._t0) + core.axle_shift
        forces = core.contact_forces(*self._contact(core))
        out = []
        for x, f, on in zip(positions, forces, core.active):
            out += [float(x), float(f), 1.0 if on else 0.0]
        x, n = core.x, core.n_dof
        return out + x[:n].tolist() + [float(x[2 * n])]


def _vehicle(p: dict, layout: dict):
    """The ``params.PlanarVehicle`` of the flat parameter values ``p`` (ValueError
    naming the FMU parameter of a bad field, e.g. ``body1_mass``)."""
    P = physics.params
    bodies, i = [], 1
    for b, n in enumerate(layout["axles_per_body"], start=1):
        axles = []
        for _ in range(n):
            a = f"axle{i}"
            axles.append(_as_parameters(a, lambda a=a: P.Axle(
                position=p[f"{a}_position_on_body"], mass=p[f"{a}_mass"],
                suspension_stiffness=p[f"{a}_suspension_stiffness"],
                suspension_damping=p[f"{a}_suspension_damping"],
                tyre_stiffness=p[f"{a}_tyre_stiffness"], tyre_damping=p[f"{a}_tyre_damping"])))
            i += 1
        bodies.append(_as_parameters(f"body{b}", lambda b=b, axles=tuple(axles): P.Body(
            mass=p[f"body{b}_mass"], pitch_inertia=p[f"body{b}_pitch_inertia"], axles=axles)))
    pins = dict(pin_tractor=p["pin_tractor"], pin_trailer=p["pin_trailer"]) \
        if len(bodies) == 2 else {}
    return P.PlanarVehicle(bodies=tuple(bodies), **pins)


_FIELD_PARAMETER = {"position": "position_on_body"}
"""``params.Axle`` fields whose FMU parameter has another suffix."""


def _as_parameters(prefix: str, make):
    """``make()``; its ValueError ``Axle.<field> = ...`` or ``Body.<field> = ...``
    re-raised as ``<prefix>_<parameter> = ...`` (the name a host sets)."""
    try:
        return make()
    except ValueError as exc:
        head, dot, rest = str(exc).partition(".")
        field, space, tail = rest.partition(" ")
        if not dot or head not in ("Axle", "Body") or not space or not field.isidentifier():
            raise
        raise ValueError(f"{prefix}_{_FIELD_PARAMETER.get(field, field)} {tail}") from None


def with_layout(layout: dict) -> type:
    """The PlanarVehicle class of ``layout`` for a host that runs the class itself
    (no build, so no packed LAYOUT): a subclass whose ``layout`` is set."""
    return type(PlanarVehicle.__name__, (PlanarVehicle,),
                {"layout": layouts.checked_planar_layout(layout),
                 "__module__": PlanarVehicle.__module__})
