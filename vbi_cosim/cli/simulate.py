"""``vbi-cosim simulate``: one crossing, time series and summary."""
from __future__ import annotations

from .options import add_run_overrides, add_scenario_options

COSIM_OPTIONS = ("coupling", "step", "extrapolation", "tolerance", "roughness_from",
                 "fmu_dir", "fmus")


def register(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one crossing",
                       description="Simulate one crossing and write DIR/timeseries.csv "
                                   "(SI units in the column names) and DIR/summary.json. "
                                   "Speeds in km/h, deflections printed in mm.")
    add_scenario_options(p)
    add_run_overrides(p)
    p.add_argument("--method", choices=("monolithic", "cosim"), help="solver")
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out)")
    g = p.add_argument_group("co-simulation (--method cosim)")
    g.add_argument("--coupling", choices=("jacobi", "gauss-seidel", "iterative"),
                   help="coupling algorithm: the FMUs on the previous step's inputs "
                        "(jacobi), in dependency order (gauss-seidel), or iterated with "
                        "rollback to --tolerance (iterative)")
    g.add_argument("--step", type=float, metavar="H", help="communication step [s]")
    g.add_argument("--extrapolation", choices=("constant", "linear", "quadratic"),
                   help="extrapolation of the exchanged inputs over a step")
    g.add_argument("--tolerance", type=float, metavar="TOL",
                   help="convergence tolerance of the iterative coupling")
    g.add_argument("--roughness-from", choices=("master", "fmu"),
                   help="evaluate the road profile in the master or in the RoadProfile FMU")
    g.add_argument("--fmu-dir", metavar="DIR",
                   help="where the FMUs are built and cached (default: the user cache, "
                        "$VBI_COSIM_FMU_CACHE, else $XDG_CACHE_HOME/vbi-cosim/fmus, else "
                        "~/.cache/vbi-cosim/fmus; one folder per build)")
    g.add_argument("--native", action="store_const", const="native", dest="fmus",
                   help="run the native FMUs (compiled C, FMI 2.0, same variables) instead "
                        "of the pythonfmu ones")
    p.set_defaults(func=run)


def run(args) -> int:
    from .options import output_folder

    scenario = scenario_from_args_checked(args)
    if scenario.road.profile is not None:
        import sys

        from vbi_cosim.config import profile_warning
        warning = profile_warning(scenario.road.profile)
        if warning:
            print(f"vbi-cosim simulate: warning: {warning}", file=sys.stderr)
    options = {k: getattr(args, k) for k in COSIM_OPTIONS if getattr(args, k) is not None}
    if options and scenario.run.method != "cosim":
        flag = next(iter(options)).replace("_", "-")
        raise ValueError(f"--{'native' if flag == 'fmus' else flag}: only with --method cosim")
    with output_folder("--out", args.out):
        return _simulate(args, scenario, options)


def _simulate(args, scenario, options) -> int:
    from vbi_cosim import io
    from vbi_cosim.core.crossing import crossing
    from vbi_cosim.metrics import summary
    from vbi_cosim.core.monolithic import static_crossing
    from vbi_cosim.solvers import solve

    c = crossing(scenario)
    result = solve(scenario, **options)
    static = static_crossing(c)
    info = summary(result, static, crossing=c)
    for key in ("coupling", "step", "iterations"):
        if key in result.info:
            info[key] = result.info[key]
    info.update(contact_facts(result))
    info["vehicle"] = traffic_label(scenario)
    if len(scenario.vehicles) > 1:
        info["vehicles"] = result.info.get("vehicles")
    if scenario.road.profile is not None:
        info["road_profile"] = scenario.road.profile
    check_finite(result)
    io.write_outputs(args.out, result, info)
    print(format_summary(info))
    if not result.success:
        print(f"run incomplete: {result.message}")
        return 1
    return 0


def traffic_label(scenario) -> str:
    """The vehicle's preset name (or model); for several vehicles their count and,
    per vehicle, name, direction, lane and speed [km/h]."""
    from vbi_cosim.core.presets import vehicle_label
    from vbi_cosim.metrics import speed_kmh
    vehicles = scenario.vehicles
    if len(vehicles) == 1:
        return vehicle_label(scenario.vehicle)
    parts = [f"{vehicle_label(tv.vehicle)} {'+x' if tv.direction > 0 else '-x'} lane "
             f"{tv.lane} {speed_kmh(tv.speed):g} km/h" for tv in vehicles]
    return f"{len(vehicles)} vehicles ({'; '.join(parts)})"


def check_finite(result) -> None:
    """Raise ValueError naming the first array and time that is not finite, so a
    diverged or overflowed run writes no file at all."""
    import numpy as np
    for name, value in result.arrays.items():
        bad = ~np.isfinite(np.asarray(value, dtype=float))
        if bad.any():
            row = int(np.argwhere(bad)[0, 0])
            raise ValueError(f"the run produced a non-finite {name} at t = "
                             f"{float(result.t[row]):.6g} s; nothing written (check "
                             "Run.time_step and the magnitudes of the parameters)")


def scenario_from_args_checked(args):
    from .options import scenario_from_args
    return scenario_from_args(args)


def contact_facts(result) -> dict:
    """What the wheels did, by tyre contact: ``contact`` (``unilateral``,
    ``linear``, None for moving loads); unilateral: ``lift_offs`` (flights) and
    ``lift_off_wheels`` (front to rear, from ``metrics.wheel_flights``: the located
    events or, for a result without them such as the co-simulation's, the contact
    samples); linear: ``negative_force_episodes`` (the times a contact force turned
    negative: the tyre pulled the deck up, no wheel left the road) and
    ``negative_force_wheels``."""
    import numpy as np

    from vbi_cosim.metrics import wheel_flights
    info = result.info
    # a coupled run whose solver does not say has the linear tyre
    contact = info.get("contact") or ("linear" if info.get("vbi", True) else None)
    names = list(info.get("wheel_names", []))
    if contact == "unilateral":
        flights = wheel_flights(result) or {}
        lifted = [w for w in names if flights.get(w, {}).get("lift_off_s")]
        count = sum(len(flights[w]["lift_off_s"]) for w in lifted)
        return {"contact": contact, "lift_offs": int(info.get("lift_offs", count)),
                "lift_off_wheels": lifted}
    if contact is None:
        return {"contact": None}
    counts = {}
    for w in names:
        pulling = np.asarray(result[f"{w}_force"]) < 0.0
        counts[w] = int(np.count_nonzero(pulling[1:] & ~pulling[:-1]) + pulling[0])
    return {"contact": contact, "negative_force_episodes": sum(counts.values()),
            "negative_force_wheels": [w for w in names if counts[w]]}


def format_summary(info: dict) -> str:
    """A short human table: km/h, mm, kN, %; one line per axle (``info["axles"]``,
    front to rear) and what the wheels did (lift-offs with unilateral tyres, a
    warning when a linear tyre pulled the deck up)."""
    road = (f"measured profile {info['road_profile']}" if info.get("road_profile")
            else f"{info['road_class']} (seed {info['seed']})")
    contact = info.get("contact")
    vehicle = f"{info['vehicle']} " if info.get("vehicle") else ""
    where = f"{vehicle.rstrip()}, " if info.get("vehicles") \
        else f"{vehicle}at {info['speed_kmh']:.1f} km/h, "
    lines = [f"{info['method']} crossing of {where}road "
             f"{road}, dt = {info['time_step']:g} s, "
             f"{'with' if info['vbi'] else 'without'} VBI"
             + (f", {contact} tyre contact" if contact else ""),
             "f [Hz]: " + ", ".join(f"{f:.3f}" for f in info["frequencies_hz"][:4])
             + (" ..." if len(info["frequencies_hz"]) > 4 else ""),
             f"{modal_sum_heading(info):<22}{'static':>10}{'dynamic':>10}{'IM':>9}"]
    axles = info.get("axles") or [{"name": w} for w in info["static_axle_loads_n"]]
    rows = [("midspan", "midspan deflection")]
    rows += [(a["name"], f"under {a['name']} wheel") for a in axles]
    for key, label in rows:
        if f"{key}_max_m" in info["static"]:
            lines.append(f"{label:<22}{1e3 * info['static'][f'{key}_max_m']:>8.3f}mm"
                         f"{1e3 * info['dynamic'][f'{key}_max_m']:>8.3f}mm"
                         f"{100 * info['impact_factor'][key]:>8.1f}%")
    if info.get("points") and info.get("effects_method", "").startswith("mode-acceleration"):
        lines.append("  (plain modal sums; the load effects below add the static "
                     "correction: at the same spot they are the more exact values)")
    lines.append(f"{'axle (m behind front)':<22}{'static':>10}{'max':>10}{'incr.':>9}")
    for a in axles:
        w = a["name"]
        load = a.get("static_load_n", info["static_axle_loads_n"][w])
        fmax = a.get("max_contact_force_n", info["dynamic"][f"{w}_force_max_n"])
        offset = f" ({a['offset_m']:.2f})" if a.get("offset_m") is not None else ""
        lines.append(f"{(w + offset + ' force'):<22}{load / 1e3:>8.2f}kN{fmax / 1e3:>8.2f}kN"
                     f"{100 * info['contact_force_increase'][w]:>8.1f}%"
                     + ("  lift-off" if a.get("lift_off") else ""))
    lines += _lift_off_lines(info)
    points = format_points(info)
    return "\n".join(lines + ([points] if points else []))


def modal_sum_heading(info: dict) -> str:
    """The heading of the deflection rows: they are the plain sum of the run's
    modes (``midspan_displacement`` and the deck under each wheel), not the
    corrected load effects of the points table."""
    n = len(info.get("frequencies_hz", []))
    return f"modal sum ({n} modes)" if n else "response"


def _lift_off_lines(info: dict) -> list:
    wheels = ", ".join(info.get("lift_off_wheels", []))
    if info.get("contact") == "unilateral":
        n = info.get("lift_offs", 0)
        if not n:
            return ["no wheel lifted off"]
        flights = info.get("wheel_flights") or {}
        air = sum(f["airborne_s"] for f in flights.values())
        how = next((f["times_from"] for f in flights.values()), "")
        airborne = f", {air:.4g} s airborne in all from the {how}" if flights else ""
        return [f"{n} lift-off{'s' if n != 1 else ''} (wheels {wheels}{airborne}): the "
                "wheels flew and touched down again; the IM includes the flight "
                "(unilateral contact)"]
    if info["wheel_lift_off"]:
        times = {k: v for k, v in info["wheel_lift_off_time_s"].items() if v is not None}
        return ["WARNING: wheel lift-off (negative contact force) at "
                + ", ".join(f"{k} t = {v:.3f} s" for k, v in times.items())
                + ": the linear tyre pulled the deck up, which a real tyre cannot; "
                "--contact unilateral lets the wheel fly"]
    return []


POINT_UNITS = {"deflection": ("mm", 1e3), "moment": ("kN m", 1e-3), "reaction": ("kN", 1e-3)}
"""Printed unit and scale from SI of each load effect."""


def format_points(info: dict) -> str:
    """The load effects at the output points of ``info["points"]`` (summary.json):
    per point and effect the static and dynamic extremes (mm, kN m, kN; deflections
    and moments signed as in SI: up and sagging positive) and the IM of the sign
    that governs (%); "" when the summary has no points, their reason if given."""
    points = info.get("points")
    if not points:
        reason = info.get("effects_method")
        return f"load effects: {reason}" if reason else ""
    corrected = info.get("effects_method", "").startswith("mode-acceleration")
    lines = [f"load effects{', corrected' if corrected else ''} "
             f"({info.get('effects_method', '')})",
             f"{'point':<12}{'x [m]':>8}  {'effect':<11}{'unit':>5}{'static min':>12}"
             f"{'static max':>12}{'dyn min':>12}{'dyn max':>12}{'IM':>9}"]
    for name, entry in points.items():
        for effect, (unit, scale) in POINT_UNITS.items():
            e = entry.get(effect)
            if e is None:
                continue
            lines.append(f"{name:<12}{entry['x_m']:>8.2f}  {effect:<11}{unit:>5}"
                         f"{scale * e['static_min']:>12.3f}{scale * e['static_max']:>12.3f}"
                         f"{scale * e['min']:>12.3f}{scale * e['max']:>12.3f}"
                         f"{100 * e['impact_factor']:>8.1f}%")
    return "\n".join(lines)
