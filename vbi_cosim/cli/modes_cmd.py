"""``vbi-cosim modes-from-opensees``: a modes file from an openseespy model script."""
from __future__ import annotations

import os
import sys

from vbi_cosim.core.params import Bridge

DEFAULT_DAMPING = Bridge.__dataclass_fields__["damping_ratio"].default
DEFAULT_MODES = Bridge.__dataclass_fields__["modes"].default


def register(sub) -> None:
    p = sub.add_parser(
        "modes-from-opensees", help="write a modes file from an openseespy model script",
        description="Run an openseespy model script (it builds nodes, elements, masses "
                    "and constraints), its eigen analysis, and write the mass-normalised "
                    "modes sampled at the deck nodes as a modes file for "
                    "[bridge] modes_file (docs/modes-file.md). Needs openseespy "
                    "(Python >= 3.12): pip install 'vbi-cosim[opensees]'. x is "
                    "measured along global X from the leftmost deck node.")
    p.add_argument("model", metavar="MODEL.py", help="the openseespy model script")
    p.add_argument("--modes", type=int, default=DEFAULT_MODES, metavar="N",
                   help=f"number of modes (default {DEFAULT_MODES})")
    p.add_argument("--out", default="modes.csv", metavar="FILE",
                   help="the modes file to write (default modes.csv)")
    deck = p.add_mutually_exclusive_group(required=True)
    deck.add_argument("--deck-nodes", metavar="TAGS",
                      help="deck node tags along the lane, e.g. 1-41 or 1,2,3 (sorted "
                           "by X)")
    deck.add_argument("--deck-line", metavar="AXIS=VALUE[,AXIS=VALUE]",
                      help="every node with these coordinates [m] is a deck node, "
                           "e.g. y=0 (2-D) or y=0,z=7.5 (3-D)")
    p.add_argument("--damping", type=float, default=DEFAULT_DAMPING, metavar="ZETA",
                   help=f"modal damping ratio of every mode (default {DEFAULT_DAMPING})")
    p.add_argument("--dof", type=int, default=2,
                   help="the vertical translation DOF, 1-based (default 2: Y up; 3 for "
                        "a 3-D model with Z up)")
    p.add_argument("--solver", default="genBandArpack",
                   help="OpenSees eigen solver: genBandArpack (default), fullGenLapack "
                        "(finds every mode of a small model) or symmBandLapack")
    p.set_defaults(func=run)


def run(args) -> int:
    from vbi_cosim.cli.options import output_folder
    from vbi_cosim.opensees_modes import (parse_deck_line, parse_node_tags,
                                          write_opensees_modes)

    def say(text):
        print(f"vbi-cosim modes-from-opensees: {text}", file=sys.stderr, flush=True)

    if os.path.isdir(args.out):
        raise ValueError(f"--out {args.out!r}: is a folder; give the modes file's name")
    deck_nodes = parse_node_tags(args.deck_nodes) if args.deck_nodes else None
    deck_line = parse_deck_line(args.deck_line) if args.deck_line else None
    with output_folder("--out", os.path.dirname(os.path.abspath(args.out))):
        modes = write_opensees_modes(
            args.model, args.out, args.modes, damping_ratio=args.damping,
            deck_nodes=deck_nodes, deck_line=deck_line, dof=args.dof, solver=args.solver,
            progress=say)
    f = modes.frequencies_hz
    print(f"{args.out}: {f.size} modes, {f[0]:.4f} .. {f[-1]:.4f} Hz, "
          f"{modes.x.size} deck nodes over {modes.x[-1]:g} m"
          f"{'' if modes.slopes is not None else ' (no rotations: no slope rows)'}")
    if modes.restrained_x:
        print("vertical supports at x = " + ", ".join(f"{v:g}" for v in modes.restrained_x)
              + " m (give them as [bridge] spans)")
    return 0
