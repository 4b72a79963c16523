"""Command understanding: words -> ``request(Kind, Class)`` facts, from the ontology's labels.

Every word the robot understands is in the ontology: ``rdfs:label`` / ``skos:altLabel`` of the
object and drink classes name things, those of the ``stamp:Request`` classes are verbs, and
``stamp:FunctionWord``'s labels are words without meaning for the request ("me", "please").
This module holds no word list; it tokenises and matches the longest phrase first.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import rdflib
from rdflib.namespace import RDF, RDFS

from reasoner.errors import CommandError
from reasoner.facts import class_constant
from reasoner.kb import SKOS, STAMP

_TOKEN = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")


def tokenize(text: str) -> list[str]:
    """Lower-case words, apostrophes kept inside words ("I'd" -> "i'd"), punctuation dropped."""
    return _TOKEN.findall(text.lower().replace("\u2019", "'"))


@dataclass(frozen=True)
class Lexicon:
    """The words of the ontology, by what they mean."""

    things: dict[tuple[str, ...], str]  # phrase -> class constant (objects and drinks)
    verbs: dict[tuple[str, ...], str]  # phrase -> request class constant
    function: frozenset[tuple[str, ...]]  # phrases that carry no meaning
    other: dict[tuple[str, ...], str]  # labels of other classes (robot, hand ...): known, not requestable
    default_request: str | None

    @staticmethod
    def from_graph(g: rdflib.Graph) -> "Lexicon":
        """Collect the words of every stamp class of ``g`` (core ontology suffices)."""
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

        things: dict[tuple[str, ...], str] = {}
        verbs: dict[tuple[str, ...], str] = {}
        other: dict[tuple[str, ...], str] = {}
        function: set[tuple[str, ...]] = set()
        default = None
        for c in sorted(classes):
            anc = ancestors(c)
            const = class_constant(str(c)[len(STAMP) :])
            words = [str(w) for p in (RDFS.label, SKOS.altLabel) for w in g.objects(c, p) if isinstance(w, rdflib.Literal)]
            if c == STAMP.FunctionWord:
                function.update(tuple(tokenize(w)) for w in g.objects(c, SKOS.altLabel))
                continue
            if STAMP.Request in anc and c != STAMP.Request:
                target = verbs
                if str(g.value(c, STAMP.defaultRequest)).lower() == "true":
                    default = const
            elif STAMP.Object in anc or STAMP.Drink in anc:
                target = things
            else:
                target = other
            for w in words:
                phrase = tuple(tokenize(w))
                if phrase and phrase not in target:
                    target[phrase] = const
        return Lexicon(things, verbs, frozenset(function - {()}), other, default)

    def known_words(self) -> list[str]:
        """What the robot understands, as a sorted list of phrases (things and verbs)."""
        return sorted(" ".join(p) for p in list(self.things) + list(self.verbs))

    def parse(self, text: str) -> list[str]:
        """Turn a command into request facts (clingo text form), one per thing it names.

        :raises CommandError: for an empty command, unknown words (the message names the known
            ones), or a command that names nothing to bring
        """
        tokens = tokenize(text)
        if not tokens:
            raise CommandError("empty command: say what you would like, e.g. \"Give me a cup\"")
        longest = max(len(p) for p in [*self.things, *self.verbs, *self.function, *self.other])
        verb: str | None = None
        wanted: list[str] = []
        unknown: list[str] = []
        i = 0
        while i < len(tokens):
            for n in range(min(longest, len(tokens) - i), 0, -1):
                phrase = tuple(tokens[i : i + n])
                if phrase in self.things:
                    if self.things[phrase] not in wanted:
                        wanted.append(self.things[phrase])
                elif phrase in self.verbs:
                    verb = verb or self.verbs[phrase]
                elif phrase not in self.function and phrase not in self.other:
                    continue
                i += n
                break
            else:
                unknown.append(tokens[i])
                i += 1
        if unknown:
            raise CommandError(
                f"unknown word{'s' if len(unknown) > 1 else ''} {', '.join(repr(u) for u in unknown)} in {text!r}; "
                f"the robot knows: {', '.join(self.known_words())}"
            )
        if not wanted:
            things = sorted(" ".join(p) for p in self.things)
            raise CommandError(f"{text!r} names nothing the robot can bring; things it knows: {', '.join(things)}")
        kind = verb or self.default_request
        if kind is None:
            raise CommandError(f"{text!r} says no request; verbs the robot knows: {', '.join(sorted(' '.join(p) for p in self.verbs))}")
        return [f"request({kind},{w})" for w in wanted]
