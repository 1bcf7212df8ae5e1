"""``vbi-cosim build-fmus --native`` and ``vbi-cosim export-ssp --native``: the
scenario's native FMUs (FMI 2.0 or 3.0), or an SSP archive of them."""
from __future__ import annotations

import sys


def add_options(parser, *, config: bool) -> None:
    """The options the native builds add to a subcommand's parser."""
    parser.add_argument("--native", action="store_true",
                        help="native FMUs (compiled C kernel plus data, no Python in the "
                             "host process) instead of pythonfmu ones")
    parser.add_argument("--fmi-version", choices=("2", "3"), default="2",
                        help="FMI version of the native FMUs (default: 2)")
    if config:
        parser.add_argument("--config", metavar="FILE.toml",
                            help="scenario file of the native FMUs; its sections override "
                                 "the preset's")
        parser.add_argument("--preset", default="teesta",
                            help="preset scenario of the native FMUs (default: teesta)")


def _failed(command: str, exc: Exception) -> int:
    print(f"vbi-cosim {command}: error: {exc}", file=sys.stderr)
    return 1


def run_build(args) -> int:
    """build-fmus --native: the scenario's native FMUs into --out."""
    from vbi_cosim.config import resolve_scenario

    from .system import build_fmus
    if not args.out:
        raise ValueError("build-fmus --native: --out DIR is required")
    scenario = resolve_scenario(args.config, args.preset)
    try:
        paths = build_fmus(scenario, args.out, args.fmi_version)
    except RuntimeError as exc:               # no compiler, a failed kernel build
        return _failed("build-fmus", exc)
    for name, path in paths.items():
        print(f"{name}: {path}")
    print(f"built (native, FMI {args.fmi_version}.0)")
    return 0


def run_ssp(args, scenario) -> int:
    """export-ssp --native: the SSP archive of the scenario's native FMUs."""
    from .ssp import write_native_ssp
    if args.native_host or args.fmu_dir:
        raise ValueError("export-ssp --native: --native-host and --fmu-dir are for "
                         "pythonfmu FMUs; native FMUs need neither")
    try:
        path = write_native_ssp(args.out, scenario, fmi_version=args.fmi_version,
                                with_road=not args.no_road,
                                system_outputs=not args.no_system_outputs)
    except RuntimeError as exc:
        return _failed("export-ssp", exc)
    print(f"wrote {path}")
    return 0
