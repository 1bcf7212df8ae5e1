"""The documentation a user needs is in the repository, linked, and cites the paper;
every reference to a document, a section of one, a module or a file resolves (in
the README, in docs/ and in the docstrings of the code), so the docs cannot rot.
Their scripts are run by tests/master/test_readme.py."""
from __future__ import annotations

import ast
import dataclasses
import os
import re
from pathlib import Path

import pytest

import vbi_cosim
from vbi_cosim.study import paper, settings
from vbi_cosim.study.report import PHYSICS_DOC, physics_link

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
DOC_FILES = sorted(DOCS.glob("*.md"))
MARKDOWN = [ROOT / "README.md"] + DOC_FILES
CODE = [p for folder in ("vbi_cosim", "fmus", "master", "docs/examples")
        for p in sorted((ROOT / folder).rglob("*.py"))]
OUTPUT_FILES = {"report.md", "hypotheses.md"}
"""``.md`` names in docstrings that are files the study writes, not documents."""


def read(*parts):
    with open(os.path.join(ROOT, *parts), encoding="utf-8") as f:
        return f.read()


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


# -- what a reference names ------------------------------------------------------

def headings(path: Path) -> list[tuple[str | None, str]]:
    """(section number or None, title) of every heading of a Markdown file."""
    out = []
    fence = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fence = not fence
        m = None if fence else re.match(r"#+\s+(.*?)\s*$", line)
        if m:
            num = re.match(r"(\d+(?:\.\d+)*)\.?\s+(.*)", m.group(1))
            out.append((num.group(1), num.group(2)) if num else (None, m.group(1)))
    return out


def slug(title: str) -> str:
    """GitHub's anchor of a heading."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def resolve_doc(name: str, base: Path) -> Path | None:
    """The file a document name means: ``docs/physics.md``, ``physics.md``,
    ``README``, or a stale one (``physics-notes``): None."""
    name = name.strip()
    if name.lower() == "readme":
        name = "README.md"
    name = re.sub(r"^physics[ -]notes(\.md)?$", "physics-notes.md", name)
    for folder in (base, ROOT, DOCS):
        candidate = (folder / name).resolve()
        if candidate.is_file():
            return candidate
    return None


def check_section(doc: Path, number: str | None = None, title: str | None = None) -> str:
    """'' if ``doc`` has a heading numbered ``number`` / titled ``title``, else why not."""
    heads = headings(doc)
    if number is not None and number not in {n for n, _ in heads}:
        return f"{rel(doc)} has no section {number} (it has {[n for n, _ in heads if n]})"
    if title is not None and title not in {t for _, t in heads}:
        return f'{rel(doc)} has no heading "{title}"'
    return ""


DOC_NAME = r"(?:(?:\.\./)?(?:docs/)?[\w.-]+\.md|physics[- ]notes|README)"
REFERENCE = re.compile(
    rf"(?P<doc>{DOC_NAME})(?:#(?P<anchor>[\w-]+))?"
    r"(?:[)\]]*,?\s+(?:(?:section|§)\s+(?P<num>\d+(?:\.\d+)*)|\"(?P<title>[^\"]+)\"))?")
BARE_SECTION = re.compile(r"(?<![\w.])section\s+(?P<num>\d+(?:\.\d+)*)")


def references(text: str, base: Path, here: Path | None) -> list[str]:
    """Every unresolved reference in ``text`` (whitespace normalised, so that a
    reference may break across lines): a document, its section by number or by
    quoted title; with ``here`` (a Markdown file) also a bare "section N", which
    means a section of ``here``. Each problem starts with the line of ``text``."""
    raw = text.replace("``", "").replace("`", "")
    words = list(re.finditer(r"\S+", raw))
    text = " ".join(w.group(0) for w in words)
    starts, pos = [], 0
    for w in words:
        starts.append((pos, raw.count("\n", 0, w.start()) + 1))
        pos += len(w.group(0)) + 1

    def line_of(offset: int) -> int:
        return max((ln for p, ln in starts if p <= offset), default=1)

    problems = [(m.start(), p) for m, p in _references(text, base, here)]
    return [f"line {line_of(offset)}: {p}" for offset, p in problems]


def _references(text: str, base: Path, here: Path | None):
    problems, spans = [], []
    for m in REFERENCE.finditer(text):
        name = m.group("doc")
        if name in OUTPUT_FILES:
            continue
        spans.append(m.span())
        doc = resolve_doc(name, base)
        if doc is None:
            problems.append((m, f"{name!r}: no such document"))
            continue
        if m.group("anchor") and m.group("anchor") not in {slug(t) for _, t in headings(doc)}:
            problems.append((m, f"{name}#{m.group('anchor')}: no such heading"))
        why = check_section(doc, m.group("num"), m.group("title"))
        if why:
            problems.append((m, f"{m.group(0)!r}: {why}"))
    if here is not None:
        for m in BARE_SECTION.finditer(text):
            if any(a <= m.start() < b for a, b in spans):
                continue
            why = check_section(here, m.group("num"))
            if why:
                problems.append((m, f"{m.group(0)!r}: {why}"))
    return problems


def markdown_text(path: Path) -> str:
    """A Markdown file with each link ``[text](target)`` replaced by its target, so
    that "[physics.md](physics.md), section 2" reads as a reference to that section."""
    return re.sub(r"\[([^\]]*)\]\(([^)]+)\)", r"\2", path.read_text(encoding="utf-8"))


def docstrings(path: Path):
    """(line, text) of every docstring of a module: module, class, function, and
    the attribute docstrings (a string statement after an assignment)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if not isinstance(body, list):
            continue
        for stmt in body:
            if isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant) \
                    and isinstance(stmt.value.value, str):
                yield stmt.lineno, stmt.value.value


# -- the README is the front door --------------------------------------------------

def test_readme_is_the_front_door():
    lines = read("README.md").splitlines()
    assert lines[2] == "    pip install . && vbi-cosim study"
    assert lines[3] == '    pip install -e ".[test]" && python -m pytest -n 2 -q'
    assert len(lines) <= 170, f"README.md has {len(lines)} lines: move reference text to docs/"
    text = "\n".join(lines)
    for doc in DOC_FILES:                                  # the map of docs/ is complete
        assert f"(docs/{doc.name})" in text, f"README does not link docs/{doc.name}"


def test_ci_runs_the_readme_test_line():
    ci = read(".ci", "run")
    pattern = re.search(r"grep -m1 -E '([^']+)' README\.md", ci).group(1)
    first = next(line for line in read("README.md").splitlines() if re.search(pattern, line))
    assert first == '    pip install -e ".[test]" && python -m pytest -n 2 -q'


def test_readme_links_resolve_and_name_no_missing_notes():
    readme = read("README.md")
    assert "physics-notes" not in readme
    links = re.findall(r"\]\(([^)#]+)\)", readme)
    local = [link for link in links if "://" not in link]
    assert "docs/physics.md" in local
    for link in local:
        assert os.path.exists(os.path.join(ROOT, link)), link


@pytest.mark.parametrize("path", MARKDOWN, ids=rel)
def test_links_and_section_references_of_the_docs_resolve(path):
    text = path.read_text(encoding="utf-8")
    problems = []
    for target in re.findall(r"\]\(([^)]+)\)", text):
        if "://" in target:
            continue
        file, _, anchor = target.partition("#")
        full = (path.parent / file).resolve() if file else path
        if not full.exists():
            problems.append(f"link {target}: no such file")
        elif anchor and anchor not in {slug(t) for _, t in headings(full)}:
            problems.append(f"link {target}: no such heading")
    problems += references(markdown_text(path), path.parent,
                           None if path.name == "README.md" else path)
    assert not problems, f"{rel(path)}:\n" + "\n".join(problems)


def _module_file(parts: list[str]) -> tuple[Path | None, list[str]]:
    """The source file of the longest module prefix of a dotted name, and the rest."""
    roots = {("vbi_cosim", "fmus"): ROOT / "fmus", ("vbi_cosim", "master"): ROOT / "master"}
    for n in range(len(parts), 0, -1):
        head = tuple(parts[:n])
        folder = next((root / Path(*head[len(k):]) for k, root in roots.items()
                       if head[:len(k)] == k), ROOT / Path(*head))
        for candidate in (folder / "__init__.py", folder.with_suffix(".py")):
            if candidate.is_file():
                return candidate, parts[n:]
    return None, parts


def defined_names(source: Path) -> set[str]:
    """The names a module defines at its top level: functions, classes, assigned
    names, imported names and the string keys of a top-level dict (a lazy export
    table such as ``vbi_cosim._EXPORTS``)."""
    names = set()
    for node in ast.parse(source.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names |= {t.id for t in targets if isinstance(t, ast.Name)}
            if isinstance(node.value, ast.Dict):
                names |= {k.value for k in node.value.keys
                          if isinstance(k, ast.Constant) and isinstance(k.value, str)}
    return names


def unresolved_module_paths(text: str) -> list[str]:
    """Each dotted ``vbi_cosim.`` name in ``text`` that is no module, or whose first
    name after the module is not defined there (entry-point groups excepted)."""
    groups = set(re.findall(r'entry-points\."([\w.]+)"', read("pyproject.toml")))
    problems = []
    for name in sorted(set(re.findall(r"\bvbi_cosim(?:\.[A-Za-z_]\w*)+", text)) - groups):
        source, rest = _module_file(name.split("."))
        if source is None:
            problems.append(f"{name}: no such module")
        elif rest and rest[0] not in defined_names(source):
            problems.append(f"{name}: {rel(source)} defines no {rest[0]}")
    return problems


@pytest.mark.parametrize("path", MARKDOWN, ids=rel)
def test_module_paths_and_files_named_in_the_docs_exist(path):
    text = path.read_text(encoding="utf-8")
    problems = unresolved_module_paths(text)
    for span in re.findall(r"`([^`\s]+)`", text):
        if re.fullmatch(r"(vbi_cosim|fmus|master|tests|docs)/[\w./-]*", span) \
                and not (ROOT / span).exists():
            problems.append(f"{span}: no such file")
    assert not problems, f"{rel(path)}:\n" + "\n".join(problems)


# -- docstrings --------------------------------------------------------------------

def test_document_references_in_docstrings_resolve():
    """A docstring that names a document ("docs/physics.md, section 4", "README",
    "modes-file.md") or a section of one names one that exists; the physics notes
    are docs/physics.md, whose sections are numbered."""
    problems = []
    for path in CODE:
        for line, text in docstrings(path):
            for p in references(text, ROOT, None):
                within, _, why = p.partition(": ")
                problems.append(f"{rel(path)}:{line + int(within.split()[1]) - 1}: {why}")
    assert not problems, "\n".join(problems)


def test_module_paths_in_docstrings_resolve():
    """A docstring that names ``vbi_cosim.core.params.Scenario`` names a module that
    exists and a name it defines (a module moved without its docstrings fails)."""
    problems = [f"{rel(path)}:{line}: {p}" for path in CODE
                for line, text in docstrings(path) for p in unresolved_module_paths(text)]
    assert not problems, "\n".join(problems)


def test_document_references_in_help_and_messages_resolve():
    """A string of the code that is not a docstring (a command's help, an error
    message, a unit note) and names a document (``docs/...``, the physics notes)
    names one that exists."""
    problems = []
    for path in CODE:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        docs = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and id(node) not in docs \
                    and re.search(r"docs/|physics[- ]notes", node.value):
                problems += [f"{rel(path)}:{node.lineno}: {p.partition(': ')[2]}"
                             for p in references(node.value, ROOT, None)]
    assert not problems, "\n".join(problems)


def test_the_reference_check_catches_stale_references():
    assert references("see physics-notes section 8", ROOT, None)
    assert references("(physics notes section 4)", ROOT, None)
    assert references("docs/physics.md, section 42", ROOT, None)
    assert references('docs/fmus.md, "No such heading"', ROOT, None)
    assert references("docs/nothing.md", ROOT, None)
    assert not references("the sign convention (docs/physics.md, section 2)", ROOT, None)
    assert not references("see\n   ``docs/physics.md``,\n  section 8.1", ROOT, None)
    assert not references("the README cites the paper; report.md", ROOT, None)
    assert references("section 99", ROOT, DOCS / "physics.md")
    assert unresolved_module_paths("vbi_cosim.params.Bridge, vbi_cosim.batch_march")
    assert unresolved_module_paths("vbi_cosim.core.params.NoSuchName")
    assert not unresolved_module_paths("vbi_cosim.core.params.Scenario, vbi_cosim.solve, "
                                       "vbi_cosim.fmus.build.ensure_fmu, vbi_cosim.solvers")


# -- what the documents must contain ---------------------------------------------

def test_paper_cited_where_its_numbers_appear():
    for text in (read("README.md"), read("docs", "physics.md")):
        assert paper.TITLE in " ".join(text.split())
        assert str(paper.YEAR) in text and "Adhikary" in text
    assert paper.TITLE in paper.CITATION and str(paper.YEAR) in paper.CITATION


def test_physics_doc_covers_what_a_user_needs():
    doc = read("docs", "physics.md")
    for heading in ("Sign convention", "Vehicles", "Bridge", "The coupled system",
                    "Start-up", "Road roughness", "Measured profiles",
                    "Static reference and impact factor", "Where we differ from the paper"):
        assert heading in doc, heading
    assert "x = 0 is the left support" in doc


def test_report_links_the_physics_doc():
    assert os.path.samefile(PHYSICS_DOC, os.path.join(ROOT, "docs", "physics.md"))
    assert physics_link() == f"[docs/physics.md]({PHYSICS_DOC})"


def _config_keys() -> set[str]:
    """Every key a configuration file may give (the scenario's and the study's)."""
    from vbi_cosim.config import UNITS
    keys = set(UNITS) | set(settings.UNITS)
    renamed = {"road_class": "class", "speed": "speed_kmh", "start": "start"}
    for cls in (vbi_cosim.Girder, vbi_cosim.HalfCar, vbi_cosim.SprungMass,
                vbi_cosim.PlanarVehicle, vbi_cosim.Body, vbi_cosim.Axle, vbi_cosim.Road,
                vbi_cosim.Run, vbi_cosim.TrafficVehicle, settings.StudySettings):
        keys |= {renamed.get(f.name, f.name) for f in dataclasses.fields(cls)}
    return keys - {"vehicle", "bodies", "axles"} | {"from", "to", "preset", "model"}


def test_configuration_doc_names_every_key():
    doc = read("docs", "configuration.md")
    missing = sorted(k for k in _config_keys() if f"`{k}`" not in doc)
    assert not missing, f"docs/configuration.md does not describe {missing}"
    for section in ("[bridge]", "[vehicle]", "[[vehicles]]", "[road]", "[run]", "[study]"):
        assert any(t.startswith(section) for _, t in headings(DOCS / "configuration.md")), section


def test_configuration_doc_examples_load():
    from vbi_cosim.config import scenario_from_dict
    import tomllib
    blocks = re.findall(r"```toml\n(.*?)```", read("docs", "configuration.md"), flags=re.S)
    assert blocks
    for block in blocks:
        scenario = scenario_from_dict(tomllib.loads(block), base=vbi_cosim.teesta())
        assert scenario.vehicle is not None
