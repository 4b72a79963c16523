"""Ontology -> ASP facts: the ONE naming between IRIs and clingo constants (rules/README.md).

Naming (reversible):
* an individual keeps its local name (``stamp:obj_mug`` -> ``obj_mug``); a name clingo cannot
  read as a constant becomes a quoted string;
* a class becomes its local name in snake_case (``stamp:HotDrink`` -> ``hot_drink``) and back
  (:func:`class_local`); an affordance class gives its kind without the ``Affordance`` suffix
  (``GraspAffordance`` -> ``grasp``);
* a property keeps its local name (``locatedIn``).
Values: numbers are multiplied by the property's ``stamp:aspScale`` (m -> mm, deg -> cdeg) and
rounded; a float without a scale is taken x1000; strings stay strings; booleans become
``true``/``false``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from decimal import Decimal
from typing import Iterable

import rdflib
from rdflib.namespace import OWL, RDF, RDFS

from stamp.reasoner.kb import SKOS, STAMP

_CONST = re.compile(r"^[a-z_][A-Za-z0-9_']*$")
_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")
BOX_KEYS = ("boxX", "boxY", "boxZ", "boxRoll", "boxPitch", "boxYaw", "boxSizeX", "boxSizeY", "boxSizeZ")


def class_constant(local: str) -> str:
    """``HotDrink`` -> ``hot_drink`` (the ASP name of a class)."""
    return _CAMEL.sub("_", local).lower()


def class_local(constant: str) -> str:
    """``hot_drink`` -> ``HotDrink`` (inverse of :func:`class_constant` for CamelCase names)."""
    return "".join(p[:1].upper() + p[1:] for p in constant.split("_"))


def individual_constant(local: str) -> str:
    """``obj_mug`` -> ``obj_mug``; a name that is no clingo constant becomes a quoted string."""
    return local if _CONST.match(local) else '"' + local.replace("\\", "\\\\").replace('"', '\\"') + '"'


def individual_local(constant: str) -> str:
    """Inverse of :func:`individual_constant`."""
    if constant.startswith('"') and constant.endswith('"'):
        return constant[1:-1].replace('\\"', '"').replace("\\\\", "\\")
    return constant


def class_iri(constant: str) -> rdflib.URIRef:
    """``hot_drink`` -> ``stamp:HotDrink``."""
    return STAMP[class_local(constant)]


def individual_iri(constant: str) -> rdflib.URIRef:
    """``obj_mug`` -> ``stamp:obj_mug``."""
    return STAMP[individual_local(constant)]


def asp_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def affordance_kind(class_local_name: str) -> str:
    """``GraspAffordance`` -> ``grasp``; ``DoorHandleAffordance`` -> ``door_handle``."""
    name = class_local_name[: -len("Affordance")] if class_local_name.endswith("Affordance") else class_local_name
    return class_constant(name)


@dataclass(frozen=True)
class Translation:
    """The facts of one loaded ontology, with what they were made from (for the shell)."""

    facts: tuple[str, ...]  # clingo text form, no trailing dot
    by_subject: dict[str, tuple[str, ...]]  # constant -> the facts about it
    classes: dict[str, str]  # ASP class constant -> class local name
    individuals: dict[str, str]  # ASP constant -> individual local name
    labels: dict[str, tuple[str, ...]]  # class local name -> lower-case words


class _Ontology:
    """Indexes over the merged graph: stamp classes, the closed hierarchy, restrictions."""

    def __init__(self, g: rdflib.Graph) -> None:
        self.g = g
        self.classes = {c for c in g.subjects(RDF.type, OWL.Class) if isinstance(c, rdflib.URIRef) and c.startswith(STAMP)}
        self.parents: dict[rdflib.URIRef, set[rdflib.URIRef]] = {c: set() for c in self.classes}
        self.values: dict[rdflib.URIRef, list[tuple[rdflib.URIRef, rdflib.term.Node]]] = {}
        for c in self.classes:
            for sup in g.objects(c, RDFS.subClassOf):
                if sup in self.classes:
                    self.parents[c].add(sup)  # type: ignore[arg-type]
                elif isinstance(sup, rdflib.BNode) and (sup, OWL.hasValue, None) in g:
                    prop = g.value(sup, OWL.onProperty)
                    val = g.value(sup, OWL.hasValue)
                    if isinstance(prop, rdflib.URIRef) and val is not None:
                        self.values.setdefault(c, []).append((prop, val))
        self._anc: dict[rdflib.URIRef, set[rdflib.URIRef]] = {}
        self.object_props = set(g.subjects(RDF.type, OWL.ObjectProperty))
        self.data_props = set(g.subjects(RDF.type, OWL.DatatypeProperty))
        self.scale = {p: Decimal(str(g.value(p, STAMP.aspScale))) for p in self.data_props if g.value(p, STAMP.aspScale) is not None}

    def ancestors(self, c: rdflib.URIRef) -> set[rdflib.URIRef]:
        """c and every named superclass (the closure of rdfs:subClassOf)."""
        if c not in self._anc:
            seen, todo = {c}, [c]
            while todo:
                for p in self.parents.get(todo.pop(), ()):
                    if p not in seen:
                        seen.add(p)
                        todo.append(p)
            self._anc[c] = seen
        return self._anc[c]


def _value(o: _Ontology, prop: rdflib.URIRef, v: rdflib.term.Node) -> str | None:
    if isinstance(v, rdflib.URIRef):
        return individual_constant(str(v)[len(STAMP) :]) if v.startswith(STAMP) else None
    if not isinstance(v, rdflib.Literal):
        return None
    py = v.toPython()
    if isinstance(py, bool):
        return "true" if py else "false"
    if isinstance(py, (int, float, Decimal)):
        scale = o.scale.get(prop)
        if scale is None:
            return str(py) if isinstance(py, int) else str(round(Decimal(str(py)) * 1000))
        return str(int((Decimal(str(py)) * scale).to_integral_value(rounding="ROUND_HALF_EVEN")))
    return asp_string(str(py))


def translate(g: rdflib.Graph) -> Translation:
    """Translate the merged ontology graph into ASP facts (see the module docstring)."""
    o = _Ontology(g)
    facts: list[str] = []
    by_subject: dict[str, list[str]] = {}
    classes = {class_constant(str(c)[len(STAMP) :]): str(c)[len(STAMP) :] for c in o.classes}

    def emit(subject: str | None, fact: str) -> None:
        facts.append(fact)
        if subject is not None:
            by_subject.setdefault(subject, []).append(fact)

    # T-box: classes, the closed hierarchy, words, class-level knowledge.
    labels: dict[str, tuple[str, ...]] = {}
    aff_root = STAMP.Affordance
    for c in sorted(o.classes):
        cc = class_constant(str(c)[len(STAMP) :])
        emit(None, f"class({cc})")
        for a in sorted(o.ancestors(c) - {c}):
            emit(None, f"subclass({cc},{class_constant(str(a)[len(STAMP):])})")
        words = sorted({str(w).lower() for p in (RDFS.label, SKOS.altLabel) for w in g.objects(c, p) if isinstance(w, rdflib.Literal)})
        labels[str(c)[len(STAMP) :]] = tuple(words)
        for w in words:
            emit(None, f"label({cc},{asp_string(w)})")
        for cup in g.objects(c, STAMP.servedIn):
            if cup in o.classes:
                emit(None, f"suits({cc},{class_constant(str(cup)[len(STAMP):])})")
        for sit in g.objects(c, STAMP.usedFor):
            if sit in o.classes:
                emit(None, f"used_for({cc},{class_constant(str(sit)[len(STAMP):])})")
        for role in g.objects(c, STAMP.handoverRole):
            if aff_root in o.ancestors(c):
                emit(None, f"handover_role({affordance_kind(str(c)[len(STAMP):])},{class_constant(str(role))})")

    # A-box: every individual with a stamp class.
    individuals: dict[str, str] = {}
    typed: dict[rdflib.URIRef, set[rdflib.URIRef]] = {}
    for s, c in g.subject_objects(RDF.type):
        if c in o.classes and isinstance(s, rdflib.URIRef) and s.startswith(STAMP):
            typed.setdefault(s, set()).add(c)  # type: ignore[arg-type]
    props = o.object_props | o.data_props
    for ind in sorted(typed):
        local = str(ind)[len(STAMP) :]
        ic = individual_constant(local)
        individuals[ic] = local
        closed = set().union(*(o.ancestors(c) for c in typed[ind]))
        for c in sorted(closed):
            emit(ic, f"isa({ic},{class_constant(str(c)[len(STAMP):])})")
        asserted: dict[rdflib.URIRef, list[rdflib.term.Node]] = {}
        for p, v in g.predicate_objects(ind):
            if p in props:
                asserted.setdefault(p, []).append(v)  # type: ignore[arg-type]
        # class-level owl:hasValue knowledge, unless the individual says otherwise
        for c in sorted(closed):
            for p, v in o.values.get(c, ()):
                if p not in asserted or p == STAMP.hasAffordance or p == STAMP.hasShapePart:
                    asserted.setdefault(p, [])
                    if v not in asserted[p]:
                        asserted[p].append(v)
        for p in sorted(asserted):
            name = str(p)[len(STAMP) :] if p.startswith(STAMP) else None
            if name is None:
                continue
            for v in sorted(asserted[p], key=str):
                val = _value(o, p, v)
                if val is not None:
                    emit(ic, f"{name}({ic},{val})")
    # affordances: kind and box, from the affordance individuals' own classes and values
    for fact in list(facts):
        if not fact.startswith("hasAffordance("):
            continue
        obj, aff = fact[len("hasAffordance(") : -1].split(",", 1)
        aff_iri = STAMP[individual_local(aff)]
        for c in sorted(typed.get(aff_iri, ())):
            if aff_root in o.ancestors(c) and c != aff_root:
                emit(obj, f"affordance({obj},{affordance_kind(str(c)[len(STAMP):])},{aff})")
    for aff_iri in sorted(i for i, cs in typed.items() if any(aff_root in o.ancestors(c) for c in cs)):
        ac = individual_constant(str(aff_iri)[len(STAMP) :])
        vals = [_box_value(o, typed, aff_iri, k) for k in BOX_KEYS]
        if any(v is not None for v in vals):
            emit(ac, f"box({ac},{','.join(v or '0' for v in vals)})")
    return Translation(
        tuple(facts),
        {k: tuple(v) for k, v in by_subject.items()},
        classes,
        individuals,
        labels,
    )


def _box_value(o: _Ontology, typed: dict[rdflib.URIRef, set[rdflib.URIRef]], ind: rdflib.URIRef, key: str) -> str | None:
    p = STAMP[key]
    v = o.g.value(ind, p)
    if v is None:  # class-level value of the affordance's class
        for c in typed.get(ind, ()):
            for anc in o.ancestors(c):
                for prop, val in o.values.get(anc, ()):
                    if prop == p:
                        v = val
    return _value(o, p, v) if v is not None else None


def facts_text(facts: Iterable[str]) -> str:
    """Facts as a program (one ``atom.`` a line)."""
    return "".join(f"{f}.\n" for f in facts)
