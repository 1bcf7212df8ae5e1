"""ModalBridge FMU: the modal bridge of ``vbi_cosim``, any beam bridge or imported modes.

Inputs set before ``fmi2DoStep(t, h)`` are taken as their values at t + h (with
``substeps`` > 1 they are interpolated linearly from the values at t). Contact
forces are positive pushing the deck down; deflections are positive up and zero
for a contact point off the deck. The FE model and the modal basis are built at
initialisation from the parameters, not at import. The deflection under a contact
point is evaluated at its position input as it is now (direct feedthrough); it
does not depend on the force inputs until the next step.

Two builds of one class. The default build (empty ``LAYOUT``) is the simply
supported span of constant section with a front and a rear axle
(``interface.BRIDGE_VARIABLES``). A build from a layout (``fmus.specs.bridge_spec``)
carries any ``params.Girder`` -- continuous spans, sections per span or segment,
fixed ends -- or an imported modes file, as resources fixed at build time
(``resources/bridge.json``, ``resources/modes.csv``), with N contact points and
the load effects of ``vbi_cosim.core.load_effects`` at its named output points
(``interface.bridge_variables``).

This module defines the FMU's class; the build writes the pythonfmu entry script
that imports it.
"""
import dataclasses
import json
import os

import numpy as np
from pythonfmu import Fmi2Slave

from . import interface, layouts, physics, slave_base as base, steppers
from .start_values import LAYOUT

_BRIDGE = ("span", "flexural_rigidity", "mass_per_length", "damping_ratio", "elements",
           "modes", "condense_rotations")


def bridge_definition(bridge) -> dict:
    """The JSON data of a ``params.Bridge`` or ``params.Girder``: every field, tuples
    as lists, segments as {from, to, flexural_rigidity, mass_per_length}, and the
    modes file (if any) as the resource name ``interface.MODES_RESOURCE``."""
    out = {}
    for f in dataclasses.fields(bridge):
        value = getattr(bridge, f.name)
        if f.name == "segments":
            value = [{"from": s.start, "to": s.end, "flexural_rigidity": s.flexural_rigidity,
                      "mass_per_length": s.mass_per_length} for s in value]
        elif f.name == "modes_file":
            value = None if value is None else interface.MODES_RESOURCE
        elif isinstance(value, tuple):
            value = list(value)
        out[f.name] = value
    return out


def bridge_from_definition(definition: dict, resources, **scalars):
    """The ``params.Girder`` of ``bridge_definition`` data, its modes file (if any)
    taken from the folder ``resources``, with the given scalar fields replaced
    (the FMU's parameters). ValueError naming a bad field (``params`` checks)."""
    fields = {k: tuple(v) if isinstance(v, list) and k != "segments" else v
              for k, v in definition.items()}
    if fields.get("modes_file") is not None:
        fields["modes_file"] = os.path.join(str(resources), fields["modes_file"])
    fields.update(scalars)
    return physics.params.Girder(**fields)


def _layout_description(layout: dict) -> str:
    """What a layout build fixes at build time, for the FMU's description."""
    if not layout:
        return ""
    points = ", ".join(f"{p['name']} ({'/'.join(p['effects'])})" for p in layout["points"])
    settable = "modes" if layout.get("imported_modes") else \
        "damping_ratio, elements, modes, condense_rotations"
    return (f"Modal Euler-Bernoulli bridge built for {layout.get('summary', 'a bridge')}."
            " Fixed at build time: the "
            f"bridge (resources/{interface.BRIDGE_RESOURCE}"
            + (f", modes from resources/{interface.MODES_RESOURCE}"
               if layout.get("imported_modes") else "")
            + f"), {layout['contact_points']} contact points, the output points {points}."
            f" Parameters that remain: {settable}, beta, gamma, substeps. Load effects: "
            + ("mode-acceleration corrected (exact FE static part + modal remainder)."
               if layout.get("corrected") else "plain modal sums."))


@base.fmu_class
class ModalBridge(Fmi2Slave):
    """Simply supported Euler-Bernoulli bridge, modal (Teesta defaults)."""

    # the default build's description, or what a layout build fixes
    description = (f"{_layout_description(LAYOUT) or base.first_paragraph(__doc__)} "
                   f"{base.INPUT_TIMING}")

    def __init__(self, *, layout=None, start=None, **kwargs):
        """``layout`` and ``start`` (in-process use only, e.g. from a
        ``specs.FmuSpec``): the build-time layout and start values, else the packed
        ``start_values.LAYOUT`` and ``START``; the resources are read from
        ``resources``. ValueError for a start value of an unknown parameter."""
        super().__init__(**kwargs)
        self._layout = LAYOUT if layout is None else layout
        base.register(self, interface.bridge_variables(self._layout))
        for name, value in (start or {}).items():
            if name not in self._values:
                raise ValueError(f"ModalBridge: start value of {name!r}, not a parameter "
                                 "or input of this build")
            self._values[name] = value
        names = [layouts.contact_point_names(self._layout, k) for k in
                 range(1, layouts.bridge_contact_points(self._layout) + 1)]
        self._position_names = tuple(position for position, _, _ in names)
        self._force_names = tuple(force for _, force, _ in names)

    # ---- hooks: delegate to vbi_cosim
    def _make_core(self):
        names = [v.name for v in self._spec if v.kind == "parameter"]
        p = base.params(self, names)
        physics.params.Run(speed=1.0, beta=p["beta"], gamma=p["gamma"])  # validates
        if p["substeps"] < 1:
            raise ValueError(f"substeps = {p['substeps']!r}: must be >= 1")
        if self._layout:
            bridge = self._layout_bridge(p)
        else:
            bridge = physics.params.Bridge(**{n: p[n] for n in _BRIDGE})
        basis = physics.modal.modal_basis(bridge)
        step = base.DEFAULT_STEP / p["substeps"]
        stepper = steppers.BridgeStepper(basis, step, p["beta"], p["gamma"])
        stepper.midspan_shape = basis.shapes(bridge.reference_midspan)
        stepper.effects = None
        if self._layout:
            stepper.effects = steppers.EffectTable(self._load_effects(bridge, basis),
                                                   bool(self._layout.get("corrected")))
        return stepper

    def _layout_bridge(self, p: dict):
        if self.resources is None:
            raise ValueError("no resources folder: this ModalBridge needs its "
                             f"resources/{interface.BRIDGE_RESOURCE}")
        path = os.path.join(str(self.resources), interface.BRIDGE_RESOURCE)
        try:
            with open(path, encoding="utf-8") as handle:
                definition = json.load(handle)
        except (OSError, ValueError) as exc:
            raise ValueError(f"bridge definition {path!r}: {exc}") from None
        scalars = {n: p[n] for n in definition if n in p}
        return bridge_from_definition(definition, self.resources, **scalars)

    def _load_effects(self, bridge, basis):
        effects = physics.load_effects.load_effects(bridge, basis)
        built = [(q["name"], e) for q in self._layout["points"] for e in q["effects"]]
        if list(effects.keys) != built:
            raise ValueError(f"the load effects of the bridge {list(effects.keys)!r} are "
                             f"not those the FMU was built with {built!r}")
        if effects.adjoint is None and self._layout.get("corrected"):
            raise ValueError("the FMU was built with corrected load effects, the bridge "
                             "has no static flexibility")
        return effects

    def _loads(self, fraction=1.0):
        u = base.inputs(self, fraction)
        return base.derived(self, u, lambda: (tuple(u[n] for n in self._position_names),
                                              np.array([u[n] for n in self._force_names])))

    def _start_core(self, core, t0):
        core.start(*self._loads())

    def _step_core(self, core, t_next, fraction, dt):
        core.set_dt(dt)
        core.step(*self._loads(fraction))

    def _outputs(self, core):
        positions, forces = self._loads()
        q = core.x[:core.n_dof]
        out = [float(w) for w in core.deflections(positions)]
        if core.effects is not None:
            out += [float(e) for e in core.effects(q, positions, forces)]
        out.append(float(core.midspan_shape @ q))
        if self._layout.get("contact_rates"):
            out += deck_rates(core, positions)
        return out


def deck_rates(core, positions) -> list:
    """[dw/dt at each point..., dw/dx at each point...] of the current modal state
    (``interface.deck_rate_outputs``), zero off the deck."""
    n = core.n_dof
    rates = core.shapes(tuple(float(x) for x in positions)) @ core.x[n:2 * n]
    slopes = core.model.slopes(np.asarray(positions, dtype=float)) @ core.x[:n]
    return [float(r) for r in rates] + [float(s) for s in slopes]
