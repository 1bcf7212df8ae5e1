"""Midspan impact factor of the Teesta bridge under each truck preset, with and
without wheel lift-off.

For each vehicle preset (h20-44, hs20-44, hl93-truck, eu-5-axle), road class
(A-B, C-D) and speed (40, 60, 80, 100 km/h): the mean midspan IM over the same N
roughness realisations (the study's seed rule, realisation i has the road seed
``SeedSequence([seed, i])``), once with unilateral tyres (a wheel may lift off
and fly: ``Run.contact = "unilateral"``, the default) and once with the linear
tyre of the paper (``"linear"``: the tyre may pull the deck up), and the number of
realisations in which a wheel lifted off. Everything else is the ``teesta``
preset (50 m span, 10 modes, 40 elements, dt = 1 ms, 50 m approach, roughness band
0.01-3 cycle/m, static reference with the full axle loads). The realisations run
through the study's own runner (``vbi_cosim.study.runner.run_case``).

Run from a checkout:  python docs/examples/truck_im_table.py [--realisations N]
Prints a Markdown table (IM in percent).
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

from vbi_cosim.core.params import KMH
from vbi_cosim.core.presets import VEHICLE_PRESETS, teesta, vehicle_preset
from vbi_cosim.study.runner import run_case
from vbi_cosim.study.scenarios import Case, realisation_seeds

CLASSES = ("A-B", "C-D")
SPEEDS_KMH = (40.0, 60.0, 80.0, 100.0)


def cell(vehicle: str, road_class: str, speed_kmh: float, contact: str, seeds,
         share: dict) -> dict:
    """The study's records of one (vehicle, class, speed, contact)."""
    base = teesta()
    s = replace(base, vehicle=vehicle_preset(vehicle),
                road=replace(base.road, road_class=road_class),
                run=replace(base.run, speed=speed_kmh * KMH, contact=contact))
    case = Case("default", "rough", road_class, speed_kmh, s, tuple(seeds))
    return run_case(case, points=10, share=share)


def mean(values) -> float:
    values = list(values)
    return sum(values) / len(values)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--realisations", type=int, default=20, metavar="N")
    p.add_argument("--seed", type=int, default=2021, help="base seed (the study's)")
    p.add_argument("--vehicles", default=",".join(VEHICLE_PRESETS),
                   help="comma-separated vehicle presets")
    p.add_argument("--classes", default=",".join(CLASSES),
                   help="comma-separated road classes (default A-B,C-D)")
    args = p.parse_args(argv)
    classes = args.classes.split(",")
    seeds = realisation_seeds(args.seed, args.realisations)
    n = args.realisations
    print(f"Midspan IM [%], Teesta bridge (50 m), mean over the same {n} roughness "
          f"realisations per cell (base seed {args.seed}); lift-off: realisations in "
          "which a wheel left the deck\n")
    print("| vehicle | class | speed [km/h] | IM with lift-off (unilateral) [%] | "
          "IM linear tyre [%] | difference [pp] | lift-off [of N] |")
    print("|---|---|--:|--:|--:|--:|--:|")
    start = time.perf_counter()
    for vehicle in args.vehicles.split(","):
        rows = {}
        for speed in SPEEDS_KMH:
            share = {}                          # operators shared within one speed
            for road_class in classes:
                uni = cell(vehicle, road_class, speed, "unilateral", seeds, share)
                lin = cell(vehicle, road_class, speed, "linear", seeds, share)
                lifted = sum(bool(r["lift_off"]) for r in uni["records"])
                # the first lift-off is where the linear tyre first pulls
                assert lifted == sum(bool(r["lift_off"]) for r in lin["records"])
                rows[road_class, speed] = (
                    100 * mean(r["im"]["midspan"] for r in uni["records"]),
                    100 * mean(r["im"]["midspan"] for r in lin["records"]), lifted)
        for road_class in classes:
            for speed in SPEEDS_KMH:
                im_u, im_l, lifted = rows[road_class, speed]
                print(f"| {vehicle} | {road_class} | {speed:g} | {im_u:.1f} | {im_l:.1f} "
                      f"| {im_u - im_l:+.1f} | {lifted} of {n} |", flush=True)
    print(f"\n({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
