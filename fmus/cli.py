"""``vbi-cosim build-fmus`` and ``vbi-cosim export-ssp`` (entry points of the group
``vbi_cosim.commands``). Imports are deferred so ``vbi-cosim --help`` stays fast."""
from __future__ import annotations

import sys


def register_build(sub) -> None:
    p = sub.add_parser("build-fmus", help="build the default VBI FMUs (a lone half-car)",
                       description="Build the HalfCarVehicle, ModalBridge and RoadProfile "
                                   "FMUs of a lone half-car (pythonfmu, the physics core "
                                   "packed inside); skipped when the sources are "
                                   "unchanged. The fourth, PlanarVehicle, and a "
                                   "ModalBridge of any other bridge are built for their "
                                   "scenario by export-ssp and simulate --method cosim.")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: a per-user cache folder, printed)")
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")
    from .native.cli import add_options
    add_options(p, config=True)
    p.set_defaults(func=run_build)


def _failed(command: str, exc: Exception) -> int:
    """One line for a build that failed (not bad input: exit status 1)."""
    print(f"vbi-cosim {command}: error: {exc}", file=sys.stderr)
    return 1


def run_build(args) -> int:
    if args.native:
        from .native.cli import run_build as run_native_build
        return run_native_build(args)
    if args.config or args.fmi_version != "2":
        raise ValueError("build-fmus: --config and --fmi-version are options of --native")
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
    p = sub.add_parser("export-ssp", help="write an SSP 1.0 archive of the VBI system",
                       description="Write an SSP 1.0 archive: the scenario's FMUs (a "
                                   "vehicle FMU per vehicle, the bridge, a road per lane; "
                                   "a lone half-car: HalfCarVehicle, ModalBridge, "
                                   "RoadProfile), their connections, the scenario's "
                                   "parameter values and a default experiment (crossing "
                                   "time, fixed step).")
    p.add_argument("--config", metavar="FILE.toml",
                   help="scenario file; its sections override the preset's")
    p.add_argument("--preset", default="teesta", help="preset scenario (default: teesta)")
    p.add_argument("--out", metavar="FILE.ssp", default="system.ssp",
                   help="archive to write (default: system.ssp)")
    p.add_argument("--fmu-dir", metavar="DIR",
                   help="FMU build folder (default: the per-user cache)")
    p.add_argument("--no-road", action="store_true",
                   help="leave the RoadProfile FMU out (the road inputs stay at 0)")
    p.add_argument("--no-system-outputs", action="store_true",
                   help="declare no system output connectors (midspan deflection, "
                        "contact forces), for hosts that cannot read connections to "
                        "the system, such as libcosim 0.0.6 and ecos 0.7.2")
    p.add_argument("--native-host", action="store_true",
                   help="pack FMUs linked to this Python's libpython, for hosts without "
                        "a Python of their own, such as the ecos command line (needs "
                        "patchelf and a shared-library build of CPython; safe on this "
                        "machine and in Python hosts of the same Python only)")
    from .native.cli import add_options
    add_options(p, config=False)
    p.set_defaults(func=run_ssp)


def run_ssp(args) -> int:
    from vbi_cosim.config import resolve_scenario

    from .ssp_export import write_ssp
    if not str(args.out).endswith(".ssp"):
        raise ValueError(f"--out {args.out!r}: the archive name must end in .ssp")
    scenario = resolve_scenario(args.config, args.preset)
    if args.native:
        from .native.cli import run_ssp as run_native_ssp
        return run_native_ssp(args, scenario)
    try:
        path = write_ssp(args.out, scenario, with_road=not args.no_road,
                         fmu_dir=args.fmu_dir, system_outputs=not args.no_system_outputs,
                         native_host=args.native_host)
    except RuntimeError as exc:                  # a failed build, no patchelf, ...
        return _failed("export-ssp", exc)
    print(f"wrote {path}")
    return 0
