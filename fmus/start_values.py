"""The start values and the layout an FMU was built with.

Empty from the source tree and an installed vbi-cosim: the start values are the
defaults of ``fmus.interface`` and the layout is each FMU's default one. Inside an
FMU built for a scenario (``vbi-cosim export-ssp``) or from an ``FmuSpec``
(``fmus.build``), the build writes this module anew with the scenario's values
that differ from those defaults and the spec's layout, so a host that ignores the
SSP's parameter bindings still runs the scenario the FMU was exported for.
"""

START: dict[str, object] = {}
"""{parameter name: start value}, SI units."""

LAYOUT: dict = {}
"""The build-time layout (JSON data) the FMU class registers its variables from
at ``__init__``: e.g. the number of contact points, the output points, and the
names of its resource files (``fmus.specs.FmuSpec``); empty: the default FMU."""
