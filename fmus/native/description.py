"""The modelDescription.xml (FMI 2.0 and 3.0) and the FMI 3.0 buildDescription.xml
of a native FMU, derived from its ``NativeModel`` (the twin's variables): names,
value references, units, causalities, variabilities, start values and declared
dependencies; an FMI 3.0 FMU adds the independent variable ``time`` after them.
"""
from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

from .. import interface
from .models import DEFAULT_STEP, REBUILD, R_BAKED, NativeModel

SOURCES = Path(__file__).resolve().parent / "sources"
SOURCE_FILES = ("vbi_model.h", "vbi_model.c", "fmi2Functions.c", "fmi3Functions.c")


def _fmt(x) -> str:
    return repr(float(x))


def _start_attr(v, value) -> str:
    if v.type == "Real":
        return f' start="{_fmt(value)}"'
    if v.type == "Integer":
        return f' start="{int(value)}"'
    if v.type == "Boolean":
        return f' start="{"true" if value else "false"}"'
    return f" start={quoteattr(str(value))}"


def model_description(native: NativeModel, fmi_version: str, guid: str) -> str:
    """The modelDescription.xml of ``native`` for FMI ``fmi_version`` "2" or "3"."""
    variables = native.variables
    index = {v.name: i + 1 for i, v in enumerate(variables)}
    baked = [v.name for v in variables if v.kind == "parameter"
             and native.roles[v.name][0] == R_BAKED]
    description = (f"{native.description} Parameters fixed at build time (a host may set "
                   f"them only to their start values; for others rebuild: {REBUILD}): "
                   f"{', '.join(baked) or 'none'}. " + _INPUT_TIMING + " Native: compiled C, "
                   "no Python in the host process.")
    units = sorted({v.unit for v in variables if v.type == "Real" and v.unit}
                   | ({"s"} if fmi_version == "3" else set()))
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    common = (f'modelName="{native.model}" description={quoteattr(description)} '
              f'author="vbi-cosim" version="0.1.0" license="MIT" '
              f'generationTool="vbi-cosim native kernel" variableNamingConvention="structured"')
    sources = "".join(f'\n\t\t\t<File name="{f}"/>' for f in SOURCE_FILES
                      if f.endswith(".c") and (f.startswith("vbi") or f.startswith(f"fmi{fmi_version}")))
    if fmi_version == "2":
        out.append(f'<fmiModelDescription fmiVersion="2.0" {common} guid="{guid}" '
                   'numberOfEventIndicators="0">')
        out.append(f'\t<CoSimulation modelIdentifier="{native.model}" needsExecutionTool="false" '
                   'canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" '
                   'maxOutputDerivativeOrder="0" canRunAsynchronuously="false" '
                   'canBeInstantiatedOnlyOncePerProcess="false" '
                   'canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" '
                   'canSerializeFMUstate="true" providesDirectionalDerivative="false">'
                   f'\n\t\t<SourceFiles>{sources.replace(chr(9) * 3, chr(9) * 3)}\n\t\t</SourceFiles>'
                   '\n\t</CoSimulation>')
    else:
        out.append(f'<fmiModelDescription fmiVersion="3.0" {common} '
                   f'instantiationToken="{guid}">')
        out.append(f'\t<CoSimulation modelIdentifier="{native.model}" needsExecutionTool="false" '
                   'canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" '
                   'canSerializeFMUState="true" providesDirectionalDerivatives="false" '
                   'providesAdjointDerivatives="false" providesIntermediateUpdate="false" '
                   'canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" '
                   'canBeInstantiatedOnlyOncePerProcess="false" maxOutputDerivativeOrder="0"/>')
    out.append("\t<UnitDefinitions>")
    for unit in units:
        exps = " ".join(f'{k}="{e}"' for k, e in interface.UNITS[unit].items())
        out.append(f'\t\t<Unit name="{unit}">\n\t\t\t<BaseUnit{" " + exps if exps else ""}/>'
                   "\n\t\t</Unit>")
    out.append("\t</UnitDefinitions>")
    if fmi_version == "2":
        out.append("\t<LogCategories>\n\t\t<Category name=\"logStatusError\"/>\n\t\t"
                   "<Category name=\"logAll\"/>\n\t</LogCategories>")
    else:
        out.append("\t<LogCategories>\n\t\t<Category name=\"logStatusError\"/>\n\t\t"
                   "<Category name=\"logAll\"/>\n\t</LogCategories>")
    out.append(f'\t<DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="{DEFAULT_STEP!r}"/>')
    out.append("\t<ModelVariables>")
    for vr, v in enumerate(variables):
        variability = "fixed" if v.kind == "parameter" else (
            "continuous" if v.type == "Real" else "discrete")
        start = _start_attr(v, native.start[v.name]) if v.kind != "output" else ""
        unit = f' unit="{v.unit}"' if v.type == "Real" and v.unit else ""
        nominal = f' nominal="{_fmt(v.nominal)}"' if v.nominal is not None else ""
        head = (f'name="{v.name}" valueReference="{vr}" description={quoteattr(v.description)} '
                f'causality="{v.kind}" variability="{variability}"')
        if fmi_version == "2":
            out.append(f"\t\t<ScalarVariable {head}>\n\t\t\t<{v.type}{start}{unit}{nominal}/>"
                       "\n\t\t</ScalarVariable>")
        else:
            tag = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
                   "String": "String"}[v.type]
            if v.type == "String" and start:
                out.append(f"\t\t<String {head}>\n\t\t\t<Start value={quoteattr(str(native.start[v.name]))}/>"
                           "\n\t\t</String>")
            else:
                out.append(f"\t\t<{tag} {head}{start}{unit}{nominal}/>")
    if fmi_version == "3":
        out.append(f'\t\t<Float64 name="time" valueReference="{len(variables)}" '
                   'causality="independent" variability="continuous" unit="s" '
                   'description="Simulation time"/>')
    out.append("\t</ModelVariables>")
    out.append("\t<ModelStructure>")
    outputs = [v for v in variables if v.kind == "output"]
    parameters = [index[v.name] for v in variables if v.kind == "parameter"]
    for v in outputs:
        deps = sorted(index[d] for d in v.depends)
        if fmi_version == "2":
            out.append(_unknown2("Unknown", index[v.name], deps))
        else:
            out.append(_unknown3("Output", index[v.name] - 1, [d - 1 for d in deps]))
    if fmi_version == "2":
        out.append("\t\t</Outputs>\n\t\t<InitialUnknowns>")
        for v in outputs:
            deps = sorted(parameters + [index[d] for d in v.depends])
            out.append(_unknown2("Unknown", index[v.name], deps))
        out.append("\t\t</InitialUnknowns>")
        out.insert(out.index("\t<ModelStructure>") + 1, "\t\t<Outputs>")
    else:
        for v in outputs:
            deps = sorted(parameters + [index[d] for d in v.depends])
            out.append(_unknown3("InitialUnknown", index[v.name] - 1, [d - 1 for d in deps]))
    out.append("\t</ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def _unknown2(tag, i, deps) -> str:
    kinds = f' dependenciesKind="{" ".join("dependent" for _ in deps)}"' if deps else ""
    return f'\t\t\t<{tag} index="{i}" dependencies="{" ".join(map(str, deps))}"{kinds}/>'


def _unknown3(tag, vr, deps) -> str:
    kinds = f' dependenciesKind="{" ".join("dependent" for _ in deps)}"' if deps else ""
    return f'\t\t<{tag} valueReference="{vr}" dependencies="{" ".join(map(str, deps))}"{kinds}/>'


_INPUT_TIMING = ("Inputs set before DoStep(t, h) act as their values at t + h (with "
                 "substeps > 1, interpolated linearly from those at t).")


def build_description() -> str:
    """sources/buildDescription.xml of an FMI 3.0 FMU."""
    files = "".join(f'\n\t\t\t<SourceFile name="{f}"/>' for f in ("vbi_model.c", "fmi3Functions.c"))
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            '\t<BuildConfiguration modelIdentifier="{model}">\n\t\t<SourceFileSet language="C99">'
            f'{files}\n\t\t</SourceFileSet>\n\t\t<Library name="m"/>\n'
            '\t</BuildConfiguration>\n</fmiBuildDescription>\n')


# ------------------------------------------------------------ the kernel binary
