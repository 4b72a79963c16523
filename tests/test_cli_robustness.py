"""Bad input through the command line: a clear message, the documented exit status, no traceback."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from stamp.planner.app.cli import main
from stamp.reasoner.paths import kb_dir, rules_dir


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


@pytest.fixture()
def rules_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "rules"
    shutil.copytree(rules_dir(), dst)
    return dst


@pytest.fixture()
def kb_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "kb"
    shutil.copytree(kb_dir(), dst)
    return dst


def test_empty_command(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "plan", "", "--scene", "cup_table")
    assert code == 2 and "error" in err


def test_unknown_words_name_what_the_robot_knows(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "run", "Give me a unicorn", "--quiet")
    assert code == 2 and "unicorn" in err and "cup" in err


def test_request_for_something_not_in_the_scene_ends_in_standby(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "plan", "Give me a milk", "--scene", "cup_table")
    assert code == 1 and "milk" in err


def test_unknown_scene(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "run", "Give me a cup", "--scene", "garage", "--quiet")
    assert code == 2 and "garage" in err and "cup_table" in err


def test_context_atom_that_is_not_asp(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "run", "Give me a cup", "--context", "extendedHand(obj_human,", "--quiet")
    assert code == 2 and "extendedHand(obj_human," in err


def test_rule_syntax_error_reports_file_and_line(capsys: pytest.CaptureFixture[str], rules_copy: Path) -> None:
    social = rules_copy / "social.lp"
    lines = social.read_text().splitlines()
    lines.insert(9, "constraint(oops :- .")
    social.write_text("\n".join(lines) + "\n")
    code, _, err = run(capsys, "plan", "Give me a cup", "--scene", "cup_table", "--rules", str(rules_copy))
    assert code == 2 and "social.lp:10:" in err


def test_unsatisfiable_rule_edit_names_the_files(capsys: pytest.CaptureFixture[str], rules_copy: Path) -> None:
    with (rules_copy / "goals.lp").open("a") as fh:
        fh.write("\n:- goal(G).\n")
    code, _, err = run(capsys, "plan", "Give me a cup", "--scene", "cup_table", "--rules", str(rules_copy))
    assert code == 2 and "goals.lp" in err


def test_rules_dir_missing_a_required_file(capsys: pytest.CaptureFixture[str], rules_copy: Path) -> None:
    (rules_copy / "states.lp").unlink()
    code, _, err = run(capsys, "plan", "Give me a cup", "--scene", "cup_table", "--rules", str(rules_copy))
    assert code == 2 and "states.lp" in err


def test_malformed_action_file_is_caught_by_rules_check(capsys: pytest.CaptureFixture[str], rules_copy: Path) -> None:
    acts = rules_copy / "actions.lp"
    acts.write_text(acts.read_text() + "\npre(A, floating(H)) :- action(A, open_hand), A = open_hand(H).\n")
    code, out, _ = run(capsys, "rules", "check", "--rules", str(rules_copy))
    assert code == 2 and "actions.lp:" in out and "floating" in out


def test_malformed_scene_file(capsys: pytest.CaptureFixture[str], kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    scene.write_text(scene.read_text() + "\nstamp:obj_cup stamp:posX .\n")
    code, _, err = run(capsys, "plan", "Give me a cup", "--scene", "cup_table", "--kb", str(kb_copy))
    assert code == 2 and "cup_table.ttl" in err


def test_inconsistent_ontology_is_reported_by_kb_check(capsys: pytest.CaptureFixture[str], kb_copy: Path) -> None:
    scene = kb_copy / "scenes" / "cup_table.ttl"
    scene.write_text(scene.read_text() + "\nstamp:obj_cup a stamp:Person .\n")
    code, out, err = run(capsys, "kb", "check", "--kb", str(kb_copy))
    assert code == 2 and "inconsistent ontology" in out and "cup_table.ttl" in out


def test_bad_sparql_gets_its_position(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "query", "SELECT ?x WHERE { ?x a }")
    assert code == 2 and "col" in err.lower()


def test_failure_then_success_in_the_same_process() -> None:
    from stamp.planner.app.runtime import RunOptions, run_command

    bad = run_command("Give me a milk", RunOptions(scene="cup_table"))
    assert not bad["success"] and bad["status"] == "no_goal" and "milk" in bad["failure"]
    assert bad["transitions"][-1]["state"] == "Standby"
    good = run_command("Give me a juice", RunOptions(scene="drinks_table"))
    assert good["success"], good["failure"]
