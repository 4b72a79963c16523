"""English word forms and near spellings, from libraries (the only importer of lemminflect and rapidfuzz).

The command grammar (:mod:`stamp.reasoner.grammar`) splits a command into words (:func:`tokenize`) and matches a command's words against the ontology's
labels.  Two things it needs are general English, not knowledge of the robot's world, and come
from well-kept libraries rather than word lists of ours:

- the base forms of a word ("cups" -> "cup", "brought" -> "bring") and the word classes English
  gives it (lemminflect's dictionary, by universal POS tag: NOUN, VERB, ADJ, ADV, AUX, PROPN);
- the label nearest to a misspelt word, for a "did you mean" (rapidfuzz's Damerau-Levenshtein).

lemminflect reads its dictionary on first use (about half a second): :func:`prepare` does that
up front, so the first request of a process is not the one that pays.
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Iterable

Phrase = tuple[str, ...]
_TOKEN = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")

# A word lemminflect knows only in these classes cannot name a thing, an action or a kind:
# it is an adverb of manner, time or degree ("quickly", "possibly", "really").
HARMLESS_CLASSES = frozenset({"ADV"})
# How close a label must be to a misspelt word to be suggested: rapidfuzz's normalised
# Damerau-Levenshtein similarity (1 - edits / longer length; a swap of two letters is one edit,
# so "mlik" is nearer "milk" than "like"): one edit in four letters, two in seven.
SUGGEST_CUTOFF = 0.7


def tokenize(text: str) -> list[str]:
    """Lower-case words, apostrophes kept inside words ("I'd" -> "i'd"), punctuation dropped."""
    return _TOKEN.findall(text.lower().replace("\u2019", "'"))


def prepare() -> None:
    """Load lemminflect's dictionary now (otherwise the first lemma look-up loads it)."""
    _lemmas("cups")


@lru_cache(maxsize=4096)
def _lemmas(word: str) -> dict[str, tuple[str, ...]]:
    from lemminflect import getAllLemmas

    if not word.isascii() or not word.isalpha():
        return {}  # lemminflect knows letters only: digits, apostrophes and other scripts are nobody's lemma
    return dict(getAllLemmas(word))


def forms(word: str) -> frozenset[str]:
    """The word itself and its base forms in every word class ("glasses" -> glasses, glass)."""
    out = {word}
    for lemmas in _lemmas(word).values():
        out.update(lemmas)
    return frozenset(out)


def word_classes(word: str) -> frozenset[str]:
    """The universal POS tags English gives the word (empty when lemminflect does not know it)."""
    return frozenset(_lemmas(word))


def harmless(word: str) -> bool:
    """Whether a word the ontology does not know can be left out without changing a request.

    True only for words English knows, and knows as nothing but an adverb ("quickly", "possibly").
    A word that may be a noun, verb or adjective could name a thing, an action or a kind, and an
    unknown word may be a misspelling: neither is harmless.
    """
    classes = word_classes(word)
    return bool(classes) and classes <= HARMLESS_CLASSES


def suggest(word: str, choices: Iterable[str], cutoff: float = SUGGEST_CUTOFF) -> str | None:
    """The choice nearest to ``word`` (normalised Damerau-Levenshtein similarity), if one is near enough.

    :param choices: the candidate words or phrases (ties go to the first in sorted order)
    :param cutoff: the least similarity (0-1) a suggestion needs
    """
    from rapidfuzz import process
    from rapidfuzz.distance import DamerauLevenshtein

    best = process.extractOne(word, sorted(set(choices)), scorer=DamerauLevenshtein.normalized_similarity,
                              score_cutoff=cutoff)
    return None if best is None else str(best[0])
