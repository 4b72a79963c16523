"""The code's structure, read from its imports with ``ast`` (README, "How it is built").

The layers and their one direction: app -> system manager -> task planner and behavior manager
-> reasoner and sim public interfaces. Checked here, imports inside functions (and under
``TYPE_CHECKING``) included:

- no import cycle between the project's modules;
- no private name (``_x``) imported from another module;
- PyBullet imported only in sim/, OMPL in one module;
- no product code names ``tests/`` (what commands read ships as package data);
- no module over 500 lines;
- the application layer (planner/app/) imported by nothing else of the product;
- reasoner/ and sim/ import nothing else of the project;
- each layer imports only the layers below it (:data:`LAYERS`);
- where pyproject maps a folder to an import name (``stamp.reasoner`` = ``reasoner/``), nothing
  imports the folder by its bare name (which would load a second copy of its modules).

The checker is tried on a small package with one violation of each kind too, so a check that
found nothing because it looked at nothing would fail.
"""

from __future__ import annotations

import ast
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
FOLDERS = ("reasoner", "planner", "sim")
MAX_LINES = 500
# The layers, top first, as (name, rank, folder-relative module prefixes); a module belongs to the
# first layer one of whose prefixes it is under (the task planner: the rest of planner/). A layer
# imports its own modules and those of layers of a higher rank; two layers of one rank are apart.
LAYERS = (
    ("app", 0, ("planner/app",)),
    ("system manager", 1, ("planner/system", "planner/symbolic")),
    ("behavior manager", 2, ("planner/motion",)),
    ("task planner", 2, ("planner",)),
    ("reasoner", 3, ("reasoner",)),
    ("sim", 3, ("sim",)),
)
_TESTS_PATH = re.compile(r"(^|[/\\])tests([/\\]|$)")


@dataclass
class Module:
    name: str
    path: Path
    imports: list[tuple[str, int]] = field(default_factory=list)  # (imported name, line), absolute
    private: list[tuple[str, str, int]] = field(default_factory=list)  # (module, name, line) of `from m import _x`
    strings: list[tuple[str, int]] = field(default_factory=list)  # string constants that are not docstrings


def import_names(root: Path, folders: tuple[str, ...] = FOLDERS) -> dict[str, str]:
    """folder -> the name it is imported as (pyproject's package-dir mapping, else the folder's own)."""
    names = {f: f for f in folders}
    pyproject = root / "pyproject.toml"
    if pyproject.is_file():
        mapping = tomllib.loads(pyproject.read_text()).get("tool", {}).get("setuptools", {}).get("package-dir", {})
        for name, folder in mapping.items():
            if folder in names:
                names[folder] = name
    return names


def _docstrings(tree: ast.Module) -> set[int]:
    ids = set()
    for node in [tree, *ast.walk(tree)]:
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
                ids.add(id(first.value))
    return ids


def read_modules(root: Path, names: dict[str, str]) -> dict[str, Module]:
    """Every module of the folders, by import name, with its imports (anywhere in the file)."""
    mods: dict[str, Module] = {}
    for folder, name in names.items():
        for path in sorted((root / folder).rglob("*.py")):
            parts = list(path.relative_to(root / folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join([name, *parts])] = Module(".".join([name, *parts]), path)
    for mod in mods.values():
        tree = ast.parse(mod.path.read_text(), str(mod.path))
        package = mod.name if mod.path.name == "__init__.py" else mod.name.rpartition(".")[0]
        docs = _docstrings(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                mod.imports += [(a.name, node.lineno) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join([*up, *([node.module] if node.module else [])])
                for a in node.names:
                    full = f"{base}.{a.name}"
                    mod.imports.append((full if full in mods else base, node.lineno))
                    if a.name.startswith("_") and not a.name.startswith("__") and full not in mods:
                        mod.private.append((base, a.name, node.lineno))
            elif isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
                mod.strings.append((node.value, getattr(node, "lineno", 0)))
    return mods


def _project_target(name: str, mods: dict[str, Module]) -> str | None:
    while name and name not in mods:
        name = name.rpartition(".")[0]
    return name or None


def edges(mods: dict[str, Module]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {m: set() for m in mods}
    for m in mods.values():
        for name, _ in m.imports:
            t = _project_target(name, mods)
            if t is not None and t != m.name:
                out[m.name].add(t)
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected sets of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    scc = []
                    while True:
                        x = stack.pop()
                        on.discard(x)
                        scc.append(x)
                        if x == v:
                            break
                    if len(scc) > 1:
                        found.append(sorted(scc))
            elif w not in index:
                index[w] = low[w] = len(index)
                stack.append(w)
                on.add(w)
                work.append((w, iter(sorted(graph[w]))))
            elif w in on:
                low[v] = min(low[v], index[w])
    return found


def _under(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def _dotted(prefix: str, names: dict[str, str]) -> str:
    top, *rest = prefix.split("/")
    return ".".join([names[top], *rest])


def layer_of(module: str, names: dict[str, str], layers: tuple = LAYERS) -> tuple[str, int] | None:
    for name, rank, prefixes in layers:
        if any(_under(module, _dotted(p, names)) for p in prefixes):
            return name, rank
    return None


def violations(root: Path, folders: tuple[str, ...] = FOLDERS, *, app: str = "planner/app", leaves: tuple[str, ...] = ("reasoner", "sim"),
               sim: str = "sim", layers: tuple = LAYERS) -> list[str]:
    """Every structure rule broken under ``root``, one line each (empty: none)."""
    names = import_names(root, folders)
    mods = read_modules(root, names)
    graph = edges(mods)
    top = names[app.split("/")[0]]
    app_name = ".".join([top, *app.split("/")[1:]])
    sim_name = names[sim]
    problems = [f"import cycle: {' <-> '.join(c)}" for c in cycles(graph)]
    ompl = set()
    for m in mods.values():
        rel = m.path.relative_to(root)
        problems += [f"{rel}:{line}: imports private {name} from {base}" for base, name, line in m.private if base != m.name]
        for name, line in m.imports:
            root_name = name.split(".")[0]
            if root_name in names and names[root_name] != root_name:
                problems.append(f"{rel}:{line}: imports {name} by its folder's name, not as {names[root_name]}")
            if root_name.startswith("pybullet") and not _under(m.name, sim_name):
                problems.append(f"{rel}:{line}: imports {name} outside {sim}/")
            if root_name == "ompl":
                ompl.add(m.name)
        problems += [f"{rel}:{line}: names tests/ ({s!r})" for s, line in m.strings if _TESTS_PATH.search(s)]
        n = len(m.path.read_text().splitlines())
        if n > MAX_LINES:
            problems.append(f"{rel}: {n} lines (over {MAX_LINES})")
        for t in sorted(graph[m.name]):
            if _under(t, app_name) and not _under(m.name, app_name):
                problems.append(f"{rel}: imports the application layer ({t})")
            for leaf in leaves:
                if _under(m.name, names[leaf]) and not _under(t, names[leaf]):
                    problems.append(f"{rel}: {leaf}/ imports {t}")
            src, dst = layer_of(m.name, names, layers), layer_of(t, names, layers)
            if src and dst and src != dst and dst[1] <= src[1]:
                problems.append(f"{rel}: the {src[0]} imports the {dst[0]} ({t})")
    if len(ompl) > 1:
        problems.append(f"OMPL imported in {len(ompl)} modules: {', '.join(sorted(ompl))}")
    return problems


# --------------------------------------------------------------------------- the project --------
def test_the_project_keeps_its_structure() -> None:
    assert violations(REPO) == []


def test_the_tests_import_the_installed_names() -> None:
    """Tests run from the repo root, where the folders are importable too: they must import the
    names the package-dir mapping installs, not the bare folders."""
    names = import_names(REPO)
    bare = []
    for path in sorted((REPO / "tests").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            found = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module] if isinstance(node, ast.ImportFrom) and node.module and not node.level else [])
            bare += [f"{path.name}:{node.lineno}: {n}" for n in found
                     if n.split(".")[0] in names and names[n.split(".")[0]] != n.split(".")[0]]
    assert bare == []


def test_the_checker_reads_the_whole_project() -> None:
    mods = read_modules(REPO, import_names(REPO))
    names = import_names(REPO)
    assert any(_under(m, names["planner"] + ".app") for m in mods)
    assert sum(1 for m in mods.values() for n, _ in m.imports if n.split(".")[0].startswith("pybullet")) >= 1
    assert any(_under(t, names["reasoner"]) for g in edges(mods).values() for t in g)


# --------------------------------------------------------------------------- the checker --------
# the synthetic packages' app is planner/ui/, a folder the project does not have, so that no dotted
# name in these strings is the name of a real module
SYNTHETIC_LAYERS = tuple((name, rank, tuple("planner/ui" if p == "planner/app" else p for p in prefixes))
                         for name, rank, prefixes in LAYERS)


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def test_a_clean_package_passes(tmp_path: Path) -> None:
    _write(tmp_path, {
        "reasoner/__init__.py": "", "reasoner/a.py": "X = 1\n",
        "sim/__init__.py": "", "sim/w.py": "import pybullet\n",
        "planner/__init__.py": "", "planner/p.py": "from reasoner.a import X\nimport ompl\n",
        "planner/ui/__init__.py": "", "planner/ui/main.py": "from planner import p\n",
    })
    assert violations(tmp_path, app="planner/ui", layers=SYNTHETIC_LAYERS) == []


def test_each_violation_is_found(tmp_path: Path) -> None:
    _write(tmp_path, {
        "reasoner/__init__.py": "",
        "reasoner/a.py": "def f():\n    from reasoner import b\n",
        "reasoner/b.py": "from reasoner.a import _hidden\nfrom planner import p\n",
        "sim/__init__.py": "", "sim/w.py": "import sim.v\n", "sim/v.py": "from sim import w\n",
        "planner/__init__.py": "",
        "planner/p.py": "import pybullet\nfrom ompl import base\nfrom .ui import main\nPATH = 'tests/fixtures/x.lp'\n",
        "planner/q.py": '"""Docstrings may say tests/ is where a file lives."""\nimport ompl.geometric\n' + "x = 1\n" * 501,
        "planner/ui/__init__.py": "", "planner/ui/main.py": "",
        "planner/system.py": "from .ui import main\n", "planner/motion/__init__.py": "", "planner/motion/m.py": "from planner import q\n",
    })
    found = "\n".join(violations(tmp_path, app="planner/ui", layers=SYNTHETIC_LAYERS))
    assert "import cycle: reasoner.a <-> reasoner.b" in found  # through an import inside a function
    assert "import cycle: sim.v <-> sim.w" in found
    assert "imports private _hidden from reasoner.a" in found
    assert "planner/p.py:1: imports pybullet outside sim/" in found
    assert "OMPL imported in 2 modules" in found
    assert "names tests/ ('tests/fixtures/x.lp')" in found and "Docstrings" not in found
    assert "planner/q.py: 503 lines" in found
    assert "imports the application layer (planner.ui.main)" in found
    assert "reasoner/ imports planner.p" in found
    assert "planner/system.py: the system manager imports the app (planner.ui.main)" in found
    assert "planner/motion/m.py: the behavior manager imports the task planner (planner.q)" in found
    assert "planner/p.py: the task planner imports the app" in found


def test_import_names_follow_the_package_dir_mapping(tmp_path: Path) -> None:
    _write(tmp_path, {
        "pyproject.toml": ('[tool.setuptools.package-dir]\n"stamp.reasoner" = "reasoner"\n"stamp.planner" = "planner"\n'
                           '"stamp.sim" = "sim"\n'),
        "reasoner/__init__.py": "", "reasoner/a.py": "from stamp.planner import p\n",
        "planner/__init__.py": "", "planner/p.py": "from .ui import main\n", "planner/ui/__init__.py": "", "planner/ui/main.py": "",
        "sim/__init__.py": "", "sim/w.py": "from sim import v\n", "sim/v.py": "",
    })
    found = violations(tmp_path, app="planner/ui", layers=SYNTHETIC_LAYERS)
    assert "reasoner/a.py: reasoner/ imports stamp.planner.p" in found
    assert "planner/p.py: imports the application layer (stamp.planner.ui.main)" in found
    assert "sim/w.py:1: imports sim by its folder's name, not as stamp.sim" in found
