"""The package's layout holds: layers import downwards only, modules stay small, public functions document
their parameters, and nothing points outside the repository (docs/architecture.md).

Layer order (lowest first): the base modules (errors, seeds, _toml), physics, wind, network, coupling,
sweep, then studies and validation (the top: they use everything below); the CLI dispatcher sits above
all. A module may import its own package and any lower layer, never a higher one.
"""
from __future__ import annotations

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest

import crosswind_traci

ROOT = Path(crosswind_traci.__file__).resolve().parent
REPO = ROOT.parent

#: layer of each top-level part of the package (lower = more basic)
LAYERS = {"errors": 0, "seeds": 0, "_toml": 0, "physics": 1, "wind": 2, "network": 3, "coupling": 4,
          "sweep": 5, "studies": 6, "validation": 6, "cli": 7, "__init__": 7}

#: largest module [lines] (issue: one concept per module)
MAX_MODULE_LINES = 600


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT)
        if rel.parts[0] == "data":
            continue
        yield path, rel


def _part(rel: Path) -> str:
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _imported_parts(path: Path, rel: Path):
    """Top-level parts of crosswind_traci that the module imports (absolute or relative)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = list(("crosswind_traci",) + rel.parts[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[:len(pkg) - node.level + 1] if node.level > 1 else pkg
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            names = [name] if node.module or node.level == 0 else [f"{name}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for n in names:
            parts = n.split(".")
            if parts[0] == "crosswind_traci" and len(parts) > 1:
                yield node.lineno, parts[1]


@pytest.mark.parametrize("path,rel", list(_modules()), ids=[str(r) for _, r in _modules()])
def test_imports_follow_the_layer_order(path, rel):
    own = LAYERS[_part(rel)]
    wrong = [f"line {line}: {part}" for line, part in _imported_parts(path, rel)
             if part in LAYERS and LAYERS[part] > own]
    assert not wrong, f"{rel} (layer {_part(rel)}) imports a higher layer: {wrong}"


@pytest.mark.parametrize("path,rel", list(_modules()), ids=[str(r) for _, r in _modules()])
def test_module_is_small(path, rel):
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_MODULE_LINES, f"{rel} has {n} lines (at most {MAX_MODULE_LINES}: one concept per module)"


# ------------------------------------------------------------------------------------------------------
# docstrings: every public function and method documents every parameter (numpydoc "Parameters")
def _module_names():
    for _, rel in _modules():
        parts = rel.with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(("crosswind_traci",) + parts)


def _documented(doc: str, name: str) -> bool:
    # numpydoc: "name : type" or "name1, name2 : type" at the start of a line of the Parameters section
    pattern = rf"^\s*(\*{{0,2}}\w+\s*,\s*)*\*{{0,2}}{re.escape(name)}\s*(,\s*\*{{0,2}}\w+\s*)*(:|$)"
    return re.search(pattern, doc, flags=re.MULTILINE) is not None


def _public_callables(module):
    for name, obj in vars(module).items():
        if name.startswith("_"):
            continue
        obj = getattr(obj, "py_func", obj)  # numba dispatchers: the Python function
        if inspect.isfunction(obj) and obj.__module__ == module.__name__:
            yield name, obj
        elif inspect.isclass(obj) and obj.__module__ == module.__name__:
            for mname, meth in vars(obj).items():
                meth = getattr(meth, "__func__", meth)
                if mname.startswith("_") or not inspect.isfunction(meth):
                    continue
                yield f"{name}.{mname}", meth


def _undocumented(func) -> list[str]:
    params = [p for p in inspect.signature(func).parameters.values() if p.name not in ("self", "cls")]
    if not params:
        return []
    doc = inspect.getdoc(func) or ""
    return [p.name for p in params if not _documented(doc, p.name)]


def _documented_names(doc: str) -> list[str]:
    # the names a numpydoc "Parameters" section lists (its unindented "name : type" lines)
    section = re.search(r"^Parameters\n-+\n(.*?)(?=^\w[\w ]*\n-+\n|\Z)", doc, flags=re.MULTILINE | re.DOTALL)
    names = []
    for line in section.group(1).splitlines() if section else []:
        entry = re.match(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(:|$)", line)
        if entry:
            names += [n.strip().lstrip("*") for n in entry.group(1).split(",")]
    return names


@pytest.mark.parametrize("module_name", list(_module_names()))
def test_public_functions_document_only_their_own_parameters(module_name):
    # a Parameters entry for an argument the function does not take (a copied docstring) misleads
    module = importlib.import_module(module_name)
    extra = {}
    for name, func in _public_callables(module):
        params = set(inspect.signature(func).parameters)
        wrong = [n for n in _documented_names(inspect.getdoc(func) or "") if n not in params]
        if wrong:
            extra[name] = wrong
    assert not extra, f"{module_name}: numpydoc entries for parameters the function does not take: {extra}"


@pytest.mark.parametrize("module_name", list(_module_names()))
def test_public_functions_document_their_parameters(module_name):
    module = importlib.import_module(module_name)
    missing = {}
    for name, func in _public_callables(module):
        if name == "main" or name.endswith(".main"):  # CLI entry points: their options are the --help
            continue
        undocumented = _undocumented(func)
        if undocumented:
            missing[name] = undocumented
    assert not missing, f"{module_name}: parameters without a numpydoc entry: {missing}"


# ------------------------------------------------------------------------------------------------------
# the repository stands alone
_OUTSIDE = re.compile(r"\.\./shared/|\bshared/|\b(GLOSSARY|REFERENCE|STYLE)\.md|\bnotes/|requests_for_")


def _repo_text_files():
    for sub in ("crosswind_traci", "docs", "analysis", "benchmarks", "sumo_nets", "tests"):
        for path in sorted((REPO / sub).rglob("*")):
            if path.suffix in (".py", ".md", ".toml", ".csv") and path.is_file() and path != Path(__file__):
                yield path
    yield REPO / "README.md"


def test_nothing_points_outside_the_repository():
    hits = []
    for path in _repo_text_files():
        for i, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if _OUTSIDE.search(line):
                hits.append(f"{path.relative_to(REPO)}:{i}: {line.strip()[:100]}")
    assert not hits, f"{len(hits)} pointers to files outside the repository, e.g. {hits[:5]}"
