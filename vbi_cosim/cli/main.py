"""Entry point of ``vbi-cosim``.

Subcommands register themselves: the core's own (``simulate``, ``config``, ...)
and those of other packages through the entry-point group ``vbi_cosim.commands``
(each ``register(subparsers)``, adding a parser with ``set_defaults(func=run)``,
``run(args) -> int``). Imports are deferred so ``--help`` is fast. Bad input
(ValueError, OSError such as a missing file, MemoryError) prints one line and exits with status 2.
"""
from __future__ import annotations

import argparse
import os
import sys
from importlib import import_module
from importlib.metadata import entry_points

CORE_COMMANDS = ("vbi_cosim.cli.simulate", "vbi_cosim.cli.config_cmd",
                 "vbi_cosim.cli.modes_cmd")
OPTIONAL_COMMANDS = ("vbi_cosim.cli.study_cmd", "vbi_cosim.cli.bench_cmd")


class _Parser(argparse.ArgumentParser):
    def error(self, message):                 # argparse's own exit status is 2 as well
        # self.prog is "vbi-cosim simulate" for a subcommand's own options
        self.exit(2, f"{self.prog}: error: {message}\n")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("vbi-cosim")
    except PackageNotFoundError:                       # run from a source tree
        from vbi_cosim import __version__
        return __version__


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="vbi-cosim",
                     description="Vehicle-bridge interaction: impact factors of road "
                                 "bridges, monolithic and by FMI co-simulation.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in CORE_COMMANDS + OPTIONAL_COMMANDS:
        try:
            module = import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(sub)
    for ep in entry_points(group="vbi_cosim.commands"):
        ep.load()(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:                   # e.g. `vbi-cosim config | head -1`
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except (ValueError, OSError, MemoryError) as exc:
        text = str(exc).strip()
        if isinstance(exc, MemoryError):
            text = f"out of memory{': ' + text if text else ''}; reduce the problem size"
        message = text.splitlines()[0] if text else type(exc).__name__
        if isinstance(exc, ValueError):
            from vbi_cosim.config import user_message
            message = user_message(message)
        print(f"vbi-cosim {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vbi-cosim {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
