"""The command corpus (tests/commands/corpus.toml): every phrasing gives its goal or its refusal.

Each phrasing is its own test (id = scene and words); `stamp bench commands` runs the same file
and prints the accuracy and the misses.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stamp.planner.app.cli import main
from stamp.planner.app.cli_commands import CORPUS, Phrasing, check_phrasing, load_corpus
from stamp.planner.app.data import fixture_percepts_or_none as fixture_percepts
from stamp.reasoner.errors import ScenarioError
from stamp.reasoner.knowledge import KnowledgeManager

PHRASINGS = load_corpus(CORPUS)


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()


def test_corpus_size() -> None:
    refusals = [p for p in PHRASINGS if p.error]
    assert len(PHRASINGS) >= 150 and len(refusals) >= 20
    assert {p.error for p in refusals} == {"CommandError", "GoalError"}
    assert {p.scene for p in PHRASINGS} == {"cup_table", "drinks_table", "kitchen_fridge"}
    assert any(p.requests and any("request_place" in r for r in p.requests) for p in PHRASINGS)
    assert any(p.requests and any("request_kind" in r for r in p.requests) for p in PHRASINGS)


@pytest.mark.parametrize("ph", PHRASINGS, ids=[f"{p.scene}:{p.text}" for p in PHRASINGS])
def test_phrasing(km: KnowledgeManager, ph: Phrasing) -> None:
    row = check_phrasing(km, ph, fixture_percepts(ph.scene))
    assert row["ok"], f"{row['problem']}: expected {row['expected']}, got {row['got']}"


def test_bench_commands_prints_accuracy_and_misses(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    corpus = tmp_path / "corpus.toml"
    corpus.write_text(
        '[[group]]\nscene = "cup_table"\ngoal = ["graspedBy(obj_human,obj_cup)"]\nphrasings = ["Pass me the mug", "Give me a milk"]\n'
        '[[group]]\nscene = "cup_table"\nerror = "CommandError"\nmatch = "unicorn"\nphrasings = ["A unicorn, please"]\n',
        encoding="utf-8")
    out = tmp_path / "bench.json"
    assert main(["bench", "commands", "--corpus", str(corpus), "--json", str(out)]) == 1  # a miss
    text = capsys.readouterr().out
    assert "accuracy 66.7% (2/3)" in text and "MISS [cup_table] 'Give me a milk': refused" in text
    d = json.loads(out.read_text())
    assert d["kind"] == "commands" and d["phrasings"] == 3 and d["passed"] == 2 and d["refusals"] == 1
    assert [m["text"] for m in d["misses"]] == ["Give me a milk"] and "GoalError" in d["misses"][0]["got"]
    assert len(d["per_case"]) == 3 and {"machine", "accuracy", "median_s"} <= set(d)


def test_malformed_corpus_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "corpus.toml"
    bad.write_text('[[group]]\nscene = "cup_table"\nphrasings = ["Give me a cup"]\n', encoding="utf-8")
    with pytest.raises(ScenarioError, match="group 1: give either 'goal' or 'error'"):
        load_corpus(bad)
    bad.write_text('[[group]]\nscene = cup_table\n', encoding="utf-8")
    assert main(["bench", "commands", "--corpus", str(bad)]) == 2
    assert "corpus.toml:2:9: not valid TOML" in capsys.readouterr().err
