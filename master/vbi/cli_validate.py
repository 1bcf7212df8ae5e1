"""``vbi-cosim validate``: monolithic vs co-simulation error table, orders, plot.

Writes DIR/validation.json, DIR/validation.csv and DIR/convergence.png and
prints the table. Entry point of the group ``vbi_cosim.commands``.
"""
from __future__ import annotations


def register(sub) -> None:
    from vbi_cosim.cli.options import add_scenario_options
    p = sub.add_parser("validate", help="co-simulation vs monolithic: errors and orders",
                       description="Run the monolithic solver and the co-simulation "
                                   "(Jacobi, Gauss-Seidel in both orders; constant, linear, "
                                   "quadratic extrapolation) at halving steps; print and "
                                   "write the error table with observed orders and a "
                                   "log-log plot.")
    add_scenario_options(p)
    p.add_argument("--steps", default="0.01,0.005,0.0025", metavar="H1,H2,...",
                   help="communication steps, each half the previous (default: 0.01,0.005,0.0025)")
    p.add_argument("--slaves", default="in-process", choices=("in-process", "fmu"),
                   help="run the subsystems in this process or as the built FMUs "
                        "(default: in-process)")
    p.add_argument("--workers", type=int, default=2, help="parallel processes (default 2)")
    p.add_argument("--out", default="out/validate", metavar="DIR",
                   help="output folder of the table and the figure (default: out/validate)")
    p.set_defaults(func=run)


def run(args) -> int:
    import csv
    import json
    import time
    from pathlib import Path

    from vbi_cosim.cli.options import scenario_from_args
    from vbi_cosim.master.vbi.validation import convergence_study, format_table, plot

    try:
        steps = [float(x) for x in args.steps.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"--steps {args.steps!r}: expected numbers separated by commas") from None
    if len(steps) < 2 or min(steps) <= 0:
        raise ValueError("--steps: give at least two positive steps")
    if args.workers < 1:
        raise ValueError("--workers must be >= 1")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {args.out!r}: exists and is not a folder")
    scenario = scenario_from_args(args)
    begin = time.perf_counter()
    study = convergence_study(scenario, steps, slaves=args.slaves, workers=args.workers)
    study["wall_time_s"] = time.perf_counter() - begin
    out.mkdir(parents=True, exist_ok=True)
    (out / "validation.json").write_text(json.dumps(study, indent=1))
    with (out / "validation.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(study["rows"][0]))
        writer.writeheader()
        writer.writerows(study["rows"])
    plot(study, out / "convergence.png")
    print(format_table(study))
    print(f"({study['wall_time_s']:.1f} s; wrote {out}/validation.json, validation.csv, "
          "convergence.png)")
    return 0
