"""``vbi-cosim build-fmus`` and ``vbi-cosim export-ssp`` (entry points of the group
``vbi_cosim.commands``). Imports are deferred so ``vbi-cosim --help`` stays fast."""
from __future__ import annotations

import sys


def register_build(sub) -> None:
    p = sub.add_parser("build-fmus", help="build the default VBI FMUs (published names)",
                       description="Build the default FMUs HalfCarVehicle, ModalBridge "
                                   "(the simple span) and RoadProfile, with their published "
                                   "front/rear variable names, for other tools (pythonfmu, "
                                   "the physics core packed inside); skipped when the "
                                   "sources are unchanged. export-ssp and simulate --method "
                                   "cosim build the FMUs of their scenario (a PlanarVehicle "
                                   "per vehicle, a ModalBridge of its bridge, a RoadProfile "
                                   "per lane) themselves.")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: a per-user cache folder, printed)")
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")
    from .native.cli import add_options
    add_options(p, scenario=True)
    p.set_defaults(func=run_build)


def _failed(command: str, exc: Exception) -> int:
    """One line for a build that failed (not bad input: exit status 1)."""
    print(f"vbi-cosim {command}: error: {exc}", file=sys.stderr)
    return 1


def run_build(args) -> int:
    if args.native:
        from .native.cli import run_build as run_native_build
        return run_native_build(args)
    if args.config or args.vehicle or args.preset != "teesta" or args.fmi_version != "2":
        raise ValueError("build-fmus: --config, --preset, --vehicle and --fmi-version are "
                         "options of --native")
    from .build import build_folder, build_fmus, ensure_fmus, up_to_date
    fresh = args.force or up_to_date(args.out) is None
    try:
        paths = build_fmus(build_folder(args.out)) if args.force else ensure_fmus(args.out)
    except RuntimeError as exc:
        return _failed("build-fmus", exc)
    for name, path in paths.items():
        print(f"{name}: {path}")
    print("built" if fresh else "up to date (sources unchanged)")
    return 0


def register_ssp(sub) -> None:
    from vbi_cosim.cli.options import add_scenario_options
    p = sub.add_parser("export-ssp", help="write an SSP 1.0 archive of the VBI system",
                       description="Write an SSP 1.0 archive: the scenario's FMUs (a "
                                   "vehicle FMU per vehicle, the bridge, a road per lane), "
                                   "their connections, the scenario's parameter values and "
                                   "a default experiment (crossing time, fixed step). It "
                                   "runs unchanged in libcosim, ecos, fmpy.ssp and "
                                   "`vbi-cosim run-ssp`.")
    add_scenario_options(p)
    p.add_argument("--out", metavar="FILE.ssp", default="system.ssp",
                   help="archive to write (default: system.ssp)")
    p.add_argument("--fmu-dir", metavar="DIR",
                   help="FMU build folder (default: the per-user cache)")
    p.add_argument("--no-road", action="store_true",
                   help="leave the RoadProfile FMU out (the road inputs stay at 0)")
    p.add_argument("--system-outputs", action="store_true",
                   help="also declare system output connectors (midspan deflection, "
                        "every wheel's contact force), for the fmu-manipulation-toolbox's "
                        "container; libcosim and ecos refuse connections that end on "
                        "the system")
    p.add_argument("--native-host", action="store_true",
                   help="pack FMUs linked to this Python's libpython, for hosts without "
                        "a Python of their own, such as the ecos command line (needs "
                        "patchelf and a shared-library build of CPython; safe on this "
                        "machine and in Python hosts of the same Python only)")
    from .native.cli import add_options
    add_options(p, scenario=False)
    p.set_defaults(func=run_ssp)


def run_ssp(args) -> int:
    import os

    from vbi_cosim.cli.options import output_folder, scenario_from_args

    from .ssp_export import write_ssp
    if not str(args.out).endswith(".ssp"):
        raise ValueError(f"--out {args.out!r}: the archive name must end in .ssp")
    if os.path.isdir(args.out):
        raise ValueError(f"--out {args.out!r}: is a folder; give the archive's name")
    scenario = scenario_from_args(args)
    if args.native:
        from .native.cli import run_ssp as run_native_ssp
        return run_native_ssp(args, scenario)
    with output_folder("--out", os.path.dirname(os.path.abspath(args.out))):
        try:
            path = write_ssp(args.out, scenario, with_road=not args.no_road,
                             fmu_dir=args.fmu_dir, system_outputs=args.system_outputs,
                             native_host=args.native_host)
        except RuntimeError as exc:                  # a failed build, no patchelf, ...
            return _failed("export-ssp", exc)
        except OSError as exc:          # the folder was writable a moment ago
            raise ValueError(f"--out {args.out!r}: cannot write the archive "
                             f"({exc.strerror or exc})") from None
    print(f"wrote {path}")
    return 0
