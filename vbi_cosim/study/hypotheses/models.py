"""The hypotheses for the gap to the paper: named, explicit changes of the corrected
model, each one reading of the paper's printed text (never tuned to its numbers)."""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from ...core.params import KMH, HalfCar, Scenario
from ...core.vehicle import half_car_matrices
from .. import paper
from ..scenarios import variant_scenario
from ..settings import StudySettings


def printed_half_car_matrices(v: HalfCar, eq1: bool = True, eq4: bool = True):
    """M, C, K of the half-car from the paper's eqs. 1-4 exactly as printed, for
    [y_s, theta, y_t1, y_t2] (tyre springs on the axle diagonals, as ours):

    - eq. 1: the rear suspension spring written k_s1 (y_s - y_t2 - theta a2) instead
      of k_s2 (...): row y_s of K is [2 k_s1, k_s1 (a1 - a2), -k_s1, -k_s1];
    - eq. 4: -k_s2 (y_s - y_t1 + theta a2) - c_s2 (y_s' - y_t2' + theta' a2): y_t1
      for y_t2 in the spring and +theta a2 for -theta a2 in spring and damper.

    Eqs. 2 and 3 are printed correctly (nose-up theta). ``eq1`` / ``eq4`` select
    which typos to keep. The paper's matrices eqs. 8-9 are the correct symmetric
    ones, i.e. ``vehicle.half_car_matrices``."""
    m, c, k = half_car_matrices(v)
    a1, a2 = v.front_axle_distance, v.rear_axle_distance
    ks1, ks2 = v.front_suspension_stiffness, v.rear_suspension_stiffness
    cs2 = v.rear_suspension_damping
    k, c = k.copy(), c.copy()
    if eq1:
        k[0] = [2 * ks1, ks1 * a1 - ks1 * a2, -ks1, -ks1]
    if eq4:
        k[3] = [-ks2, -ks2 * a2, ks2, v.rear_tyre_stiffness]
        c[3] = [-cs2, -cs2 * a2, 0.0, cs2]
    return m, c, k


@dataclass(frozen=True)
class Hypothesis:
    """One named hypothesis: how it departs from the corrected default."""

    name: str
    hypothesis: str
    """Which candidate cause it tests (1-6, see ``summary.conclusions``)."""
    label: str
    equations: str = "correct"
    """``correct`` (= the paper's matrices eqs. 8-9), ``printed`` (eqs. 1-4 as
    printed), ``printed-eq1`` / ``printed-eq4`` (one equation's typos only)."""
    coupling: str = "stiffness"
    """``stiffness`` (docs/physics.md, section 5) or ``inertia`` (the paper's eq. 26:
    the deck sees W_i plus the vehicle's inertia forces distributed statically)."""
    roughness_rows: str = "correct"
    """``correct`` (k_ti r_i on y_t1, y_t2) or ``shifted`` (on theta, y_t1: eq. 28
    read against a DOF vector that lacks y_s, eq. 7)."""
    bridge_roughness: bool = True
    """Stiffness coupling: the -phi k_t r terms in the bridge rows (eq. 28 has none)."""
    start: str = "equilibrium"
    """``equilibrium`` (static equilibrium on the road, the default), ``rest`` (z = 0,
    at rest: the equilibrium on a rigid smooth road, not on the rough one) or
    ``unloaded`` (springs and tyres unloaded at t = 0, gravity applied suddenly)."""
    approach: float | None = None
    """Approach length [m]; None = the base scenario's."""
    elements: int | None = None
    """Beam elements, with the time step dt = (span / elements) / v (the paper's
    dt = dL/v); None = the base mesh and time step."""
    band: tuple | None = None
    """(L, B) of eq. 30: dn = 1/L, n_max = 1/B; None = the base band."""
    base: str = "default"
    """``default`` or ``paper`` (the study's paper-compatible variant: sprung-only
    static reference, 2 modes, eq. 30 band L = 50 m, B = 0.1 m)."""
    reference: str = "own"
    """IM denominator: ``own`` (static maximum of the same response) or ``6.1mm``."""
    extras: dict = field(default_factory=dict, compare=False, hash=False)


HYPOTHESES = (
    Hypothesis("correct", "-", "corrected default (= the paper's matrices eqs. 8-9)"),
    Hypothesis("eqs-printed", "1", "eqs. 1-4 as printed (eq. 1 and eq. 4 typos)",
               equations="printed"),
    Hypothesis("eq1-printed", "1", "eq. 1 as printed only (k_s1 for k_s2)",
               equations="printed-eq1"),
    Hypothesis("eq4-printed", "1", "eq. 4 as printed only (y_t1 for y_t2, +theta a2)",
               equations="printed-eq4"),
    Hypothesis("inertia", "6", "eq. 26 inertia coupling, eq. 28 load (no r in bridge rows)",
               coupling="inertia"),
    Hypothesis("inertia-printed", "1+6", "eq. 26 inertia coupling with eqs. 1-4 as printed",
               coupling="inertia", equations="printed"),
    Hypothesis("no-bridge-r", "2", "eq. 28 with stiffness coupling: no -phi k_t r in the "
               "bridge rows", bridge_roughness=False),
    Hypothesis("rows-shifted", "2", "k_t1 r1, k_t2 r2 one row up (on theta, y_t1)",
               roughness_rows="shifted"),
    Hypothesis("rows-shifted-no-bridge-r", "2", "one row up and no bridge-row roughness "
               "(eq. 28 literally, y_s row 0)", roughness_rows="shifted",
               bridge_roughness=False),
    Hypothesis("rest-at-entrance", "3", "released at rest, z = 0, at the entrance "
               "(no approach)", start="rest", approach=0.0),
    Hypothesis("unloaded-at-entrance", "3", "released with unloaded springs at the "
               "entrance (gravity applied at t = 0)", start="unloaded", approach=0.0),
    Hypothesis("dt-dL/v-10", "4", "10 elements, dt = dL/v (one element per step)",
               elements=10),
    Hypothesis("dt-dL/v-20", "4", "20 elements, dt = dL/v", elements=20),
    Hypothesis("dt-dL/v-40", "4", "40 elements (the default mesh), dt = dL/v", elements=40),
    Hypothesis("band-L100-B0.01", "5", "eq. 30 with L = 100 m, B = 0.01 m (n_max = 100 "
               "cycle/m)", band=(100.0, 0.01)),
    Hypothesis("over-6.1mm", "6", "IM over the paper's 6.1 mm (same runs as correct)",
               reference="6.1mm"),
    Hypothesis("paper-compatible", "ref", "the study's paper-compatible variant",
               base="paper"),
    Hypothesis("paper+printed", "ref+1", "paper-compatible with eqs. 1-4 as printed",
               base="paper", equations="printed"),
    Hypothesis("paper+unloaded", "ref+3", "paper-compatible, unloaded start at the entrance",
               base="paper", start="unloaded", approach=0.0),
    Hypothesis("paper+all-movers", "ref+2+3", "paper-compatible, unloaded start, eq. 28 "
               "literally (rows shifted, no bridge-row roughness)", base="paper",
               start="unloaded", approach=0.0, roughness_rows="shifted",
               bridge_roughness=False),
)


def hypothesis_scenario(base: Scenario, v: Hypothesis, speed_kmh: float) -> Scenario:
    """The scenario a hypothesis runs at one speed (the paper's speed-series class)."""
    s = base
    if v.base == "paper":
        s = variant_scenario(base, "paper", StudySettings())
    road = replace(s.road, road_class=paper.SPEED_SERIES_CLASS)
    if v.approach is not None:
        road = replace(road, approach=v.approach)
    if v.band is not None:
        length, b = v.band
        road = replace(road, wavenumber_min=1.0 / length, wavenumber_max=1.0 / b,
                       sample_spacing=min(road.sample_spacing, 0.4 * b))
    speed = speed_kmh * KMH
    # the hypotheses' own solver has the paper's linear tyres
    run = replace(s.run, speed=speed, vbi=True, method="monolithic", contact="linear")
    bridge = s.bridge
    if v.elements is not None:
        bridge = replace(bridge, elements=v.elements,
                         modes=min(bridge.modes, 2 * v.elements))
        run = replace(run, time_step=bridge.span / v.elements / speed * (1 - 1e-12))
    return replace(s, bridge=bridge, road=road, run=run)


def vehicle_matrices(v: Hypothesis, car: HalfCar):
    if v.equations == "correct":
        return half_car_matrices(car)
    if v.equations == "printed":
        return printed_half_car_matrices(car)
    if v.equations == "printed-eq1":
        return printed_half_car_matrices(car, eq1=True, eq4=False)
    if v.equations == "printed-eq4":
        return printed_half_car_matrices(car, eq1=False, eq4=True)
    raise ValueError(f"equations {v.equations!r}: unknown")
