"""``vbi-cosim config``: print the full TOML of a preset (or of a config file): the
scenario and the ``[study]`` section, units beside the keys; with ``--vehicle
NAME`` that vehicle preset, its description and citation as comments, and with
``--tables`` its every field (a planar vehicle's bodies and axles as tables) to
edit."""
from __future__ import annotations

from .options import add_scenario_options, with_vehicle


def register(sub) -> None:
    p = sub.add_parser("config", help="print a scenario as TOML",
                       description="Print the full TOML of a preset, with a config file's "
                                   "overrides applied if given (SI units, speed in km/h, "
                                   "each key's unit in a comment): the scenario sections, "
                                   "read by simulate and study, and the [study] section, "
                                   "read by study only.")
    add_scenario_options(p)
    p.add_argument("--tables", action="store_true",
                   help="write a preset vehicle with every field to edit (a planar "
                        "vehicle as [[vehicle.bodies]] and [[vehicle.bodies.axles]] "
                        "tables) instead of preset = NAME")
    p.set_defaults(func=run)


def run(args) -> int:
    from vbi_cosim.study.settings import load_study_config, study_to_toml
    scenario, settings = load_study_config(args.config, args.preset)
    print(study_to_toml(with_vehicle(scenario, args.vehicle), settings,
                        presets=not args.tables), end="")
    return 0
