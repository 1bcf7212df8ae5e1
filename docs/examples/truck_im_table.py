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
on the batched Monte Carlo (``vbi_cosim.simulate_maxima``), the IM against the
static crossing of the same scenario (``vbi_cosim.static_crossing``).

Run from a checkout:  python docs/examples/truck_im_table.py [--realisations N]
Prints a Markdown table (IM in percent).
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

import vbi_cosim
from vbi_cosim import KMH, VEHICLE_PRESETS

CLASSES = ("A-B", "C-D")
SPEEDS_KMH = (40.0, 60.0, 80.0, 100.0)


def cell(vehicle: str, road_class: str, speed_kmh: float, contact: str, seeds,
         share: dict) -> tuple:
    """(midspan IM per realisation, lift-off per realisation) of one (vehicle,
    class, speed, contact); ``share`` keeps the step operators of one speed."""
    base = vbi_cosim.teesta()
    s = replace(base, vehicle=vbi_cosim.vehicle_preset(vehicle),
                road=replace(base.road, road_class=road_class),
                run=replace(base.run, speed=speed_kmh * KMH, contact=contact))
    maxima = vbi_cosim.simulate_maxima(s, vbi_cosim.random_profiles(s.road, seeds),
                                       seeds=seeds, share=share)
    return maxima.impact_factors(vbi_cosim.static_crossing(s))["midspan"], maxima.lift_off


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
    seeds = vbi_cosim.realisation_seeds(args.seed, args.realisations)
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
                im_u, lift_u = cell(vehicle, road_class, speed, "unilateral", seeds, share)
                im_l, lift_l = cell(vehicle, road_class, speed, "linear", seeds, share)
                # the first lift-off is where the linear tyre first pulls
                assert np.array_equal(lift_u, lift_l)
                rows[road_class, speed] = (100 * np.mean(im_u), 100 * np.mean(im_l),
                                           int(np.sum(lift_u)))
        for road_class in classes:
            for speed in SPEEDS_KMH:
                im_u, im_l, lifted = rows[road_class, speed]
                print(f"| {vehicle} | {road_class} | {speed:g} | {im_u:.1f} | {im_l:.1f} "
                      f"| {im_u - im_l:+.1f} | {lifted} of {n} |", flush=True)
    print(f"\n({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
