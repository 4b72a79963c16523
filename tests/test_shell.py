"""The query shell (onecmd) and the knowledge subcommands of `stamp` (exit statuses)."""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import pytest

from stamp.planner.app.cli import main
from stamp.reasoner.knowledge import KnowledgeManager, read_facts
from stamp.reasoner.paths import rules_dir
from stamp.reasoner.shell import KnowledgeShell

FIXTURES = Path(__file__).parent / "fixtures" / "percepts"


def fixture(scene: str) -> list[str]:
    path = FIXTURES / f"{scene}.lp"
    return read_facts(path) if path.is_file() else []


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()


@pytest.fixture
def shell(km: KnowledgeManager) -> tuple[KnowledgeShell, io.StringIO]:
    out = io.StringIO()
    return KnowledgeShell(km, "drinks_table", fixture, stdin=io.StringIO(), stdout=out), out


def run(sh: tuple[KnowledgeShell, io.StringIO], line: str) -> str:
    shell, out = sh
    out.seek(0)
    out.truncate()
    shell.onecmd(line)
    return out.getvalue()


def test_sparql_with_predefined_prefixes(shell: tuple[KnowledgeShell, io.StringIO]) -> None:
    text = run(shell, "sparql SELECT ?c WHERE { ?c rdfs:subClassOf stamp:Cup }")
    assert "stamp:Mug" in text and "stamp:Glass" in text
    assert "stamp:ColdDrink" in run(shell, "SELECT ?c WHERE { ?c rdfs:subClassOf stamp:Drink }")


def test_bad_sparql_gives_position_and_shell_goes_on(shell: tuple[KnowledgeShell, io.StringIO]) -> None:
    text = run(shell, "sparql SELECT ?c WHERE { ?c rdfs:subClassOf stamp:Cup ")
    assert text.startswith("error: SPARQL syntax error at line 1, column")
    assert "stamp:Mug" in run(shell, "sparql SELECT ?c WHERE { ?c rdfs:subClassOf stamp:Cup }")


def test_infer_ask_and_why(shell: tuple[KnowledgeShell, io.StringIO]) -> None:
    text = run(shell, "infer Give me a juice")
    assert "inContGeneric(obj_cup,obj_juice)" in text and "constraint(pour_object,target_object,obj_glass)" in text
    table = run(shell, "ask inWorkspace(O,H)")
    assert table.splitlines()[0].split() == ["O", "H"] and ["obj_juice", "left_hand"] in [r.split() for r in table.splitlines()]
    assert run(shell, "ask goal(inContGeneric(obj_cup,obj_juice))").strip() == "yes"
    assert run(shell, "ask graspedBy(H,O)").strip() == "(no answers)"
    assert run(shell, 'ask label(C,"fridge")').split()[-1] == "refrigerator"  # every ontology fact is queryable
    assert "column" in run(shell, "ask graspedBy(H,")
    why = run(shell, "why constraint(pour_object,target_object,obj_glass)")
    assert "social.lp:" in why and "pour_target(obj_juice,obj_glass)" in why


def test_listing_commands(shell: tuple[KnowledgeShell, io.StringIO]) -> None:
    assert set(run(shell, "classes cup").split()) == {"mug", "glass", "tumbler"}
    assert "obj_coffee" in run(shell, "individuals hot_drink").split()
    aff = run(shell, "affordances obj_mug")
    assert "grasp" in aff and "aff_mug_handle" in aff and "box(aff_mug_handle," in aff
    assert "isa(obj_mug,mug)" in run(shell, "facts obj_mug").split()
    assert run(shell, "facts obj_unicorn").startswith("error: no individual 'obj_unicorn'")
    assert "PREFIX stamp:" in run(shell, "prefixes")
    assert "unknown command" in run(shell, "frobnicate")
    assert "scene drinks_table" in run(shell, "scene")
    sh, _ = shell
    assert "obj_coffee" in sh.completedefault("obj_co", "facts obj_co", 6, 12)


def test_cmdloop_reads_a_script(km: KnowledgeManager) -> None:
    out = io.StringIO()
    script = io.StringIO("classes hot_drink\nsparql SELECT ?x WHERE {\nindividuals cup\nquit\n")
    KnowledgeShell(km, "drinks_table", fixture, stdin=script, stdout=out).cmdloop()
    text = out.getvalue()
    assert "coffee" in text and "tea" in text and "error: SPARQL syntax error" in text and "obj_glass" in text


def test_context_and_reload_after_edit(km: KnowledgeManager, tmp_path: Path) -> None:
    rules = tmp_path / "rules"
    shutil.copytree(rules_dir(), rules)
    mine = KnowledgeManager(rules_dir=rules)
    out = io.StringIO()
    sh = KnowledgeShell(mine, "cup_table", fixture, stdin=io.StringIO(), stdout=out)
    sh.onecmd("context respectful(obj_human)")
    sh.onecmd("infer Give me a cup")
    assert "dual_arm" in out.getvalue()
    social = rules / "social.lp"
    social.write_text(social.read_text().replace("robot_group, dual_arm", "robot_group, both_arms_slowly"))
    out.truncate(0)
    sh.onecmd("reload")
    sh.onecmd("infer Give me a cup")
    assert "both_arms_slowly" in out.getvalue() and "dual_arm" not in out.getvalue()
    out.truncate(0)
    sh.onecmd("context extendedHand(obj_human,")
    assert "error: context fact" in out.getvalue()
    assert sh.onecmd("quit") is True


def test_cli_exit_statuses(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["rules", "check"]) == 0
    assert main(["query", "--scene", "cup_table", "SELECT ?c WHERE { ?c rdfs:subClassOf stamp:Cup }"]) == 0
    assert "stamp:Mug" in capsys.readouterr().out
    assert main(["query", "SELECT ?c WHERE {"]) == 2
    assert "SPARQL syntax error" in capsys.readouterr().err
    assert main(["ask", "--scene", "drinks_table", "--command", "Give me a coffee", "suitable(D,C)"]) == 0
    assert "obj_coffee  obj_mug" in capsys.readouterr().out
    assert main(["ask", "--command", "Give me a unicorn", "goal(G)"]) == 2
    assert "unknown word 'unicorn'" in capsys.readouterr().err
    assert main(["ask", "--scene", "drinks_table", "--command", "Give me a tea", "goal(G)"]) == 1
    assert "nothing in scene 'drinks_table' is a tea" in capsys.readouterr().err
    rules = tmp_path / "rules"
    shutil.copytree(rules_dir(), rules)
    (rules / "states.lp").write_text((rules / "states.lp").read_text() + "\nbroken(\n")
    assert main(["rules", "check", "--rules", str(rules)]) == 2
    assert "states.lp:" in capsys.readouterr().out
    assert main(["ask", "--rules", str(rules), "goal(G)"]) == 2
    assert "states.lp:" in capsys.readouterr().err


def test_bench_reasoning_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    out = tmp_path / "bench.json"
    assert main(["bench", "reasoning", "--trials", "2", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["kind"] == "reasoning" and [r["case"] for r in data["per_case"]] == list(range(1, 9))
    assert all(r["trials"] == 2 and r["median_s"] > 0 for r in data["per_case"])
    assert set(data["ontology_load_s"]) == {"cup_table", "drinks_table", "kitchen_fridge"}
