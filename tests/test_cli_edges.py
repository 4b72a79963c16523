"""Rough edges of the command line (issue 15), each with its test: no PyBullet banner, Turtle and
TOML errors that quote the line, `kb check` naming what clashes, `why` saying it needs a command,
`scenario` taking folders and skipping what is no scenario, a closed pipe."""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from stamp.planner.app.cli import main
from stamp.planner.app.scenario import load_scenario, scenario_paths
from stamp.reasoner.errors import ScenarioError
from stamp.reasoner.kb import disjoint_clashes, java_available, kb_files, parse_files
from stamp.reasoner.knowledge import KnowledgeManager
from stamp.reasoner.paths import kb_dir
from stamp.reasoner.shell import KnowledgeShell

SCENARIOS = Path(__file__).parent / "scenarios"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


@pytest.fixture()
def kb_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "kb"
    shutil.copytree(kb_dir(), dst)
    return dst


# -- the banner --------------------------------------------------------------------------------
@pytest.mark.sim
def test_importing_the_simulator_prints_no_banner() -> None:
    code = "import stamp.sim.bullet, sys; sys.stdout.write('ready\\n')"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout == "ready\n" and "build time" not in res.stderr


@pytest.mark.sim
def test_a_command_that_builds_the_scene_prints_no_banner() -> None:
    res = subprocess.run([sys.executable, "-m", "stamp.planner.app.cli", "plan", "Could you pass me the mug?"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "build time" not in res.stdout + res.stderr
    assert res.stdout.splitlines()[-1].startswith("timings:")  # nothing glued to the last line


# -- Turtle and TOML errors quote the line -------------------------------------------------------
def test_turtle_error_quotes_the_line_and_what_was_found(capsys: pytest.CaptureFixture[str], kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    lines = scene.read_text().splitlines() + ["stamp:obj_cup stamp:posX ."]
    scene.write_text("\n".join(lines) + "\n")
    code, _, err = run(capsys, "plan", "Give me a cup", "--kb", str(kb_copy), "--percepts", "fixture")
    assert code == 2
    assert f"cup_table.ttl:{len(lines)}: bad Turtle syntax (objectList expected): found '.' in line {len(lines)}:" \
           " stamp:obj_cup stamp:posX ." in err


def test_turtle_error_at_the_end_of_the_file(kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    scene.write_text(scene.read_text() + "stamp:obj_cup stamp:posX 0.1\n")
    with pytest.raises(Exception, match=r"found the end of the file after line \d+: stamp:obj_cup stamp:posX 0.1"):
        parse_files([scene])


def test_toml_error_quotes_the_line_and_what_was_found(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('description = "x"\nscene = cup_table\ncommand = "Give me a cup"\n', encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"bad\.toml:2:9: not valid TOML: Invalid value: found 'cup_table' in line 2: scene = cup_table"):
        load_scenario(bad)
    bad.write_text('description = "x"\ncontext = ["a",\n', encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"bad\.toml:2: not valid TOML: .*found the end of the file after line 2: context = \[\"a\","):
        load_scenario(bad)


# -- kb check names the clash --------------------------------------------------------------------
def test_disjoint_classes_of_one_individual_are_named(kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    scene.write_text(scene.read_text() + "\nstamp:obj_cup a stamp:Person .\nstamp:obj_cup stamp:hasAffordance stamp:obj_table .\n")
    clashes = disjoint_clashes(parse_files(kb_files(kb_copy, "cup_table")))
    assert "obj_cup has class Person (asserted, Person < Agent) and class Mug (asserted, Mug < Cup < Container < Object)," \
           " but Agent and Object are disjoint" in clashes
    assert any(c.startswith("obj_table has class Affordance (is the stamp:hasAffordance of obj_cup, whose range is Affordance)")
               for c in clashes)
    assert disjoint_clashes(parse_files(kb_files(kb_dir(), "kitchen_fridge"))) == []


@pytest.mark.skipif(not java_available(), reason="HermiT needs Java")
def test_kb_check_on_an_inconsistent_ontology_names_individual_and_classes(capsys: pytest.CaptureFixture[str],
                                                                           kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    scene.write_text(scene.read_text() + "\nstamp:obj_cup a stamp:Person .\n")
    code, out, _ = run(capsys, "kb", "check", "--kb", str(kb_copy), "--scene", "cup_table")
    assert code == 2
    line = next(x for x in out.splitlines() if "inconsistent ontology" in x)
    assert "obj_cup has class Person" in line and "class Mug" in line and "Agent and Object are disjoint" in line
    assert not line.rstrip().endswith(":")


# -- why says what it needs ----------------------------------------------------------------------
@pytest.mark.parametrize("atom", ["constraint(pour_object,target_object,obj_mug)", "goal(inContGeneric(obj_cup,obj_coffee))"])
def test_why_without_a_command_says_it_needs_one(capsys: pytest.CaptureFixture[str], atom: str) -> None:
    code, _, err = run(capsys, "why", atom, "--scene", "drinks_table")
    assert code == 2 and "depends on what a command asks for" in err and "--command" in err and "request" in err
    code, out, _ = run(capsys, "why", atom, "--scene", "drinks_table", "--command", "Give me a coffee")
    assert code == 0 and f"{atom} holds because:" in out


def test_why_of_a_state_needs_no_command(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "why", "on(obj_cup,obj_table)")
    assert code == 0 and "holds because" in out
    code, out, _ = run(capsys, "why", "graspedBy(obj_human,obj_cup)")  # a state that does not hold: said so
    assert code == 0 and "does not hold" in out


def test_shell_why_before_infer_says_what_to_do() -> None:
    out = io.StringIO()
    shell = KnowledgeShell(KnowledgeManager(), "drinks_table", lambda _s: [], stdin=io.StringIO(), stdout=out)
    shell.onecmd("why goal(inContGeneric(obj_cup,obj_coffee))")
    assert "error:" in out.getvalue() and "infer CMD" in out.getvalue()


# -- scenario takes folders and skips what is no scenario -----------------------------------------
def test_scenario_paths_take_folders_and_skip_other_files(tmp_path: Path) -> None:
    for name in ("error_unknown_word.toml", "error_not_in_scene.toml", "README.md"):
        shutil.copy(SCENARIOS / name, tmp_path / name)
    (tmp_path / "sub").mkdir()
    files, skipped = scenario_paths([tmp_path])
    assert [f.name for f in files] == ["error_not_in_scene.toml", "error_unknown_word.toml"] and skipped == []
    files, skipped = scenario_paths(sorted(tmp_path.iterdir()))  # what `stamp scenario DIR/*` passes
    assert [f.name for f in files] == ["error_not_in_scene.toml", "error_unknown_word.toml"]
    assert skipped == [f"{tmp_path / 'README.md'}: not a scenario file (*.toml)",
                       f"{tmp_path / 'sub'}: a folder without scenario files (*.toml)"]
    with pytest.raises(ScenarioError, match="no such scenario file or folder"):
        scenario_paths([tmp_path / "missing.toml"])


def test_stamp_scenario_on_a_folder_with_a_readme(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    for name in ("error_unknown_word.toml", "README.md"):
        shutil.copy(SCENARIOS / name, tmp_path / name)
    code, out, err = run(capsys, "scenario", str(tmp_path / "README.md"), str(tmp_path))
    assert code == 0 and "1 passed, 0 failed" in out and "skipped" in err and "README.md" in err
    code, _, err = run(capsys, "scenario", str(tmp_path / "README.md"))
    assert code == 2 and "no scenario files" in err


# -- a closed pipe -----------------------------------------------------------------------------
def test_a_closed_pipe_is_no_error(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    import stamp.planner.app.cli_knowledge as ck

    def closed(_args: object) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(ck, "_cmd_query", closed)
    code, out, err = run(capsys, "query", "SELECT ?x WHERE { ?x a ?y }")
    assert code == 0 and err == ""
