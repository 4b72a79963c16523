"""Load the ontology: kb/*.ttl (core, geometry) plus one scene, once, into owlready2 and rdflib.

owlready2 cannot parse Turtle, so each file is parsed with rdflib, ``owl:imports`` are dropped
(every file is loaded here, nothing is fetched from the web), and the merged triples reach
owlready2 as N-Triples.  The same triples stay available as an rdflib graph for translation and
SPARQL (``KB.sparql_graph`` is owlready2's own rdflib view, ``World.as_rdflib_graph()``).
"""

from __future__ import annotations

import io
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rdflib
import rdflib.collection
from rdflib.namespace import OWL, RDF

from stamp.reasoner.errors import KBError

STAMP = rdflib.Namespace("https://w3id.org/stamp/onto#")
ONTOLOGY_IRI = "https://w3id.org/stamp/onto"
SKOS = rdflib.Namespace("http://www.w3.org/2004/02/skos/core#")

# Prefixes the shell and `stamp query` predefine.
PREFIXES: dict[str, str] = {
    "stamp": str(STAMP),
    "owl": str(OWL),
    "rdf": str(RDF),
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "skos": str(SKOS),
}


def base_kb(kb_dir: Path) -> Path | None:
    """The kb folder ``kb_dir`` extends, if it is an extension: a folder of Turtle files without a core
    ``stamp.ttl`` adds classes, geometry and scenes to the project's own kb (the packaged one)."""
    if (kb_dir / "stamp.ttl").is_file():
        return None
    if not any(kb_dir.glob("*.ttl")) and not any((kb_dir / "scenes").glob("*.ttl")):
        return None  # no ontology at all: kb_files says so
    from stamp.reasoner.paths import kb_dir as default_kb

    base = default_kb()
    return None if base.resolve() == kb_dir.resolve() else base


def scene_names(kb_dir: Path) -> list[str]:
    """The scenes of a kb folder (and of the kb it extends): the stems of ``scenes/*.ttl``, sorted."""
    base = base_kb(kb_dir)
    own = {p.stem for p in (kb_dir / "scenes").glob("*.ttl")}
    return sorted(own | (set(scene_names(base)) if base is not None else set()))


def kb_files(kb_dir: Path, scene: str | None) -> list[Path]:
    """The files one load reads: ``stamp.ttl`` first, the other top-level ``*.ttl``, the scene.

    An extension folder (no ``stamp.ttl`` of its own, :func:`base_kb`) reads the project's kb first,
    then its own top-level files; its own scene of that name wins over the project's.

    :raises KBError: when the core or the named scene is missing
    """
    base = base_kb(kb_dir)
    if base is not None:
        files = kb_files(base, None) + sorted(kb_dir.glob("*.ttl"))
        own = kb_dir / "scenes" / f"{scene}.ttl"
        if scene is None:
            return files
        if own.is_file():
            return [*files, own]
        if scene in scene_names(base):
            return [*files, base / "scenes" / f"{scene}.ttl"]
        raise KBError(f"unknown scene {scene!r} (scenes of {kb_dir} and the kb it extends: {', '.join(scene_names(kb_dir))})")
    core = kb_dir / "stamp.ttl"
    if not core.is_file():
        raise KBError(f"{core}: the core ontology is missing")
    files = [core] + sorted(p for p in kb_dir.glob("*.ttl") if p.name != "stamp.ttl")
    if scene is not None:
        path = kb_dir / "scenes" / f"{scene}.ttl"
        if not path.is_file():
            known = ", ".join(scene_names(kb_dir)) or "none"
            raise KBError(f"unknown scene {scene!r} (scenes in {kb_dir / 'scenes'}: {known})")
        files.append(path)
    return files


def parse_files(files: list[Path]) -> rdflib.Graph:
    """Parse Turtle files into one graph (imports dropped); syntax errors name file and line."""
    g = rdflib.Graph()
    for name, ns in PREFIXES.items():
        g.bind(name, ns)
    for path in files:
        part = rdflib.Graph()
        try:
            part.parse(str(path), format="turtle")
        except Exception as exc:  # rdflib raises BadSyntax, ParserError or ValueError
            raise KBError(turtle_error(path, exc)) from exc
        for triple in part:
            if triple[1] != OWL.imports:
                g.add(triple)
    return g


def turtle_error(path: Path, exc: Exception) -> str:
    """``file:line: what rdflib expected: found '...' in line N: <the line>`` for a Turtle syntax error.

    rdflib's ``BadSyntax`` says "at line 30 of <>:" and puts the text around the error on the lines
    after; its ``lines`` (lines before the error), ``_why`` and ``_i`` (offset of the error in the
    document) say it precisely, so the message quotes the file's own line and what stood there.
    """
    lines_before = getattr(exc, "lines", None)
    why = str(getattr(exc, "_why", "") or "").strip()
    if not isinstance(lines_before, int) or not why:
        text = " ".join(s.strip() for s in str(exc).strip().splitlines() if s.strip())
        return f"{path}: {text or type(exc).__name__}"
    line = lines_before + 1
    try:
        source = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        source = []
    quoted = source[line - 1].strip() if 0 < line <= len(source) else ""
    doc, offset = getattr(exc, "_str", b""), getattr(exc, "_i", None)
    found = ""
    if isinstance(doc, (bytes, str)) and isinstance(offset, int):
        rest = doc[offset:].decode("utf-8", "replace") if isinstance(doc, bytes) else doc[offset:]
        found = rest.splitlines()[0].strip() if rest.strip() else ""
    if not quoted:  # the error is at the end of the file: quote the last line that has text
        last = max((n for n in range(min(line, len(source)), 0, -1) if source[n - 1].strip()), default=0)
        where = f"the end of the file after line {last}: {source[last - 1].strip()}" if last else "an empty file"
        return f"{path}:{line}: bad Turtle syntax ({why}): found {where}"
    what = f"found {found[:40]!r}" if found else "found the end of the line"
    return f"{path}:{line}: bad Turtle syntax ({why}): {what} in line {line}: {quoted}"


@dataclass
class KB:
    """One loaded ontology (core + geometry + one scene) with its stores and load time."""

    kb_dir: Path
    scene: str | None
    files: list[Path]
    graph: rdflib.Graph  # the merged triples (translation reads these)
    world: Any  # owlready2.World
    ontology: Any  # owlready2 Ontology holding every triple
    load_s: float
    _sparql: Any = field(default=None, repr=False)

    @property
    def sparql_graph(self) -> Any:
        """owlready2's rdflib view of the world (``World.as_rdflib_graph()``), for SPARQL."""
        if self._sparql is None:
            self._sparql = self.world.as_rdflib_graph()
        return self._sparql

    def local(self, term: Any) -> str:
        """The local name of a stamp IRI (``stamp:obj_mug`` -> ``obj_mug``)."""
        s = str(term)
        return s[len(str(STAMP)) :] if s.startswith(str(STAMP)) else s.rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def load_kb(kb_dir: Path, scene: str | None) -> KB:
    """Load core, geometry and one scene into a fresh owlready2 World.

    :param kb_dir: the ontology folder (``stamp.reasoner.paths.kb_dir()``)
    :param scene: a scene name (``kb/scenes/<scene>.ttl``) or None for the T-box only
    """
    import owlready2  # heavy: import only when a KB is really loaded

    t0 = time.perf_counter()
    files = kb_files(kb_dir, scene)
    graph = parse_files(files)
    data = graph.serialize(format="nt", encoding="utf-8")
    world = owlready2.World()
    try:
        onto = world.get_ontology(ONTOLOGY_IRI).load(fileobj=io.BytesIO(data), format="ntriples")
    except Exception as exc:  # owlready2 raises plain exceptions on malformed OWL
        raise KBError(f"owlready2 cannot load {', '.join(map(str, files))}: {exc}") from exc
    return KB(kb_dir, scene, files, graph, world, onto, time.perf_counter() - t0)


def java_available() -> bool:
    """Whether a Java runtime is on PATH (owlready2's HermiT needs it)."""
    return shutil.which("java") is not None


def check_consistency(kb: KB) -> tuple[bool, str]:
    """Run HermiT (owlready2.sync_reasoner) on a loaded KB.

    :returns: (consistent, message); (True, "... skipped ...") when Java is missing
    """
    import owlready2

    if not java_available():
        return True, "HermiT skipped: no Java runtime on PATH (install a JRE to check consistency)"
    try:
        with kb.ontology:
            owlready2.sync_reasoner(kb.world, infer_property_values=False, debug=0)
    except owlready2.OwlReadyInconsistentOntologyError as exc:
        files = ", ".join(f.name for f in kb.files)
        clashes = disjoint_clashes(kb.graph)
        if clashes:
            return False, f"inconsistent ontology ({files}): " + "; ".join(clashes)
        said = str(exc).strip()
        return False, (f"inconsistent ontology ({files}): {said + '; ' if said else ''}no individual is in two disjoint"
                       " classes by its asserted types or its properties' domains and ranges; look at the"
                       " class-level restrictions (owl:hasValue) of the scene's classes")
    except Exception as exc:  # a Java failure is reported, not a crash
        return False, f"HermiT failed: {str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__}"
    bad = list(kb.world.inconsistent_classes())
    if bad:
        return False, "unsatisfiable classes: " + ", ".join(sorted(c.name for c in bad))
    return True, "HermiT: consistent"


def _local(term: rdflib.term.Node) -> str:
    s = str(term)
    return s[len(str(STAMP)) :] if s.startswith(str(STAMP)) else s.rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def _disjoint_pairs(g: rdflib.Graph) -> set[frozenset[rdflib.term.Node]]:
    """Pairs of classes declared disjoint (owl:disjointWith, owl:AllDisjointClasses)."""
    pairs = {frozenset((a, b)) for a, b in g.subject_objects(OWL.disjointWith) if a != b}
    for node in g.subjects(RDF.type, OWL.AllDisjointClasses):
        head = g.value(node, OWL.members)
        members = list(rdflib.collection.Collection(g, head)) if head is not None else []
        pairs.update(frozenset((a, b)) for i, a in enumerate(members) for b in members[i + 1 :] if a != b)
    return pairs


def disjoint_clashes(g: rdflib.Graph) -> list[str]:
    """The individuals that fall into two disjoint classes, each said with how it got there.

    An individual's classes are its asserted ``rdf:type``s, the ``rdfs:domain`` of each property
    it has and the ``rdfs:range`` of each object property it is the value of, closed under
    ``rdfs:subClassOf``.  This names the usual cause of an inconsistency HermiT reports without
    an explanation: "obj_cup has class Person (asserted, Person < Agent) and class Mug (asserted,
    Mug < Cup < Container < Object), but Agent and Object are disjoint".
    """
    pairs = _disjoint_pairs(g)
    if not pairs:
        return []
    from rdflib.namespace import RDFS

    why: dict[rdflib.term.Node, dict[rdflib.term.Node, str]] = {}  # individual -> class -> reason
    for s, c in g.subject_objects(RDF.type):
        if isinstance(c, rdflib.URIRef) and c.startswith(str(STAMP)) and (c, RDF.type, OWL.Class) in g:
            why.setdefault(s, {}).setdefault(c, "asserted")
    for s, p, o in g:
        for d in g.objects(p, RDFS.domain):
            if s in why or (s, RDF.type, OWL.NamedIndividual) in g:
                why.setdefault(s, {}).setdefault(d, f"has stamp:{_local(p)}, whose domain is {_local(d)}")
        if isinstance(o, rdflib.URIRef):
            for r in g.objects(p, RDFS.range):
                if o in why or (o, RDF.type, OWL.NamedIndividual) in g:
                    why.setdefault(o, {}).setdefault(r, f"is the stamp:{_local(p)} of {_local(s)}, whose range is {_local(r)}")
    out = []
    for ind in sorted(why, key=str):
        # close the classes under subClassOf, keeping the chain each came by
        chain: dict[rdflib.term.Node, tuple[rdflib.term.Node, ...]] = {}
        todo: list[tuple[rdflib.term.Node, tuple[rdflib.term.Node, ...]]] = [(c, (c,)) for c in sorted(why[ind], key=str)]
        while todo:
            c, path = todo.pop(0)
            if c in chain:
                continue
            chain[c] = path
            todo.extend((sup, path + (sup,)) for sup in sorted(g.objects(c, RDFS.subClassOf), key=str)
                        if isinstance(sup, rdflib.URIRef))
        for pair in sorted(pairs, key=lambda x: sorted(map(str, x))):
            a, b = sorted(pair, key=str)
            if a in chain and b in chain:
                out.append(f"{_local(ind)} has {_by(chain[a], why[ind])} and {_by(chain[b], why[ind])},"
                           f" but {_local(a)} and {_local(b)} are disjoint")
    return out


def _by(path: tuple[rdflib.term.Node, ...], reasons: dict[rdflib.term.Node, str]) -> str:
    """``class Mug (asserted, Mug < Cup < Object)``: a class of an individual and how it got it."""
    steps = ", " + " < ".join(_local(x) for x in path) if len(path) > 1 else ""
    return f"class {_local(path[0])} ({reasons[path[0]]}{steps})"
