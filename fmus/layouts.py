"""The build-time layouts of the VBI FMUs and the names they give, without the
variable records of ``fmus.interface``: the PlanarVehicle layout (checked, its
DOFs, its start values), the contact points of a ModalBridge layout, the port
names of each contact point, road point and axle, the published names of the
HalfCarVehicle (:data:`HALF_CAR_NAMES`), and the wiring of the three default FMUs
(:data:`VBI_CONNECTIONS`, :data:`ROAD_CONNECTIONS`). Positions along the road from
the bridge's left support; SI units.

This module imports nothing, so it can be packed into the FMUs.
"""
from __future__ import annotations

HALF_CAR_WHEELS = ("front", "rear")
"""The point names of the published two-axle FMUs (the default builds of
ModalBridge and RoadProfile, and HalfCarVehicle): point 1 is the front axle,
point 2 the rear one. Layout builds name their points by number (``p{k}_...``)."""


def contact_point_names(layout: dict, k: int) -> tuple[str, str, str]:
    """(position input, contact-force input, deflection output) of contact point k
    (1-based) of the ModalBridge of ``layout``: ``p{k}_position``,
    ``p{k}_contact_force``, ``p{k}_deflection``; the default build (empty
    layout): ``front_axle_position``, ``front_contact_force``, ``front_deflection``
    and the same for ``rear``."""
    if not layout:
        wheel = HALF_CAR_WHEELS[k - 1]
        return f"{wheel}_axle_position", f"{wheel}_contact_force", f"{wheel}_deflection"
    return f"p{k}_position", f"p{k}_contact_force", f"p{k}_deflection"


def deck_rate_names(k: int) -> tuple[str, str]:
    """(deck rate output, deck slope output) of contact point k (1-based) of a
    ModalBridge built with ``contact_rates``: ``p{k}_deflection_rate``,
    ``p{k}_slope``."""
    return f"p{k}_deflection_rate", f"p{k}_slope"


def axle_port(i: int, quantity: str) -> str:
    """The PlanarVehicle variable of axle i (1-based, front to rear) for a quantity
    (``position``, ``contact_force``, ``contact``, ``deck_deflection``,
    ``road_elevation``, ``deck_deflection_rate``, ``deck_slope``,
    ``road_slope``): ``axle{i}_{quantity}``."""
    return f"axle{i}_{quantity}"


def road_point_names(layout: dict, k: int) -> tuple[str, str, str]:
    """(position input, elevation output, slope output) of point k (1-based) of the
    RoadProfile of ``layout``: ``p{k}_position``, ``p{k}_elevation``,
    ``p{k}_slope``; the default build (empty layout): ``front_axle_position``,
    ``front_elevation`` and the same for ``rear`` (no slopes)."""
    if not layout:
        wheel = HALF_CAR_WHEELS[k - 1]
        return f"{wheel}_axle_position", f"{wheel}_elevation", f"{wheel}_slope"
    return f"p{k}_position", f"p{k}_elevation", f"p{k}_slope"


def effect_output(point: str, effect: str) -> str:
    """The output of one load effect at a named point: ``{point}_{effect}``."""
    return f"{point}_{effect}"


def bridge_contact_points(layout: dict) -> int:
    """The number of contact points of the ModalBridge of ``layout`` (2 for the
    default build); ValueError naming a bad count."""
    if not layout:
        return len(HALF_CAR_WHEELS)
    n = layout.get("contact_points")
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"ModalBridge layout: contact_points = {n!r}: expected an "
                         "integer >= 1")
    return n


DEFAULT_PLANAR_LAYOUT = {"axles_per_body": [2], "contact_rates": False}
"""The layout of a PlanarVehicle FMU built without one: the half-car (one body on
two axles, no tyre damping), with the H20-44 start values (``H20_44``)."""


def planar_layout(vehicle) -> dict:
    """The build-time layout of the PlanarVehicle FMU of ``vehicle`` (a
    ``params.PlanarVehicle``, or a ``HalfCar`` as one): ``axles_per_body`` (one or
    two bodies: tractor, trailer) and ``contact_rates`` (true if a tyre has a
    dashpot: the FMU then takes the rates of the deck and road under each wheel)."""
    v = vehicle.as_planar() if hasattr(vehicle, "as_planar") else vehicle
    return {"axles_per_body": [len(b.axles) for b in v.bodies],
            "contact_rates": any(a.tyre_damping > 0 for a in v.axles)}


def checked_planar_layout(layout) -> dict:
    """``layout`` (a dict, empty for the default) with its defaults filled in;
    ValueError naming the bad entry."""
    out = dict(DEFAULT_PLANAR_LAYOUT)
    out.update(layout or {})
    unknown = sorted(set(out) - set(DEFAULT_PLANAR_LAYOUT))
    if unknown:
        raise ValueError(f"PlanarVehicle layout: unknown entries {unknown}")
    per_body = out["axles_per_body"]
    if not isinstance(per_body, (list, tuple)) or not 1 <= len(per_body) <= 2 or not all(
            isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in per_body):
        raise ValueError(f"PlanarVehicle layout: axles_per_body = {per_body!r}: expected "
                         "one or two positive integers (tractor, trailer)")
    if not isinstance(out["contact_rates"], bool):
        raise ValueError(f"PlanarVehicle layout: contact_rates = {out['contact_rates']!r}: "
                         "expected true or false")
    out["axles_per_body"] = list(per_body)
    return out


def planar_dof_names(layout) -> tuple[str, ...]:
    """The DOF outputs in the order of the state vector (``vehicle.vehicle_model``):
    y_s, theta (not for one body on one axle), theta_2 (a trailer), y_t1 .. y_tn."""
    per_body = checked_planar_layout(layout)["axles_per_body"]
    bodies = ("y_s",) if per_body == [1] else ("y_s", "theta") if len(per_body) == 1 \
        else ("y_s", "theta", "theta_2")
    return bodies + tuple(f"y_t{i + 1}" for i in range(sum(per_body)))


H20_44 = {"body_mass": 17_000.0, "pitch_inertia": 90_000.0, "front_axle_mass": 600.0,
          "rear_axle_mass": 1_000.0, "front_suspension_stiffness": 232e3,
          "rear_suspension_stiffness": 746e3, "front_suspension_damping": 50e3,
          "rear_suspension_damping": 70e3, "front_tyre_stiffness": 1.57e6,
          "rear_tyre_stiffness": 3.14e6, "front_axle_distance": 3.8,
          "rear_axle_distance": 1.5}
"""The H20-44 half-car (``params.HalfCar`` fields, SI): the start values of the
vehicle FMUs built without a layout."""


def planar_start_values(per_body) -> dict:
    """Start values: the H20-44 half-car's (``H20_44``) for the default layout; for
    any other layout placeholders that make a valid vehicle (bodies of the
    half-car's body, axles of its rear axle 1.3 m apart), meant to be replaced by
    the vehicle's values that a build for a scenario writes."""
    half = H20_44
    if per_body == [2]:
        axles = [("front", half["front_axle_distance"]), ("rear", -half["rear_axle_distance"])]
        out = {"body1_mass": half["body_mass"], "body1_pitch_inertia": half["pitch_inertia"]}
        for i, (side, position) in enumerate(axles, start=1):
            out.update({f"axle{i}_position_on_body": position,
                        f"axle{i}_mass": half[f"{side}_axle_mass"],
                        f"axle{i}_suspension_stiffness": half[f"{side}_suspension_stiffness"],
                        f"axle{i}_suspension_damping": half[f"{side}_suspension_damping"],
                        f"axle{i}_tyre_stiffness": half[f"{side}_tyre_stiffness"],
                        f"axle{i}_tyre_damping": 0.0})
        return out
    out, i = {}, 1
    for b, n in enumerate(per_body, start=1):
        out.update({f"body{b}_mass": half["body_mass"],
                    f"body{b}_pitch_inertia": half["pitch_inertia"]})
        first = (0.0 if n == 1 else 2.0) if b == 1 else -2.0
        for j in range(n):
            out.update({f"axle{i}_position_on_body": first - 1.3 * j,
                        f"axle{i}_mass": half["rear_axle_mass"],
                        f"axle{i}_suspension_stiffness": half["rear_suspension_stiffness"],
                        f"axle{i}_suspension_damping": half["rear_suspension_damping"],
                        f"axle{i}_tyre_stiffness": half["rear_tyre_stiffness"],
                        f"axle{i}_tyre_damping": 0.0})
            i += 1
    if len(per_body) == 2:
        out.update(pin_tractor=-1.0 - 1.3 * max(per_body[0] - 2, 0), pin_trailer=4.0)
    return out


HALF_CAR_NAMES = (
    # (HalfCarVehicle variable, PlanarVehicle variable of the default layout,
    #  what else differs), in the HalfCarVehicle's registration order
    ("body_mass", "body1_mass", {}),
    ("pitch_inertia", "body1_pitch_inertia", {}),
    ("front_axle_mass", "axle1_mass", {}),
    ("rear_axle_mass", "axle2_mass", {}),
    ("front_suspension_stiffness", "axle1_suspension_stiffness", {}),
    ("rear_suspension_stiffness", "axle2_suspension_stiffness", {}),
    ("front_suspension_damping", "axle1_suspension_damping", {}),
    ("rear_suspension_damping", "axle2_suspension_damping", {}),
    ("front_tyre_stiffness", "axle1_tyre_stiffness", {}),
    ("rear_tyre_stiffness", "axle2_tyre_stiffness", {}),
    ("front_axle_distance", "axle1_position_on_body", {}),
    ("rear_axle_distance", "axle2_position_on_body",
     {"negated": True, "description": "The rear axle behind (+) the body's centre of "
                                      "mass: minus its position on the body"}),
    ("speed", "speed", {}),
    ("initial_front_axle_position", "initial_front_axle_position", {}),
    ("beta", "beta", {}),
    ("gamma", "gamma", {}),
    ("substeps", "substeps", {}),
    ("front_deck_deflection", "axle1_deck_deflection", {}),
    ("rear_deck_deflection", "axle2_deck_deflection", {}),
    ("front_road_elevation", "axle1_road_elevation", {}),
    ("rear_road_elevation", "axle2_road_elevation", {}),
    ("front_axle_position", "axle1_position", {}),
    ("rear_axle_position", "axle2_position", {}),
    ("front_contact_force", "axle1_contact_force", {}),
    ("rear_contact_force", "axle2_contact_force", {}),
    ("y_s", "y_s", {}),
    ("theta", "theta", {}),
    ("y_t1", "y_t1", {}),
    ("y_t2", "y_t2", {}),
    ("body_acceleration", "body_acceleration", {}),
    ("unilateral_contact", "unilateral_contact", {"start": False}),
)
"""The one table where an FMU name differs from the general vocabulary: the
HalfCarVehicle FMU (other tools use its names) is the PlanarVehicle interface of
one body on two axles (``DEFAULT_PLANAR_LAYOUT``) under the names of
``params.HalfCar``. Its parameters are the half-car's fields, so
``rear_axle_distance`` is a2 > 0 behind the centre of mass (the PlanarVehicle's
``axle2_position_on_body`` = -a2); its tyres are linear by default; it has no
tyre dashpots, no travel direction and no contact flags (the PlanarVehicle
variables not listed). The order keeps the FMU's value references."""


def half_car_port(k: int, quantity: str) -> str:
    """The HalfCarVehicle variable of axle k (1 front, 2 rear) for a PlanarVehicle
    quantity (``position``, ``contact_force``, ``deck_deflection``,
    ``road_elevation``): e.g. ``front_axle_position``."""
    return {generic: published for published, generic, _ in HALF_CAR_NAMES}[
        f"axle{k}_{quantity}"]


def _half_car_connections() -> tuple[tuple, tuple]:
    points = range(1, len(HALF_CAR_WHEELS) + 1)
    bridge = [contact_point_names({}, k) for k in points]
    road = [road_point_names({}, k) for k in points]
    vbi = [("vehicle", half_car_port(k, "position"), "bridge", bridge[k - 1][0])
           for k in points]
    vbi += [("vehicle", half_car_port(k, "contact_force"), "bridge", bridge[k - 1][1])
            for k in points]
    vbi += [("bridge", bridge[k - 1][2], "vehicle", half_car_port(k, "deck_deflection"))
            for k in points]
    roads = [("vehicle", half_car_port(k, "position"), "road", road[k - 1][0])
             for k in points]
    roads += [("road", road[k - 1][1], "vehicle", half_car_port(k, "road_elevation"))
              for k in points]
    return tuple(vbi), tuple(roads)


VBI_CONNECTIONS, ROAD_CONNECTIONS = _half_car_connections()
"""(source component, output, target component, input) of the three default FMUs
wired as a system (components ``COMPONENTS``): the vehicle-bridge loop, and the
road's (left out when a host feeds the roughness itself)."""

