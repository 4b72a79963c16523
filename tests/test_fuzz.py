"""Property-based tests: any input to the command parser, the context-atom input and the scenario
loader ends in an answer or a clear StampError, never an uncaught exception."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stamp.planner.app.scenario import load_scenario
from stamp.reasoner.errors import StampError
from stamp.reasoner.knowledge import KnowledgeManager

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
WORDS = ["give", "me", "a", "the", "cup", "coffee", "milk", "juice", "please", "some", "can", "i", "have", "mug",
         "unicorn", "", "?", ",", "bring", "I'd", "like", "tea", "glass", "!!", "fridge"]


@pytest.fixture(scope="module")
def km() -> KnowledgeManager:
    return KnowledgeManager()


@FUZZ
@given(st.one_of(st.text(max_size=60), st.lists(st.sampled_from(WORDS), max_size=8).map(" ".join)))
def test_command_parser_answers_or_explains(km: KnowledgeManager, text: str) -> None:
    try:
        requests = km.parse_command(text)
    except StampError as exc:
        assert str(exc)
    else:
        assert requests and all(r.startswith("request(") for r in requests)


ATOMISH = st.text(alphabet="abcXY_(),.:- 0123\"'%#{}", max_size=30)


@FUZZ
@given(st.lists(st.one_of(ATOMISH, st.sampled_from(["social_off", "respectful(obj_human)", "extendedHand(obj_human,right)"])), max_size=4))
def test_context_atoms_are_checked(km: KnowledgeManager, context: list[str]) -> None:
    try:
        atoms = km.check_context(context)
    except StampError as exc:
        assert str(exc)
    else:
        assert len(atoms) <= len(context)


KEYS = ["case", "description", "scene", "command", "context", "layer", "seeds", "expect", "faults", "bogus"]
VALUES = st.one_of(st.integers(-3, 9), st.text(max_size=8), st.lists(st.integers(0, 3), max_size=3),
                   st.lists(st.text(max_size=5), max_size=3), st.booleans())


def _toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return str(v)


@FUZZ
@given(st.one_of(
    st.text(max_size=200),
    st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=8).map(
        lambda d: "\n".join(f"{k} = {_toml_value(v)}" for k, v in d.items())),
))
def test_scenario_loader_answers_or_explains(text: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "fuzz.toml"
        try:
            p.write_text(text, encoding="utf-8")
        except UnicodeEncodeError:
            return
        try:
            sc = load_scenario(p)
        except StampError as exc:
            assert str(p) in str(exc)
        else:
            assert sc.scene and sc.command and sc.description
