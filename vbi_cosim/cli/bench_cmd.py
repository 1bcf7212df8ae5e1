"""``vbi-cosim bench``: how fast the solvers are on this machine."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("bench", help="measure the solvers' speed",
                       description="Measure and print, as medians of repeated runs: the "
                                   "single monolithic crossing (us/step, reference loop vs "
                                   "optimised), Monte Carlo crossings/s (one at a time vs "
                                   "batched), co-simulation us per macro step (FMU and "
                                   "in-process slaves) and the whole default study (a `vbi-cosim "
                                   "study` subprocess, with and without the co-simulation "
                                   "check).")
    p.add_argument("--quick", action="store_true",
                   help="fewer repetitions and realisations, one run of a reduced study "
                        "(2 realisations, no co-simulation)")
    p.add_argument("--only", metavar="N[,N]",
                   help="only these sections: 1 single, 2 Monte Carlo, 3 co-simulation, "
                        "4 study, 5 kernels against their yardsticks (e.g. --only 1,2)")
    p.set_defaults(func=run)


def run(args) -> int:
    from vbi_cosim.bench import SECTIONS, report

    sections = tuple(SECTIONS)
    allowed = ", ".join(str(k) for k in SECTIONS)
    if args.only:
        try:
            sections = tuple(int(x) for x in args.only.split(","))
        except ValueError:
            raise ValueError(f"--only {args.only!r}: expected section numbers ({allowed}), "
                             "e.g. 1,2") from None
        bad = [s for s in sections if s not in SECTIONS]
        if bad:
            raise ValueError(f"--only: section {bad[0]} unknown; allowed: {allowed}")
    report(quick=args.quick, sections=sections)
    return 0
