"""A scene of the knowledge base as the plain dict the simulator builds from (``stamp.sim.types.SceneSpec.from_dict``).

The geometry of every object comes from the ontology: the class-level ``owl:hasValue``
restrictions of kb/geometry.ttl (shape parts, affordances, mass, friction, colour), inherited
from every class an individual has, with values asserted on the individual winning. Units are
converted here once: metres stay metres, degrees become radians.

The dict (one entry per scene individual with a pose)::

    {"name": scene, "robot": {"name": "robot", "base": (x, y, yaw)},
     "bodies": [{"name", "classes" (snake_case, closed under subClassOf), "pose": {"xyz", "rpy"},
                 "parts": [{"name", "kind", "pose", "size", "radius", "height", "wall", "rgba", "side",
                            "joint": {"parent", "axis", "lower", "upper", "initial", "origin"}}],
                 "affordances": [{"name", "kind", "pose", "size", "part", "side", "holdable", "round", "spills"}],
                 "mass", "friction", "liquid", "liquid_particles", "located_in", "door_angle",
                 "extends_hand", "extra": {"liquid_rgba", "door_part", "located_on"}}]}
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Iterable

import rdflib
from rdflib.namespace import OWL, RDF, RDFS

from stamp.reasoner.errors import KBError
from stamp.reasoner.facts import affordance_kind, class_constant
from stamp.reasoner.kb import STAMP, kb_files, parse_files

# properties that may have several values (an individual's own values replace, not extend, its classes')
_MULTI = {STAMP.hasShapePart, STAMP.hasAffordance}


def load_scene_graph(kb_dir: str | Path, scene: str) -> rdflib.Graph:
    """Parse kb/stamp.ttl, kb/geometry.ttl (every top-level *.ttl) and kb/scenes/<scene>.ttl into one graph."""
    return parse_files(kb_files(Path(kb_dir), scene))


def _local(term: Any) -> str:
    s = str(term)
    return s[len(str(STAMP)) :] if s.startswith(str(STAMP)) else s.rsplit("#", 1)[-1]


class _Index:
    """Named classes, their closure and their class-level values."""

    def __init__(self, g: rdflib.Graph) -> None:
        self.g = g
        self.parents: dict[Any, set[Any]] = {}
        self.values: dict[Any, list[tuple[Any, Any]]] = {}
        for c, sup in g.subject_objects(RDFS.subClassOf):
            if isinstance(sup, rdflib.URIRef):
                self.parents.setdefault(c, set()).add(sup)
            elif (sup, OWL.hasValue, None) in g:
                prop, val = g.value(sup, OWL.onProperty), g.value(sup, OWL.hasValue)
                if prop is not None and val is not None:
                    self.values.setdefault(c, []).append((prop, val))

    def closure(self, classes: Iterable[Any]) -> list[Any]:
        """Classes and all their superclasses, most specific first (by depth)."""
        seen: dict[Any, int] = {}
        todo = [(c, 0) for c in classes]
        while todo:
            c, d = todo.pop()
            if c in seen and seen[c] <= d:
                continue
            seen[c] = d
            todo += [(p, d + 1) for p in self.parents.get(c, ())]
        return sorted(seen, key=lambda c: (seen[c], str(c)))

    def types(self, ind: Any) -> list[Any]:
        return [t for t in self.g.objects(ind, RDF.type) if isinstance(t, rdflib.URIRef) and t.startswith(str(STAMP))]

    def props(self, node: Any) -> dict[Any, list[Any]]:
        """Values of a node: its own assertions over its classes' restrictions (the most specific class first)."""
        own: dict[Any, list[Any]] = {}
        for p, o in self.g.predicate_objects(node):
            own.setdefault(p, []).append(o)
        merged: dict[Any, list[Any]] = {}
        for c in self.closure(self.types(node)):
            for p, v in self.values.get(c, ()):
                if p in _MULTI:
                    if v not in merged.setdefault(p, []):
                        merged[p].append(v)
                elif p not in merged:
                    merged[p] = [v]
        merged.update(own)
        return merged


def _num(props: dict[Any, list[Any]], prop: Any, default: float = 0.0) -> float:
    vals = props.get(prop)
    if not vals:
        return default
    try:
        return float(vals[0].toPython())
    except (TypeError, ValueError, AttributeError) as exc:
        raise KBError(f"{_local(prop)} must be a number, not {vals[0]!r}") from exc


def _str(props: dict[Any, list[Any]], prop: Any) -> str | None:
    vals = props.get(prop)
    return str(vals[0]) if vals else None


def _rgba(text: str | None, default: tuple[float, ...] = (0.7, 0.7, 0.7, 1.0)) -> tuple[float, ...]:
    if not text:
        return default
    vals = tuple(float(v) for v in text.split())
    if len(vals) != 4:
        raise KBError(f"rgba {text!r} must be four numbers \"r g b a\"")
    return vals


def _pose(p: dict[Any, list[Any]], keys: tuple[str, ...]) -> dict[str, tuple[float, float, float]]:
    x, y, z, r, pi, yw = (_num(p, STAMP[k]) for k in keys)
    return {"xyz": (x, y, z), "rpy": (math.radians(r), math.radians(pi), math.radians(yw))}


def _kind(idx: _Index, node: Any, root: Any, strip: str) -> str:
    for c in idx.closure(idx.types(node)):
        if c != root and root in idx.closure([c]):
            name = _local(c)
            return class_constant(name[: -len(strip)] if name.endswith(strip) else name)
    raise KBError(f"{_local(node)} has no class under stamp:{_local(root)}")


def _part(idx: _Index, node: Any, owner: str) -> dict[str, Any]:
    p = idx.props(node)
    kind = _kind(idx, node, STAMP.ShapePart, "Part")
    out: dict[str, Any] = {
        "name": _local(node), "kind": kind, "pose": _pose(p, ("partX", "partY", "partZ", "partRoll", "partPitch", "partYaw")),
        "size": (_num(p, STAMP.sizeX), _num(p, STAMP.sizeY), _num(p, STAMP.sizeZ)),
        "radius": _num(p, STAMP.radius), "height": _num(p, STAMP.height), "wall": _num(p, STAMP.wall),
        "rgba": _rgba(_str(p, STAMP.rgba)), "side": _str(p, STAMP.side) or "",
    }
    axis = (_num(p, STAMP.jointAxisX), _num(p, STAMP.jointAxisY), _num(p, STAMP.jointAxisZ))
    parent = p.get(STAMP.jointParent)
    if any(axis) or parent:
        out["joint"] = {
            "parent": _local(parent[0]) if parent else "", "axis": axis,
            "lower": math.radians(_num(p, STAMP.jointLower)), "upper": math.radians(_num(p, STAMP.jointUpper)),
            "initial": math.radians(_num(p, STAMP.jointLower)),
            "origin": (_num(p, STAMP.jointX), _num(p, STAMP.jointY), _num(p, STAMP.jointZ)),
        }
    if kind in ("box", "hollow_box") and min(out["size"]) <= 0:
        raise KBError(f"{owner}: part {out['name']} ({kind}) needs sizeX, sizeY and sizeZ > 0")
    if kind in ("cylinder", "hollow_cylinder") and (out["radius"] <= 0 or out["height"] <= 0):
        raise KBError(f"{owner}: part {out['name']} ({kind}) needs radius and height > 0")
    if kind == "sphere" and out["radius"] <= 0:
        raise KBError(f"{owner}: part {out['name']} (sphere) needs a radius > 0")
    return out


def _affordance(idx: _Index, node: Any, owner: str) -> dict[str, Any]:
    p = idx.props(node)
    kind = affordance_kind(_local(next(c for c in idx.closure(idx.types(node)) if c != STAMP.Affordance and STAMP.Affordance in idx.closure([c]))))
    size = (_num(p, STAMP.boxSizeX), _num(p, STAMP.boxSizeY), _num(p, STAMP.boxSizeZ))
    if min(size) <= 0:
        raise KBError(f"{owner}: affordance {_local(node)} needs boxSizeX, boxSizeY and boxSizeZ > 0")
    on = p.get(STAMP.onPart)
    classes = idx.closure(idx.types(node))
    holdable = any(_true(v) for c in classes for v in idx.g.objects(c, STAMP.handGrasp))
    spills = any(_true(v) for c in classes for v in idx.g.objects(c, STAMP.spills))
    return {"name": _local(node), "kind": kind, "pose": _pose(p, ("boxX", "boxY", "boxZ", "boxRoll", "boxPitch", "boxYaw")),
            "size": size, "part": _local(on[0]) if on else "", "side": _str(p, STAMP.side) or "",
            "holdable": holdable, "round": any(_true(v) for v in p.get(STAMP.boxRound, ())), "spills": spills}


def _true(value: Any) -> bool:
    """An ontology boolean (``true``, ``"true"``, 1)."""
    v = value.toPython() if isinstance(value, rdflib.Literal) else value
    return v is True or str(v).lower() in ("true", "1")


def scene_description(graph: rdflib.Graph, scene: str) -> dict[str, Any]:
    """The scene's bodies and robot start as the plain dict of this module's docstring.

    :param graph: core + geometry + scene triples (``load_scene_graph`` or the KnowledgeManager's graph)
    :param scene: the scene's name (kept in the dict)
    :raises KBError: an individual with a pose but no shape, a part or affordance without dimensions
    """
    idx = _Index(graph)
    robot_classes = {STAMP.Robot, STAMP.RobotHand, STAMP.RobotBase}
    bodies = []
    robot = {"name": "robot", "base": (0.0, 0.0, 0.0)}
    for ind in sorted(set(graph.subjects(STAMP.posX, None)), key=str):
        if not isinstance(ind, rdflib.URIRef):
            continue
        name = _local(ind)
        classes = idx.closure(idx.types(ind))
        p = idx.props(ind)
        if robot_classes & set(classes):
            robot = {"name": name, "base": (_num(p, STAMP.posX), _num(p, STAMP.posY), math.radians(_num(p, STAMP.yaw)))}
            continue
        # Name order: rdflib's set order varies between runs, and the build order changes the physics.
        parts = sorted((_part(idx, n, name) for n in p.get(STAMP.hasShapePart, [])), key=lambda d: d["name"])
        if not parts:
            raise KBError(f"{name} ({', '.join(_local(c) for c in idx.types(ind))}) has a pose but no shape parts: "
                          "give its class stamp:hasShapePart restrictions in kb/geometry.ttl")
        affs = sorted((_affordance(idx, n, name) for n in p.get(STAMP.hasAffordance, [])), key=lambda d: d["name"])
        is_drink = STAMP.Drink in classes
        particles = int(_num(p, STAMP.liquidParticles))
        contains = p.get(STAMP.contains)
        liquid = _local(contains[0]) if contains else (name if is_drink else None)
        extra: dict[str, Any] = {}
        if liquid is not None:
            liquid_props = p if liquid == name else idx.props(STAMP[liquid])
            rgba = _str(liquid_props, STAMP.rgba)
            if rgba:
                extra["liquid_rgba"] = _rgba(rgba)
        door = p.get(STAMP.doorPart)
        if door:
            extra["door_part"] = _local(door[0])
        on = p.get(STAMP.locatedOn)
        if on:
            extra["located_on"] = _local(on[0])
        located = p.get(STAMP.locatedIn)
        door_angle = p.get(STAMP.doorAngle)
        bodies.append({
            "name": name, "classes": tuple(sorted(class_constant(_local(c)) for c in classes)),
            "pose": _pose(p, ("posX", "posY", "posZ", "roll", "pitch", "yaw")),
            "parts": parts, "affordances": affs,
            "mass": _num(p, STAMP.massKg), "friction": _num(p, STAMP.friction, 0.8),
            "liquid": liquid, "liquid_particles": particles,
            "located_in": _local(located[0]) if located else None,
            "door_angle": math.radians(float(door_angle[0].toPython())) if door_angle else None,
            "extends_hand": _str(p, STAMP.extendsHand), "extra": extra,
        })
    return {"name": scene, "bodies": bodies, "robot": robot}
