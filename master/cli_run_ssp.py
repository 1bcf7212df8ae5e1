"""``vbi-cosim run-ssp FILE.ssp``: co-simulate any SSP 1.0 system of CS FMUs.

Writes DIR/timeseries.csv (every output, units in the header) and
DIR/summary.json (coupling, step, iteration statistics, success, message).
Bad input, including an FMU that refuses its parameters before the time loop
and an output folder that cannot be created or written (checked first),
prints one line naming it and exits with status 2; a run that fails in the time loop
writes what it has and exits with 1. Entry point of the group
``vbi_cosim.commands``; imports deferred.
"""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("run-ssp", help="co-simulate an SSP 1.0 file of FMI 2.0/3.0 CS FMUs",
                       description="Co-simulate an SSP 1.0 archive (or .ssd) with the "
                                   "vbi-cosim master; writes DIR/timeseries.csv and "
                                   "DIR/summary.json.")
    p.add_argument("file", metavar="FILE.ssp", help="the SSP 1.0 file to run")
    p.add_argument("--stop-time", type=float, metavar="T",
                   help="stop time [s] (default: the SSP's DefaultExperiment)")
    p.add_argument("--step", type=float, metavar="H",
                   help="communication step [s] (default: the SSP's fixed step, if any)")
    p.add_argument("--start-time", type=float, metavar="T0", help="start time [s]")
    p.add_argument("--coupling", default="jacobi",
                   choices=("jacobi", "gauss-seidel", "iterative"),
                   help="coupling algorithm: all FMUs on the previous step's inputs "
                        "(jacobi), in dependency order (gauss-seidel), or iterated with "
                        "rollback to --tolerance (iterative) (default: jacobi)")
    p.add_argument("--extrapolation", default="constant",
                   choices=("constant", "linear", "quadratic"),
                   help="extrapolation of the inputs over a step (default: constant)")
    p.add_argument("--tolerance", type=float, metavar="TOL",
                   help="relative tolerance of the iterative coupling (default 1e-10)")
    p.add_argument("--max-iterations", type=int, metavar="N",
                   help="iterations per step of the iterative coupling (default 50)")
    p.add_argument("--assume-no-feedthrough", action="store_true",
                   help="outputs without ModelStructure dependencies depend on no input "
                        "(default: on every input, as FMI 2.0 says)")
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out)")
    p.add_argument("--progress", action="store_true", help="show a progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    import contextlib
    import json
    from pathlib import Path

    iterative = {k: v for k, v in (("tolerance", args.tolerance),
                                   ("max_iterations", args.max_iterations)) if v is not None}
    if iterative and args.coupling != "iterative":
        raise ValueError(f"--{next(iter(iterative)).replace('_', '-')} is an option of "
                         f"--coupling iterative, not {args.coupling}")
    out = Path(args.out)
    created = writable_folder("--out", out)
    try:
        result, execution = _run(args, out, iterative)
    except BaseException:
        if created:
            with contextlib.suppress(OSError):   # still empty: leave nothing behind
                out.rmdir()
        raise
    summary = {"file": str(args.file), "success": result.success, "message": result.message,
               **{k: v for k, v in result.info.items()}}
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    it = result.info["iterations"]
    print(f"{result.info['coupling']} co-simulation of {args.file}: "
          f"{result.info['steps_taken']} steps of {result.info['step']:g} s, "
          f"iterations mean {it['mean']:.2f} max {it['max']}, "
          f"{result.info['wall_time_s']:.2f} s; wrote {out}/timeseries.csv, summary.json")
    if not result.success:
        print(f"run incomplete: {result.message}")
        return 1
    return 0


def writable_folder(flag: str, path) -> bool:
    """Create the folder ``path`` if missing and check that a file can be written
    in it, before any work; ValueError naming ``flag`` and the path otherwise.
    Returns whether it was created here."""
    import os
    import tempfile
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{flag} {str(path)!r}: exists and is not a folder")
    created = not os.path.exists(path)
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ValueError(f"{flag} {str(path)!r}: cannot create or write this folder "
                         f"({exc.strerror or exc})") from None
    return created


def _run(args, out, iterative: dict):
    """Load the SSP, run it, write the time series into ``out``: (Result, Execution)."""
    import tempfile
    from pathlib import Path

    from vbi_cosim.master.errors import CosimError
    from vbi_cosim.master.execution import Execution
    from vbi_cosim.master.observers import ProgressBar
    from vbi_cosim.master.ssp import load_ssp

    with tempfile.TemporaryDirectory(prefix="run-ssp-") as tmp:
        system = load_ssp(args.file, Path(tmp) / "ssp")
        options = dict(coupling=args.coupling, extrapolation=args.extrapolation,
                       observers=[ProgressBar()] if args.progress else [])
        options.update(iterative)
        if args.coupling == "gauss-seidel":
            options.update(assume_no_feedthrough=args.assume_no_feedthrough)
        execution = Execution(system, step=args.step, stop_time=args.stop_time,
                              start_time=args.start_time, unzip_root=Path(tmp) / "fmus",
                              **options)
        try:
            result = execution.run()
        except CosimError as exc:   # an FMU refused its setup: bad input, one line
            raise ValueError(str(exc).splitlines()[0]) from None
        execution.recorder.to_csv(out / "timeseries.csv")
    return result, execution
