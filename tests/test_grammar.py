"""The command grammar (stamp.reasoner.grammar): everyday phrasings, adjectives, places, refusals."""

from __future__ import annotations

from pathlib import Path

import pytest

from stamp.reasoner.command import Lexicon
from stamp.reasoner.grammar import parse, understand
from stamp.reasoner.errors import CommandError, GoalError
from stamp.reasoner.kb import parse_files
from stamp.reasoner.knowledge import KnowledgeManager
from stamp.reasoner.paths import kb_dir
from stamp.reasoner.words import forms, harmless, suggest


@pytest.fixture(scope="module")
def lexicon() -> Lexicon:
    return Lexicon.from_graph(parse_files([kb_dir() / "stamp.ttl"]))


@pytest.mark.parametrize(
    "text, facts",
    [
        # word forms: plurals and verb forms match the ontology's base-form labels
        ("Bring me the cups", ["request(give,cup)"]),
        ("Would you mind bringing me the mug?", ["request(give,mug)"]),
        ("Could I have the juice boxes?", ["request(give,juice_box)"]),
        # measures are function words: the drink is asked for
        ("Can I have a mug of coffee?", ["request(give,coffee)"]),
        ("A carton of milk, please", ["request(give,milk)"]),
        # adjectives: before the noun, after it, alone, and a label that is longer than the adjective
        ("Could you bring me a hot coffee?", ["request(give,coffee)", "request_kind(coffee,hot_drink)"]),
        ("Something cold, please", ["request(give,object)", "request_kind(object,cold_drink)"]),
        ("Give me the hot one", ["request(give,hot_drink)"]),
        ("I'd like a cold drink", ["request(give,cold_drink)"]),
        # a conjunction ends a phrase: the adjective does not reach the noun after it
        ("Something cold and a coffee", ["request(give,object)", "request_kind(object,cold_drink)", "request(give,coffee)"]),
        ("I'd like the hot one and the cold one", ["request(give,hot_drink)", "request(give,cold_drink)"]),
        # places: after the thing, before it, "from" as either relation, and "in" as one
        ("Get me the milk out of the fridge", ["request(give,milk)", "request_place(milk,locatedIn,refrigerator)"]),
        ("From the fridge, get me the milk",
         ["request(give,milk)", "request_place(milk,locatedIn,refrigerator)", "request_place(milk,locatedOn,refrigerator)"]),
        ("Bring me the cup on the table", ["request(give,cup)", "request_place(cup,locatedOn,table)"]),
        ("the hot one from the table",
         ["request(give,hot_drink)", "request_place(hot_drink,locatedIn,table)", "request_place(hot_drink,locatedOn,table)"]),
        # a noun before another without a preposition is still a thing asked for (as before)
        ("Could you fetch me the fridge milk carton", ["request(give,refrigerator)", "request(give,milk_carton)"]),
    ],
)
def test_phrases(lexicon: Lexicon, text: str, facts: list[str]) -> None:
    assert parse(lexicon, text) == facts


def test_adverbs_are_left_out_and_reported(lexicon: Lexicon) -> None:
    u = understand(lexicon, "Could you quickly pour me some coffee, possibly?")
    assert u.facts() == ["request(give,coffee)"]
    assert u.ignored == ("quickly", "possibly")


@pytest.mark.parametrize(
    "text, match",
    [
        ("Give me a cofee", r"unknown word 'cofee'.*did you mean 'coffee'\?.*knows: .*coffee"),
        ("Bring me the mlik", r"did you mean 'milk'"),  # a swap of two letters is one edit
        ("Get me the milk from the frige", r"did you mean 'fridge'"),
        ("Give me a unicorn", r"unknown word 'unicorn' in 'Give me a unicorn'; the robot knows"),  # nothing near
        ("Give me the big cup", r"unknown word 'big'"),  # an adjective the ontology lacks could narrow: not ignored
        ("Get me a cofee and a mlik", r"unknown words 'cofee', 'mlik'.*'coffee' for 'cofee', 'milk' for 'mlik'"),
        ("Don't bring me a coffee", r"says what not to do \(\"don't\"\)"),
        ("Give me a coffee without milk", r"says what not to do \('without'\)"),
        ("Please do not pour me a juice", r"says what not to do \('do not'\)"),
        ("Bring me a juice instead", r"changes the request in a way the robot cannot carry out \('instead'\)"),
        ("Could you pour me a coffee twice?", r"cannot carry out \('twice'\)"),  # an adverb, yet not a filler
        ("Get me the milk from there", r"'from' in .* is not followed by a place"),
        ("Get me the milk from the cold fridge", r"'cold' .* describes the place 'fridge'"),
        ("Thanks!", r"names nothing the robot can bring"),
    ],
)
def test_refusals(lexicon: Lexicon, text: str, match: str) -> None:
    with pytest.raises(CommandError, match=match):
        parse(lexicon, text)


def test_word_library_wrappers() -> None:
    assert {"cup", "cups"} <= forms("cups") and "bring" in forms("brought")
    assert harmless("quickly") and not harmless("unicorn") and not harmless("big") and not harmless("xyzzy")
    assert suggest("juise", ["juice", "milk"]) == "juice" and suggest("unicorn", ["juice", "milk"]) is None


def test_new_adjective_and_preposition_need_no_python(tmp_path: Path) -> None:
    # Words are data: an adjective and a preposition added to a copy of the ontology are understood.
    text = (kb_dir() / "stamp.ttl").read_text(encoding="utf-8")
    text = text.replace('stamp:adjective "hot"@en,', 'stamp:adjective "piping"@en, "hot"@en,')
    text = text.replace('skos:altLabel "in"@en,', 'skos:altLabel "within"@en, "in"@en,')
    (tmp_path / "stamp.ttl").write_text(text, encoding="utf-8")
    lx = Lexicon.from_graph(parse_files([tmp_path / "stamp.ttl"]))
    assert parse(lx, "a piping coffee within the fridge") == [
        "request(give,coffee)", "request_kind(coffee,hot_drink)", "request_place(coffee,locatedIn,refrigerator)"]


TWO_JUICES = """@prefix stamp: <https://w3id.org/stamp/onto#> .
@prefix owl:   <http://www.w3.org/2002/07/owl#> .
stamp:robot stamp:posX 0.0 ; stamp:posY 0.0 ; stamp:yaw 0.0 .
stamp:obj_table a owl:NamedIndividual, stamp:Table ; stamp:posX 0.8 ; stamp:posY 0.0 ; stamp:posZ 0.0 .
stamp:obj_fridge a owl:NamedIndividual, stamp:Refrigerator ; stamp:posX 2.4 ; stamp:posY 1.2 ; stamp:posZ 0.0 ;
    stamp:doorAngle 0.0 .
stamp:obj_juice_near a owl:NamedIndividual, stamp:Juice, stamp:JuiceBox ; stamp:locatedOn stamp:obj_table ;
    stamp:posX 0.6 ; stamp:posY 0.0 ; stamp:posZ 0.73 .
stamp:obj_juice_cold a owl:NamedIndividual, stamp:Juice, stamp:JuiceBox ; stamp:locatedIn stamp:obj_fridge ;
    stamp:posX 2.4 ; stamp:posY 1.2 ; stamp:posZ 0.9 .
stamp:obj_human a owl:NamedIndividual, stamp:Person ; stamp:posX -1.0 ; stamp:posY 0.5 ; stamp:posZ 0.0 .
"""


@pytest.fixture(scope="module")
def two_juices(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeManager:
    import shutil

    kb = tmp_path_factory.mktemp("kb") / "kb"
    shutil.copytree(kb_dir(), kb)
    (kb / "scenes" / "two_juices.ttl").write_text(TWO_JUICES, encoding="utf-8")
    return KnowledgeManager(kb_dir=kb)


@pytest.mark.parametrize(
    "text, goal",
    [
        ("Give me a juice", "graspedBy(obj_human,obj_juice_near)"),  # the nearer one
        ("Give me the juice from the fridge", "graspedBy(obj_human,obj_juice_cold)"),  # the place narrows
        ("Could you get me the juice in the fridge?", "graspedBy(obj_human,obj_juice_cold)"),
        ("The juice on the table, please", "graspedBy(obj_human,obj_juice_near)"),
        ("Something from the fridge", "graspedBy(obj_human,obj_juice_cold)"),
    ],
)
def test_a_place_narrows_which_individual_is_meant(two_juices: KnowledgeManager, text: str, goal: str) -> None:
    inf = two_juices.infer(text, "two_juices", [])
    assert inf.goal == (goal,)


def test_the_thing_stays_meant_once_carried_away_from_the_place(two_juices: KnowledgeManager) -> None:
    # The goal is inferred again after every action: the juice the robot holds (seen at the robot,
    # out of the fridge) is still the juice "from the fridge", by where the scene puts it.
    carried = ["base(0,0,0)", "pose(obj_juice_cold,300,-200,900,0,0,0)", "rpose(obj_juice_cold,300,-200,900,0)"]
    inf = two_juices.infer("Give me the juice from the fridge", "two_juices", carried)
    assert "in(obj_juice_cold,obj_fridge)" not in inf.states
    assert inf.goal == ("graspedBy(obj_human,obj_juice_cold)",)


def test_nothing_at_the_place_is_said(two_juices: KnowledgeManager) -> None:
    with pytest.raises(GoalError, match="no juice in scene 'two_juices' is located on a refrigerator"):
        two_juices.infer("the juice on the fridge", "two_juices", [])
    with pytest.raises(GoalError, match="no juice in scene 'two_juices' is a hot drink"):
        two_juices.infer("a hot juice", "two_juices", [])
