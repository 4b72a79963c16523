"""Command understanding: words -> request facts, from the ontology's labels and a small grammar.

Every word the robot understands is in the ontology (kb/stamp.ttl):

- ``rdfs:label`` / ``skos:altLabel`` of the object and drink classes are nouns (things to ask for),
  those of other classes are known nouns that cannot be asked for (the robot, a shelf), those of
  the ``stamp:Request`` classes are verbs;
- ``stamp:adjective`` values narrow to their class ("hot" -> hot drinks);
- the ``skos:altLabel`` values of object properties are prepositions ("in", "from" -> ``locatedIn``);
- the word classes under ``stamp:Word`` hold the grammar's own words: ``stamp:FunctionWord``
  (no meaning for the request), ``stamp:ConjunctionWord`` ("and"), ``stamp:NegationWord`` ("not"),
  ``stamp:UnsupportedWord`` ("instead", "twice": a change to the request the robot cannot carry out).

This module collects them (:class:`Lexicon`); :mod:`stamp.reasoner.grammar` reads a command with them
(``grammar.understand(lexicon, text)``, ``grammar.parse(lexicon, text)``)
and :mod:`stamp.reasoner.words` supplies English word forms and near spellings.  No word list lives in
Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import rdflib
from rdflib.namespace import RDF, RDFS

from stamp.reasoner import words
from stamp.reasoner.facts import class_constant
from stamp.reasoner.kb import SKOS, STAMP
from stamp.reasoner.words import Phrase, tokenize


def _phrase(text: str) -> Phrase:
    return tuple(tokenize(text))


@dataclass(frozen=True)
class Lexicon:
    """The words of the ontology, by what they mean in a command."""

    things: dict[Phrase, str]  # noun phrase -> class constant (objects and drinks: can be asked for)
    verbs: dict[Phrase, str]  # verb phrase -> request class constant
    function: frozenset[Phrase]  # phrases that carry no meaning for the request
    other: dict[Phrase, str]  # nouns of other classes (robot, shelf ...): known, not requestable
    default_request: str | None
    adjectives: dict[Phrase, str] = field(default_factory=dict)  # adjective -> class constant
    places: dict[Phrase, tuple[str, ...]] = field(default_factory=dict)  # preposition -> property names
    conjunctions: frozenset[Phrase] = frozenset()
    negations: frozenset[Phrase] = frozenset()
    unsupported: frozenset[Phrase] = frozenset()  # words that change a request in a way the robot cannot act on
    class_labels: dict[str, str] = field(default_factory=dict)  # class constant -> its rdfs:label
    property_labels: dict[str, str] = field(default_factory=dict)  # property name -> its rdfs:label
    _index: dict[str, list[tuple[Phrase, str, str | tuple[str, ...]]]] = field(
        default_factory=dict, compare=False, repr=False)  # filled once by entries()

    @staticmethod
    def from_graph(g: rdflib.Graph) -> "Lexicon":
        """Collect the words of every stamp class and object property of ``g`` (the core suffices)."""
        classes = {c for c in g.subjects(RDF.type, rdflib.OWL.Class) if isinstance(c, rdflib.URIRef) and c.startswith(STAMP)}

        def ancestors(c: rdflib.URIRef) -> set[rdflib.term.Node]:
            seen: set[rdflib.term.Node] = {c}
            todo = [c]
            while todo:
                for p in g.objects(todo.pop(), RDFS.subClassOf):
                    if isinstance(p, rdflib.URIRef) and p not in seen:
                        seen.add(p)
                        todo.append(p)
            return seen

        def literals(s: rdflib.term.Node, *props: rdflib.URIRef) -> list[str]:
            return [str(w) for p in props for w in g.objects(s, p) if isinstance(w, rdflib.Literal)]

        things: dict[Phrase, str] = {}
        verbs: dict[Phrase, str] = {}
        other: dict[Phrase, str] = {}
        adjectives: dict[Phrase, str] = {}
        grammar: dict[rdflib.URIRef, set[Phrase]] = {STAMP.FunctionWord: set(), STAMP.ConjunctionWord: set(),
                                                    STAMP.NegationWord: set(), STAMP.UnsupportedWord: set()}
        labels: dict[str, str] = {}
        default = None
        for c in sorted(classes):
            anc = ancestors(c)
            const = class_constant(str(c)[len(STAMP) :])
            first = sorted(literals(c, RDFS.label))
            labels[const] = first[0] if first else const
            if STAMP.Word in anc:  # a word class of the grammar: its altLabels are its words
                if c in grammar:
                    grammar[c].update(_phrase(w) for w in literals(c, SKOS.altLabel))
                continue
            if STAMP.Request in anc and c != STAMP.Request:
                target = verbs
                if str(g.value(c, STAMP.defaultRequest)).lower() == "true":
                    default = const
            elif STAMP.Object in anc or STAMP.Drink in anc:
                target = things
            else:
                target = other
            for w in literals(c, RDFS.label, SKOS.altLabel):
                phrase = _phrase(w)
                if phrase and phrase not in target:
                    target[phrase] = const
            for w in literals(c, STAMP.adjective):
                phrase = _phrase(w)
                if phrase and phrase not in adjectives:
                    adjectives[phrase] = const
        places: dict[Phrase, set[str]] = {}
        prop_labels: dict[str, str] = {}
        for p in sorted(g.subjects(RDF.type, rdflib.OWL.ObjectProperty), key=str):
            if not (isinstance(p, rdflib.URIRef) and p.startswith(STAMP)):
                continue
            name = str(p)[len(STAMP) :]
            first = sorted(literals(p, RDFS.label))
            prop_labels[name] = first[0] if first else name
            for w in literals(p, SKOS.altLabel):
                if _phrase(w):
                    places.setdefault(_phrase(w), set()).add(name)
        return Lexicon(
            things, verbs, frozenset(grammar[STAMP.FunctionWord] - {()}), other, default,
            adjectives=adjectives, places={k: tuple(sorted(v)) for k, v in places.items()},
            conjunctions=frozenset(grammar[STAMP.ConjunctionWord] - {()}),
            negations=frozenset(grammar[STAMP.NegationWord] - {()}),
            unsupported=frozenset(grammar[STAMP.UnsupportedWord] - {()}),
            class_labels=labels, property_labels=prop_labels,
        )

    def known_words(self) -> list[str]:
        """What the robot understands, as a sorted list of phrases (things and verbs)."""
        return sorted(" ".join(p) for p in list(self.things) + list(self.verbs))

    def vocabulary(self) -> list[str]:
        """Every phrase with a meaning (things, verbs, adjectives, prepositions, other nouns): the
        choices of a "did you mean"."""
        return sorted({" ".join(p) for p in [*self.things, *self.verbs, *self.adjectives, *self.places, *self.other]})

    def entries(self) -> dict[str, list[tuple[Phrase, str, str | tuple[str, ...]]]]:
        """Every phrase as (phrase, kind, value), indexed by its first word (built once).

        Kinds: negation, unsupported, thing, adjective, place, verb, conjunction, function, other; the value is
        the class constant, the property names of a preposition, or "" for the grammar's words.
        """
        if not self._index:
            table: list[tuple[str, dict[Phrase, str | tuple[str, ...]]]] = [
                ("negation", dict.fromkeys(self.negations, "")), ("unsupported", dict.fromkeys(self.unsupported, "")),
                ("thing", dict(self.things)),
                ("adjective", dict(self.adjectives)), ("place", dict(self.places)), ("verb", dict(self.verbs)),
                ("conjunction", dict.fromkeys(self.conjunctions, "")), ("function", dict.fromkeys(self.function, "")),
                ("other", dict(self.other)),
            ]
            for kind, phrases in table:
                for phrase, value in phrases.items():
                    self._index.setdefault(phrase[0], []).append((phrase, kind, value))
        return self._index

    def label(self, const: str) -> str:
        """The word for a class constant (its rdfs:label), for messages."""
        return self.class_labels.get(const, const)

    def relation(self, prop: str) -> str:
        """The words for a property (its rdfs:label, "located in"), for messages."""
        return self.property_labels.get(prop, prop)

    def prepare(self) -> None:
        """Load the word-form dictionary now, so that the first command does not pay for it."""
        words.prepare()


__all__ = ["Lexicon", "tokenize"]
