"""HalfCarVehicle FMU: the 4-DOF half-car of ``vbi_cosim``.

Inputs set before ``fmi2DoStep(t, h)`` are taken as their values at t + h (with
``substeps`` > 1 they are interpolated linearly from the values at t). DOFs are
measured from static equilibrium on a rigid smooth road, so the contact forces are
F_i = W_i + k_ti (y_ci - y_ti) with y_ci = deck deflection + road elevation under
wheel i (up +); F_i > 0 pushes the deck down. Linear tyres (``unilateral_contact``
false, the default here): a negative force means the wheel lifts off; it is
reported, not clipped. Unilateral tyres: the force is never negative, an
airborne wheel exerts none and its axle flies until touchdown. Axle positions:
x_front = x0 + v (t - t0), x_rear = x_front - (a1 + a2). Variables: see
``interface.VEHICLE_VARIABLES``.

This module defines the FMU's class; the build writes the pythonfmu entry script
that imports it.
"""
import numpy as np
from pythonfmu import Fmi2Slave

from . import interface, physics, slave_base as base, steppers

_HALF_CAR = tuple(n for n in interface.names(interface.VEHICLE, "parameter")
                  if n not in ("speed", "initial_front_axle_position", "beta", "gamma",
                               "substeps", "unilateral_contact"))
_DOFS = ("y_s", "theta", "y_t1", "y_t2")
"""The DOF outputs, in the order of the state vector (``_outputs`` relies on it)."""
assert tuple(interface.names(interface.VEHICLE, "output")[4:]) == _DOFS + ("body_acceleration",)


@base.fmu_class
class HalfCarVehicle(Fmi2Slave):
    """Half-car vehicle (H20-44 defaults) for vehicle-bridge interaction."""

    description = f"{base.first_paragraph(__doc__)} {base.INPUT_TIMING}"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        base.register(self, interface.VEHICLE_VARIABLES)

    # ---- hooks: delegate to vbi_cosim
    def _make_core(self):
        p = base.params(self, interface.names(interface.VEHICLE, "parameter"))
        physics.params.Run(speed=p["speed"], beta=p["beta"], gamma=p["gamma"])  # validates
        if p["substeps"] < 1:
            raise ValueError(f"substeps = {p['substeps']!r}: must be >= 1")
        if not np.isfinite(p["initial_front_axle_position"]):
            raise ValueError("initial_front_axle_position = "
                             f"{p['initial_front_axle_position']!r}: must be finite")
        car = physics.params.HalfCar(**{n: p[n] for n in _HALF_CAR})
        model = physics.vehicle.vehicle_model(car)
        step = base.DEFAULT_STEP / p["substeps"]
        return steppers.VehicleStepper(model, step, p["beta"], p["gamma"],
                                       unilateral=p["unilateral_contact"])

    def _contact(self, fraction=1.0):
        u = base.inputs(self, fraction)
        return base.derived(self, u, lambda: np.array(
            [u["front_deck_deflection"] + u["front_road_elevation"],
             u["rear_deck_deflection"] + u["rear_road_elevation"]]))

    def _start_core(self, core, t0):
        core.start(self._contact())

    def _step_core(self, core, t_next, fraction, dt):
        core.set_dt(dt)
        core.step(self._contact(fraction))

    def _outputs(self, core):
        v = self._values
        front = v["initial_front_axle_position"] + v["speed"] * (base.time(self) - self._t0)
        rear = front - v["front_axle_distance"] - v["rear_axle_distance"]
        forces = core.contact_forces(self._contact())
        x, n = core.x, core.n_dof
        return [float(front), float(rear), float(forces[0]), float(forces[1]),
                *x[:n].tolist(), float(x[2 * n])]
