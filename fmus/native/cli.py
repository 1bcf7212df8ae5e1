"""``vbi-cosim build-fmus --native`` and ``vbi-cosim export-ssp --native``: the
scenario's native FMUs (FMI 2.0 or 3.0), or an SSP archive of them."""
from __future__ import annotations

import sys


def add_options(parser, *, scenario: bool) -> None:
    """The options the native builds add to a subcommand's parser; ``scenario``:
    also ``--config``/``--preset``/``--vehicle`` (``cli.options.add_scenario_options``)."""
    parser.add_argument("--native", action="store_true",
                        help="native FMUs (compiled C kernel plus data, no Python in the "
                             "host process) instead of pythonfmu ones")
    parser.add_argument("--fmi-version", choices=("2", "3"), default="2",
                        help="FMI version of the native FMUs (default: 2)")
    if scenario:
        from vbi_cosim.cli.options import add_scenario_options
        add_scenario_options(parser, config_help="scenario of the native FMUs (with "
                                                 "--native); its sections override the "
                                                 "preset's")


def _failed(command: str, exc: Exception) -> int:
    print(f"vbi-cosim {command}: error: {exc}", file=sys.stderr)
    return 1


def run_build(args) -> int:
    """build-fmus --native: the FMUs of the scenario's system (``system_plan.plan``)
    into --out."""
    from vbi_cosim.cli.options import scenario_from_args

    from .system import build_fmus
    if not args.out:
        raise ValueError("build-fmus --native: --out DIR is required")
    scenario = scenario_from_args(args)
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
                                system_outputs=args.system_outputs)
    except RuntimeError as exc:
        return _failed("export-ssp", exc)
    print(f"wrote {path}")
    return 0
