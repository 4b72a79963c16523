"""Command understanding from the ontology's words (stamp.reasoner.command)."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.reasoner.command import Lexicon, tokenize
from stamp.reasoner.grammar import parse
from stamp.reasoner.errors import CommandError
from stamp.reasoner.kb import parse_files
from stamp.reasoner.paths import kb_dir


@pytest.fixture(scope="module")
def lexicon() -> Lexicon:
    return Lexicon.from_graph(parse_files([kb_dir() / "stamp.ttl"]))


@pytest.mark.parametrize(
    "text, expected",
    [
        ("Give me a cup", ["request(give,cup)"]),
        ("Give me a coffee", ["request(give,coffee)"]),
        ("Give me a juice", ["request(give,juice)"]),
        ("Give me a milk", ["request(give,milk)"]),
        ("Bring me a coffee, please", ["request(give,coffee)"]),
        ("Can I have the milk?", ["request(give,milk)"]),
        ("I'd like some juice", ["request(give,juice)"]),
        ("I\u2019d like some juice", ["request(give,juice)"]),
        ("A cup of coffee, please", ["request(give,coffee)"]),
        ("Could you fetch me the fridge milk carton", ["request(give,refrigerator)", "request(give,milk_carton)"]),
        ("give me a mug and a glass of water", ["request(give,mug)", "request(give,water)"]),
    ],
)
def test_paraphrases(lexicon: Lexicon, text: str, expected: list[str]) -> None:
    assert parse(lexicon, text) == expected


def test_unknown_word_names_what_the_robot_knows(lexicon: Lexicon) -> None:
    with pytest.raises(CommandError, match=r"unknown word 'unicorn'.*knows: .*coffee.*cup.*give"):
        parse(lexicon, "Give me a unicorn")


def test_empty_and_meaningless_commands(lexicon: Lexicon) -> None:
    with pytest.raises(CommandError, match="empty command"):
        parse(lexicon, "  ?! ")
    with pytest.raises(CommandError, match="names nothing the robot can bring"):
        parse(lexicon, "give me please")


def test_words_come_from_the_ontology(tmp_path: Path) -> None:
    # A new altLabel in a copied ontology is understood without any Python change.
    text = (kb_dir() / "stamp.ttl").read_text(encoding="utf-8")
    text = text.replace('rdfs:label "mug"@en ;', 'rdfs:label "mug"@en ; skos:altLabel "beaker"@en ;')
    (tmp_path / "stamp.ttl").write_text(text, encoding="utf-8")
    lx = Lexicon.from_graph(parse_files([tmp_path / "stamp.ttl"]))
    assert parse(lx, "Bring me the beaker") == ["request(give,mug)"]


def test_tokenize() -> None:
    assert tokenize("Can I have the milk?") == ["can", "i", "have", "the", "milk"]
