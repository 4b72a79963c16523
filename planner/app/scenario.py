"""Scenario files: one TOML file per situation, with what must come out (tests/scenarios/README.md).

``load_scenario`` validates a file into a :class:`Scenario`; ``check_expectations`` compares the
JSON-shaped outcome of a run or a plan against the file's ``[expect]`` table and returns the list of
mismatches (empty = pass); ``run_scenario_file`` runs a file (each seed) and checks it.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from stamp.reasoner.errors import ScenarioError, StampError

_KNOWN_KEYS = {"case", "description", "scene", "command", "context", "layer", "seeds", "expect", "faults", "options", "kb", "rules"}
_EXPECT_KEYS = {
    "goal",
    "constraints",
    "constraints_include",
    "constraints_exclude",
    "compound_plan",
    "compound_include",
    "primitives",
    "primitives_include",
    "primitives_exclude",
    "executed_include",
    "transitions_include",
    "success",
    "status",
    "error_match",
    "retries",
    "metrics",
}
_LAYERS = ("symbolic", "geometric")


@dataclass(frozen=True)
class Scenario:
    """One scenario file, validated."""

    path: Path
    description: str
    scene: str
    command: str
    context: tuple[str, ...] = ()
    layer: str = "geometric"
    seeds: tuple[int, ...] = (0,)
    case: int | None = None
    expect: Mapping[str, Any] = field(default_factory=dict)
    faults: Mapping[str, Any] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    kb: str | None = None  # an ontology folder of its own (relative to the file), e.g. one that extends the project's
    rules: str | None = None  # a rule folder of its own (relative to the file)

    @property
    def name(self) -> str:
        return self.path.stem


def _norm_atom(text: str) -> str:
    """Atoms compare in clingo's text form without blanks: ``graspedBy(obj_human, obj_cup)`` == ``graspedBy(obj_human,obj_cup)``."""
    return re.sub(r"\s+", "", str(text))


_TOML_AT = re.compile(r"\s*\(at (?:line (\d+), column (\d+)|end of document)\)\s*$")


def toml_error(path: Path, exc: tomllib.TOMLDecodeError) -> str:
    """``file:line:col: not valid TOML: <reason>: found '...' in line N: <the line>``.

    tomllib says "Invalid value (at line 3, column 9)" and no more; the message quotes the file's
    line and what stands at the column (at the end of the document: the last line with text).
    """
    text = str(exc)
    m = _TOML_AT.search(text)
    reason = text[: m.start()] if m else text
    try:
        source = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        source = []
    if m and m.group(1):
        line, col = int(m.group(1)), int(m.group(2))
        quoted = source[line - 1] if 0 < line <= len(source) else ""
        found = quoted[col - 1 :].strip()
        what = f"found {found[:40]!r}" if found else "found the end of the line"
        return f"{path}:{line}:{col}: not valid TOML: {reason}: {what} in line {line}: {quoted.strip()}"
    last = max((n for n in range(len(source), 0, -1) if source[n - 1].strip()), default=0)
    where = f"found the end of the file after line {last}: {source[last - 1].strip()}" if last else "the file is empty"
    return f"{path}:{last or 1}: not valid TOML: {reason}: {where}"


def _need(data: Mapping[str, Any], key: str, kind: type, path: Path) -> Any:
    if key not in data:
        raise ScenarioError(f"{path}: missing key '{key}'")
    value = data[key]
    if not isinstance(value, kind):
        raise ScenarioError(f"{path}: '{key}' must be a {kind.__name__}, not {type(value).__name__}")
    return value


def read_toml(p: Path, what: str) -> dict[str, Any]:
    """The TOML document in ``p``; a missing or malformed file raises ScenarioError (file:line:col)."""
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"{p}: no such {what}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(toml_error(p, exc)) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{p}: not valid TOML: {exc}") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate one scenario file; a mistake raises ScenarioError naming the file and key."""
    p = Path(path)
    data = read_toml(p, "scenario file")
    unknown = set(data) - _KNOWN_KEYS
    if unknown:
        raise ScenarioError(f"{p}: unknown key(s) {', '.join(sorted(unknown))}; known: {', '.join(sorted(_KNOWN_KEYS))}")
    description = _need(data, "description", str, p)
    scene = _need(data, "scene", str, p)
    command = _need(data, "command", str, p)
    context = data.get("context", [])
    if not isinstance(context, list) or not all(isinstance(c, str) for c in context):
        raise ScenarioError(f"{p}: 'context' must be a list of strings (ASP atoms)")
    layer = data.get("layer", "geometric")
    if layer not in _LAYERS:
        raise ScenarioError(f"{p}: 'layer' must be one of {', '.join(_LAYERS)}, not {layer!r}")
    seeds = data.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise ScenarioError(f"{p}: 'seeds' must be a non-empty list of integers")
    case = data.get("case")
    if case is not None and (not isinstance(case, int) or isinstance(case, bool)):
        raise ScenarioError(f"{p}: 'case' must be an integer")
    expect = data.get("expect", {})
    if not isinstance(expect, dict):
        raise ScenarioError(f"{p}: [expect] must be a table")
    bad = set(expect) - _EXPECT_KEYS
    if bad:
        raise ScenarioError(f"{p}: unknown [expect] key(s) {', '.join(sorted(bad))}; known: {', '.join(sorted(_EXPECT_KEYS))}")
    faults = data.get("faults", {})
    options = data.get("options", {})
    if not isinstance(faults, dict) or not isinstance(options, dict):
        raise ScenarioError(f"{p}: [faults] and [options] must be tables")
    folders: dict[str, str | None] = {}
    for key in ("kb", "rules"):
        value = data.get(key)
        if value is not None and not isinstance(value, str):
            raise ScenarioError(f"{p}: '{key}' must be a folder (a string, relative to the scenario file)")
        folders[key] = None if value is None else str((p.parent / value).resolve())
        if value is not None and not Path(folders[key]).is_dir():  # type: ignore[arg-type]
            raise ScenarioError(f"{p}: '{key}' folder {value!r} does not exist")
    return Scenario(
        path=p,
        description=description,
        scene=scene,
        command=command,
        context=tuple(context),
        layer=layer,
        seeds=tuple(seeds),
        case=case,
        expect=expect,
        faults=faults,
        options=options,
        kb=folders["kb"],
        rules=folders["rules"],
    )


def discover(folder: str | Path) -> list[Path]:
    """All scenario files of a folder, in name order."""
    return sorted(Path(folder).glob("*.toml"))


def scenario_paths(args: Sequence[str | Path]) -> tuple[list[Path], list[str]]:
    """The scenario files that command-line arguments name: files as given, folders by their
    ``*.toml`` files (not their subfolders), in order and each once.

    :returns: (files to run, notes on what was skipped: files that are no scenario file, i.e.
        not ``*.toml``, such as a folder's README.md, and folders without scenario files)
    :raises ScenarioError: an argument that does not exist
    """
    files: list[Path] = []
    skipped: list[str] = []
    for arg in args:
        p = Path(arg)
        if p.is_dir():
            found = discover(p)
            if not found:
                skipped.append(f"{p}: a folder without scenario files (*.toml)")
            files.extend(found)
        elif p.is_file():
            if p.suffix == ".toml":
                files.append(p)
            else:
                skipped.append(f"{p}: not a scenario file (*.toml)")
        else:
            raise ScenarioError(f"{p}: no such scenario file or folder")
    return list(dict.fromkeys(files)), skipped


def find_case(folder: str | Path, case: int) -> Scenario:
    """The scenario file of paper case ``case`` (``caseN_*.toml``, its ``case`` key agreeing)."""
    hits = [load_scenario(p) for p in sorted(Path(folder).glob(f"case{case}_*.toml"))]
    hits = [s for s in hits if s.case == case]
    if not hits:
        raise ScenarioError(f"no scenario file for case {case} in {folder}")
    return hits[0]


def _subsequence(needle: Sequence[str], hay: Sequence[str]) -> bool:
    it = iter(hay)
    return all(any(h == n for h in it) for n in needle)


def _names(steps: Sequence[Any]) -> list[str]:
    out = []
    for s in steps:
        text = s["action"] if isinstance(s, Mapping) else str(s)
        out.append(_norm_atom(text).split("(")[0])
    return out


def _atoms(steps: Sequence[Any]) -> list[str]:
    return [_norm_atom(s["action"] if isinstance(s, Mapping) else s) for s in steps]


def check_expectations(expect: Mapping[str, Any], outcome: Mapping[str, Any]) -> list[str]:
    """Compare an outcome (the JSON of ``stamp run``/``plan``, plus ``status``/``message``) with ``[expect]``.

    Returns human-readable mismatches; an empty list means the scenario passed.
    """
    problems: list[str] = []

    def atoms_of(key: str) -> set[str]:
        return {_norm_atom(a) for a in outcome.get(key, [])}

    if "status" in expect and outcome.get("status") != expect["status"]:
        problems.append(f"status: expected {expect['status']!r}, got {outcome.get('status')!r} ({outcome.get('message', '')})")
    if "error_match" in expect and not re.search(expect["error_match"], str(outcome.get("message", ""))):
        problems.append(f"message {outcome.get('message', '')!r} does not match {expect['error_match']!r}")
    if "goal" in expect:
        want = {_norm_atom(a) for a in expect["goal"]}
        if atoms_of("goal") != want:
            problems.append(f"goal: expected {sorted(want)}, got {sorted(atoms_of('goal'))}")
    cons = atoms_of("constraints")
    if "constraints" in expect:
        want = {_norm_atom(a) for a in expect["constraints"]}
        if cons != want:
            problems.append(f"constraints: expected {sorted(want)}, got {sorted(cons)}")
    for a in expect.get("constraints_include", []):
        if _norm_atom(a) not in cons:
            problems.append(f"constraint {a} missing (got {sorted(cons)})")
    for a in expect.get("constraints_exclude", []):
        if _norm_atom(a) in cons:
            problems.append(f"constraint {a} must not appear")
    compound = outcome.get("compound_plan", [])
    if "compound_plan" in expect and _atoms(compound) != [_norm_atom(a) for a in expect["compound_plan"]]:
        problems.append(f"compound plan: expected {expect['compound_plan']}, got {_atoms(compound)}")
    if "compound_include" in expect and not _subsequence(list(expect["compound_include"]), _names(compound)):
        problems.append(f"compound plan {_names(compound)} lacks the subsequence {expect['compound_include']}")
    prims = outcome.get("primitive_plan", [])
    if "primitives" in expect and _names(prims) != list(expect["primitives"]):
        problems.append(f"primitives: expected {expect['primitives']}, got {_names(prims)}")
    if "primitives_include" in expect and not _subsequence(list(expect["primitives_include"]), _names(prims)):
        problems.append(f"primitive plan {_names(prims)} lacks the subsequence {expect['primitives_include']}")
    for name in expect.get("primitives_exclude", []):
        if name in _names(prims):
            problems.append(f"primitive {name} must not appear")
    if "executed_include" in expect and not _subsequence(list(expect["executed_include"]), _names(outcome.get("executed", []))):
        problems.append(f"executed actions {_names(outcome.get('executed', []))} lack the subsequence {expect['executed_include']}")
    if "transitions_include" in expect:
        states = [t["state"] if isinstance(t, Mapping) else str(t) for t in outcome.get("transitions", [])]
        if not _subsequence(list(expect["transitions_include"]), states):
            problems.append(f"transitions lack the subsequence {expect['transitions_include']}")
    if "success" in expect and bool(outcome.get("success")) != bool(expect["success"]):
        problems.append(f"success: expected {expect['success']}, got {outcome.get('success')} ({outcome.get('failure') or ''})")
    if "retries" in expect:
        bound = expect["retries"]
        got = int(outcome.get("retries", 0))
        if isinstance(bound, Mapping):
            if got < int(bound.get("min", 0)) or got > int(bound.get("max", 10**9)):
                problems.append(f"retries {got} outside {dict(bound)}")
        elif got != int(bound):
            problems.append(f"retries: expected {bound}, got {got}")
    metrics = outcome.get("metrics", {}) or {}
    for key, bound in (expect.get("metrics") or {}).items():
        if key not in metrics or metrics[key] is None:
            problems.append(f"metric {key} was not measured")
            continue
        value = float(metrics[key])
        if "max" in bound and value > float(bound["max"]):
            problems.append(f"metric {key} = {value:.4g} above its max {bound['max']}")
        if "min" in bound and value < float(bound["min"]):
            problems.append(f"metric {key} = {value:.4g} below its min {bound['min']}")
    return problems


def _plan_live(command: str, options: Any) -> dict[str, Any]:
    """A symbolic scenario: reasoning and task planning on live percepts of the built scene, with a ``status`` key."""
    from stamp.planner.app.runtime import live_percepts
    from stamp.planner.symbolic import plan_command

    out = plan_command(command, options.scene, options.context, percepts=lambda _scene: live_percepts(options),
                       kb=options.kb, rules=options.rules)
    out["status"] = "ok" if out["compound_plan"] or out.get("messages") == ["the goal holds already"] else out["status"]
    return out


def run_scenario_file(path: str, seed: int | None = None, *, kb: str | None = None, rules: str | None = None) -> dict[str, Any]:
    """Run one scenario file (one seed) and check it: ``{"name", "seed", "passed", "problems", "outcome"}``."""
    from stamp.planner.app.runtime import RunOptions, run_command

    sc = load_scenario(path)
    seeds = [seed] if seed is not None else list(sc.seeds)
    results = []
    for s in seeds:
        options = RunOptions(scene=sc.scene, context=sc.context, seed=s, kb=kb or sc.kb, rules=rules or sc.rules,
                             faults=dict(sc.faults), randomize=float(sc.options.get("randomize", 0.0)),
                             spread=str(sc.options.get("spread", "default")),
                             max_retries=int(sc.options.get("max_retries", 3)))
        try:
            outcome = _plan_live(sc.command, options) if sc.layer == "symbolic" else run_command(sc.command, options)
        except StampError as exc:
            outcome = {"status": type(exc).__name__, "message": str(exc), "success": False}
        problems = check_expectations(sc.expect, outcome)
        results.append({"name": sc.name, "seed": s, "passed": not problems, "problems": problems, "outcome": outcome})
    return {"name": sc.name, "passed": all(r["passed"] for r in results), "runs": results}
