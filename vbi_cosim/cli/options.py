"""Options shared by subcommands that take a scenario, and their application."""
from __future__ import annotations

import argparse
from contextlib import contextmanager
from dataclasses import replace

from vbi_cosim.core.params import CONTACTS


def add_scenario_options(p: argparse.ArgumentParser,
                         config_help: str = "scenario file; its sections override the "
                                            "preset's (default: none, the preset alone)"
                         ) -> None:
    """``--config``, ``--preset`` (its help lists the preset names) and
    ``--vehicle``; ``config_help``: what the command reads from the file."""
    from vbi_cosim.core.presets import PRESETS
    p.add_argument("--config", metavar="FILE.toml", help=config_help)
    p.add_argument("--preset", default="teesta", metavar="NAME",
                   help=f"preset scenario: {', '.join(PRESETS)} (default: teesta)")
    add_vehicle_option(p)


def add_vehicle_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vehicle", metavar="NAME",
                   help="vehicle preset, replacing the scenario's vehicle: h20-44 (the "
                        "default half-car), hs20-44, hl93-truck, eu-5-axle (`vbi-cosim "
                        "config --vehicle NAME` shows its numbers and their source)")


def with_vehicle(scenario, name: str | None):
    """The scenario with the vehicle preset ``name`` (unchanged if None); an
    unknown name raises ValueError naming it and the allowed ones."""
    if name is None:
        return scenario
    from vbi_cosim.core.presets import VEHICLE_PRESETS, vehicle_preset
    if name not in VEHICLE_PRESETS:
        raise ValueError(f"--vehicle {name!r}: unknown vehicle preset; allowed: "
                         f"{', '.join(VEHICLE_PRESETS)}")
    return replace(scenario, vehicle=vehicle_preset(name))


def add_run_overrides(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed", type=float, metavar="KMH", help="vehicle speed [km/h]")
    p.add_argument("--road", metavar="CLASS",
                   help="road class: none, A..H, or boundary A-B..G-H")
    p.add_argument("--seed", type=int, help="roughness seed")
    p.add_argument("--modes", type=int, help="number of bridge modes")
    p.add_argument("--dt", type=float, metavar="S", help="time step [s]")
    p.add_argument("--no-vbi", action="store_true",
                   help="moving constant axle forces instead of the interaction")
    p.add_argument("--contact", choices=CONTACTS,
                   help="tyre contact: unilateral (default: a wheel may lift off and "
                        "fly) or linear (the paper's: the tyre may pull the deck up)")


FLAGS = {"Road.road_class": "--road", "Road.seed": "--seed", "Bridge.modes": "--modes",
         "Run.time_step": "--dt", "Run.contact": "--contact", "Run.method": "--method"}
"""The field each scenario flag sets: a message about it names the flag."""


def scenario_from_args(args):
    """The scenario of --preset/--config with the command-line overrides applied; a
    bad value raises ValueError naming the flag (``--road 'x'``) or, for a value
    from the file, its section and key (``config.user_message``)."""
    from vbi_cosim.config import user_message
    given = {field: flag for field, flag in FLAGS.items()
             if getattr(args, flag[2:].replace("-", "_"), None) is not None}
    try:
        return _apply_overrides(args)
    except ValueError as exc:
        raise ValueError(user_message(str(exc), given)) from None


def _apply_overrides(args):
    from vbi_cosim.config import resolve_scenario, road_class_name
    from vbi_cosim.core.params import KMH

    s = with_vehicle(resolve_scenario(args.config, args.preset),
                     getattr(args, "vehicle", None))
    run, road, bridge = s.run, s.road, s.bridge
    if getattr(args, "speed", None) is not None:
        run = replace(run, speed=args.speed * KMH) if args.speed > 0 else _bad(
            "--speed", args.speed, "> 0 km/h")
    if getattr(args, "dt", None) is not None:
        run = replace(run, time_step=args.dt)
    if getattr(args, "no_vbi", False):
        run = replace(run, vbi=False)
    if getattr(args, "contact", None) is not None:
        run = replace(run, contact=args.contact)
    if getattr(args, "method", None) is not None:
        run = replace(run, method=args.method)
    if getattr(args, "road", None) is not None:
        road = replace(road, road_class=road_class_name(args.road))
    if getattr(args, "seed", None) is not None:
        road = replace(road, seed=args.seed)
    if getattr(args, "modes", None) is not None:
        bridge = replace(bridge, modes=args.modes)
    return replace(s, bridge=bridge, road=road, run=run)


def _bad(flag, value, allowed):
    raise ValueError(f"{flag} = {value!r}: must be {allowed}")


@contextmanager
def output_folder(flag: str, path: str):
    """Create the output folder of ``flag`` (if missing) and check that it can be
    written, before any work; a failure names the flag and the path. If the command
    then fails, a folder created here is removed again when it is still empty."""
    import os
    import tempfile

    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{flag} {path!r}: exists and is not a folder")
    created = not os.path.exists(path)
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ValueError(f"{flag} {path!r}: cannot create or write this folder "
                         f"({exc.strerror or exc})") from None
    try:
        yield path
    except BaseException:
        if created:
            try:
                os.rmdir(path)
            except OSError:
                pass
        raise
