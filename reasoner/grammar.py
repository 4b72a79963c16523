"""The command grammar: a command's words, matched against the ontology's, -> what is asked for.

A command is read in two passes.

1. **Words.** Each word is compared by its forms (itself and its base forms: "cups" -> "cup",
   "brought" -> "bring", :mod:`stamp.reasoner.words`) with the phrases of the :class:`Lexicon`, longest
   phrase first ("a glass of" before "a glass", "cold drink" before "cold").  A word the ontology
   does not know is left out only when English knows it as nothing but an adverb ("quickly");
   otherwise it is an unknown word, reported with the nearest label ("did you mean").
2. **Phrases.** Nouns name what is asked for.  An adjective narrows the noun after it ("a hot
   coffee"), else the noun before it in the same phrase ("something cold"), else it names its own
   class ("the hot one").  A preposition with a noun after it is a place ("from the fridge"): it
   narrows the thing asked for before it (or, when the command starts with it, the one after).
   Verbs, conjunctions and prepositions end a phrase; the first verb says the request (else the
   ontology's default request).  A negation refuses the command: the robot does not guess what
   is left once "not" is dropped; so does a word the ontology knows to change a request in a way
   the robot cannot carry out ("instead", "twice").

The result, :class:`Understanding`, becomes the request facts the rules read (rules/README.md):
``request(Kind, Class)``, ``request_kind(Class, Kind)`` (the thing must also be of that class)
and ``request_place(Class, Property, PlaceClass)`` (the thing must be in / on an individual of
the place class; several facts for one class and place are alternatives, e.g. "from").
"""

from __future__ import annotations

from dataclasses import dataclass, field

from stamp.reasoner import atoms, words
from stamp.reasoner.command import Lexicon
from stamp.reasoner.errors import CommandError
from stamp.reasoner.words import tokenize

# When one phrase has several meanings, the first kind here wins (a negation is never overlooked).
_KINDS = ("negation", "unsupported", "thing", "adjective", "place", "verb", "conjunction", "function", "other")


@dataclass(frozen=True)
class Item:
    """One matched phrase of a command: its kind (see ``_KINDS``, or ``filler`` / ``unknown``)."""

    kind: str
    words: str  # the command's own words
    value: str | tuple[str, ...] = ""  # class constant, or property names of a preposition


@dataclass
class Wanted:
    """One thing asked for: its class, classes it must also have, places it must be at."""

    cls: str
    kinds: list[str] = field(default_factory=list)
    places: list[tuple[tuple[str, ...], str]] = field(default_factory=list)  # (properties, place class)


@dataclass(frozen=True)
class Understanding:
    """What a command asks for, as the grammar read it."""

    text: str
    request: str  # the request class constant (give)
    wanted: tuple[Wanted, ...]
    ignored: tuple[str, ...] = ()  # words left out as fillers (known to English only as adverbs)

    def facts(self) -> list[str]:
        """The request facts in clingo text form, thing by thing in the order of the command."""
        out: list[str] = []
        for w in self.wanted:
            out.append(f"{atoms.REQUEST}({self.request},{w.cls})")
            out.extend(f"{atoms.REQUEST_KIND}({w.cls},{k})" for k in w.kinds if k != w.cls)
            out.extend(f"{atoms.REQUEST_PLACE}({w.cls},{p},{place})" for props, place in w.places for p in props)
        return list(dict.fromkeys(out))


def match(lx: Lexicon, tokens: list[str]) -> list[Item]:
    """Pass 1: the command's words as lexicon phrases (longest first), fillers and unknown words."""
    index = lx.entries()
    forms = [words.forms(t) for t in tokens]
    items: list[Item] = []
    i = 0
    while i < len(tokens):
        # the longest phrase, then the kind ranked first, then the value (so that the answer
        # does not depend on the order in which a word's forms come)
        best: tuple[int, int, str, str, str | tuple[str, ...]] | None = None
        for first in forms[i]:
            for phrase, kind, value in index.get(first, ()):
                n = len(phrase)
                if i + n <= len(tokens) and all(phrase[k] in forms[i + k] for k in range(1, n)):
                    cand = (-n, _KINDS.index(kind), str(value), kind, value)
                    if best is None or cand[:3] < best[:3]:
                        best = cand
        if best is None:
            kind = "filler" if words.harmless(tokens[i]) else "unknown"
            items.append(Item(kind, tokens[i]))
            i += 1
            continue
        n = -best[0]
        items.append(Item(best[3], " ".join(tokens[i : i + n]), best[4]))
        i += n
    return items


class _Reader:
    """Pass 2: phrases -> the things wanted (see the module docstring)."""

    def __init__(self, lx: Lexicon, text: str) -> None:
        self.lx, self.text = lx, text
        self.wanted: list[Wanted] = []
        self.verb: str | None = None
        self.adjectives: list[Item] = []  # waiting for their noun
        self.open: Wanted | None = None  # the noun of the current phrase (for an adjective after it)
        self.preposition: Item | None = None  # waiting for its place noun
        self.early_places: list[tuple[tuple[str, ...], str]] = []  # places before any thing

    def want(self, cls: str) -> Wanted:
        for w in self.wanted:
            if w.cls == cls:
                return w
        w = Wanted(cls)
        self.wanted.append(w)
        return w

    def flush(self) -> None:
        """The phrase ends: adjectives still waiting go to the noun before them, or stand alone."""
        if self.adjectives:
            target = self.open
            rest = self.adjectives
            if target is None:
                target = self.want(str(rest[0].value))
                rest = rest[1:]
                target.places.extend(self.early_places)
                self.early_places = []
            target.kinds.extend(str(a.value) for a in rest)
            self.open = target
        self.adjectives = []

    def end_phrase(self) -> None:
        self.flush()
        if self.preposition is not None:
            raise CommandError(f"{self.preposition.words!r} in {self.text!r} is not followed by a place the robot knows"
                               " (a place is named by a noun the robot knows, after the preposition)")
        self.open = None

    def place(self, noun: Item) -> None:
        assert self.preposition is not None
        if self.adjectives:
            raise CommandError(f"{self.adjectives[0].words!r} in {self.text!r} describes the place {noun.words!r}; "
                               "the robot tells places apart by their class only")
        props = tuple(self.preposition.value)
        if self.wanted:
            self.wanted[-1].places.append((props, str(noun.value)))
        else:
            self.early_places.append((props, str(noun.value)))
        self.preposition = None
        self.open = None

    def read(self, items: list[Item]) -> None:
        for it in items:
            if it.kind in ("thing", "other") and self.preposition is not None:
                self.place(it)
            elif it.kind == "thing":
                w = self.want(str(it.value))
                w.kinds.extend(str(a.value) for a in self.adjectives)
                w.places.extend(self.early_places)
                self.adjectives, self.early_places, self.open = [], [], w
            elif it.kind == "adjective":
                self.adjectives.append(it)
            elif it.kind == "place":
                self.end_phrase()
                self.preposition = it
            elif it.kind in ("verb", "conjunction"):
                self.end_phrase()
                if it.kind == "verb" and self.verb is None:
                    self.verb = str(it.value)
        self.end_phrase()


def understand(lx: Lexicon, text: str) -> Understanding:
    """Read a command (see the module docstring).

    :raises CommandError: empty command, unknown words (with the nearest labels), a negation, a
        preposition without a place, or nothing to bring
    """
    tokens = tokenize(text)
    if not tokens:
        raise CommandError("empty command: say what you would like, e.g. \"Give me a cup\"")
    items = match(lx, tokens)
    unknown = [it.words for it in items if it.kind == "unknown"]
    if unknown:
        vocab = lx.vocabulary()
        hints = {u: words.suggest(u, vocab) for u in dict.fromkeys(unknown)}
        found = {u: s for u, s in hints.items() if s}
        if len(found) == 1 and len(hints) == 1:
            hint = f" (did you mean {next(iter(found.values()))!r}?)"
        elif found:
            hint = " (did you mean " + ", ".join(f"{s!r} for {u!r}" for u, s in found.items()) + "?)"
        else:
            hint = ""
        raise CommandError(
            f"unknown word{'s' if len(hints) > 1 else ''} {', '.join(repr(u) for u in hints)} in {text!r}{hint}; "
            f"the robot knows: {', '.join(lx.known_words())}"
        )
    negations = [it.words for it in items if it.kind == "negation"]
    if negations:
        raise CommandError(f"{text!r} says what not to do ({', '.join(repr(n) for n in negations)}); "
                           "the robot carries out what is asked for: say what you would like, e.g. \"Give me a cup\"")
    unsupported = [it.words for it in items if it.kind == "unsupported"]
    if unsupported:
        raise CommandError(f"{text!r} changes the request in a way the robot cannot carry out"
                           f" ({', '.join(repr(u) for u in unsupported)}): it brings each thing named once, now,"
                           " from where it is; say just what you would like")
    reader = _Reader(lx, text)
    reader.read(items)
    if not reader.wanted:
        things = sorted(" ".join(p) for p in lx.things)
        raise CommandError(f"{text!r} names nothing the robot can bring; things it knows: {', '.join(things)}")
    kind = reader.verb or lx.default_request
    if kind is None:
        raise CommandError(f"{text!r} says no request; verbs the robot knows: {', '.join(sorted(' '.join(p) for p in lx.verbs))}")
    ignored = tuple(it.words for it in items if it.kind == "filler")
    return Understanding(text, kind, tuple(reader.wanted), ignored)


def parse(lx: Lexicon, text: str) -> list[str]:
    """Turn a command into request facts (clingo text form): ``request/2`` per thing it names,
    ``request_kind/2`` and ``request_place/3`` where an adjective or a place narrows it.

    :raises CommandError: see :func:`understand`
    """
    return understand(lx, text).facts()
