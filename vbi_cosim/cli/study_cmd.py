"""``vbi-cosim study``: the impact-factor study, report in OUT/report.md."""
from __future__ import annotations

from .options import add_scenario_options, with_vehicle


def register(sub) -> None:
    p = sub.add_parser(
        "study", help="run the impact-factor study and write its report",
        description="Run the impact-factor study (by default speeds 40-100 km/h on "
                    "class A-B, classes A-B..D-E at 80 km/h, each over seeded roughness "
                    "realisations; smooth decks; moving constant forces; the static "
                    "reference; a co-simulation cross-check; convoys of 2-4 vehicles "
                    "and a meeting of two at midspan; for the paper's scenario "
                    "also the paper-compatible variant and the comparison with the "
                    "paper) and write OUT/report.md, OUT/tables/*.csv, "
                    "OUT/figures/*.png and OUT/study.toml. Before a long run it prints "
                    "an estimate of the crossings, run time and memory.")
    add_scenario_options(p, config_help="study file: scenario sections override the "
                                        "preset's, a [study] section the study settings "
                                        "(speeds, classes, realisations, ...)")
    p.add_argument("--realisations", type=int, metavar="N",
                   help="roughness realisations per rough scenario and, unless "
                        "--traffic-realisations or [study] traffic_realisations is given, "
                        "per traffic case (default 100)")
    p.add_argument("--seed", type=int, help="base seed of the realisations (default 2021)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on Dask: a scheduler address (tcp://host:8786) or 'local' "
                        "for a LocalCluster of --workers processes")
    p.add_argument("--out", default="study-out", metavar="DIR",
                   help="output folder (default: study-out)")
    p.add_argument("--resume", action="store_true",
                   help="skip the scenarios already finished in OUT/cache")
    p.add_argument("--no-cosim", action="store_true",
                   help="leave out the co-simulation cross-check")
    p.add_argument("--no-paper-variant", action="store_true",
                   help="leave out the paper-compatible variant")
    p.add_argument("--no-traffic", action="store_true",
                   help="leave out the traffic case (convoys of 2-4 vehicles, a meeting "
                        "of two at midspan)")
    p.add_argument("--traffic-realisations", type=int, metavar="N",
                   help="roughness realisations per traffic case (default: those of "
                        "--realisations)")
    p.add_argument("--paper-hypotheses", type=int, nargs="?", const=30, default=None,
                   metavar="N",
                   help="also test the hypotheses for the gap to the paper (printed "
                        "eqs. 1-4, eq. 28, start, dt = dL/v, eq. 30 band, ...) over N "
                        "realisations (default 30, ~15 s): OUT/hypotheses.md, "
                        "OUT/tables/hypotheses.csv and a section of the report; only "
                        "for the paper's scenario")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from dataclasses import replace

    from vbi_cosim.study import load_study_config, run_study

    scenario, settings = load_study_config(args.config, args.preset)
    scenario = with_vehicle(scenario, args.vehicle)
    changes = {}
    if args.realisations is not None:
        changes["realisations"] = args.realisations
    if args.seed is not None:
        changes["seed"] = args.seed
    if args.no_cosim:
        changes["cosim"] = False
    if args.no_paper_variant:
        changes["paper_variant"] = False
    if args.no_traffic:
        changes["traffic"] = False
    if args.traffic_realisations is not None:
        changes["traffic_realisations"] = args.traffic_realisations
    if changes:
        try:
            settings = replace(settings, **changes)
        except ValueError as exc:
            raise ValueError(str(exc).replace("[study] ", "--").replace("_", "-")) from None
    if args.paper_hypotheses is not None and args.paper_hypotheses < 2:
        raise ValueError(f"--paper-hypotheses = {args.paper_hypotheses}: must be >= 2")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers = {args.workers}: must be >= 1")
    from .options import output_folder
    with output_folder("--out", args.out):
        out = run_study(scenario, settings, args.out, resume=args.resume,
                        workers=args.workers, scheduler=args.scheduler,
                        progress=not args.quiet, hypotheses=args.paper_hypotheses)
    t = out["timing"]
    print(f"study: {t['cases']} scenarios in {t['wall_s']:.0f} s; report: {out['report']}")
    return 0
