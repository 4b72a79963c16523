"""Simulator subcommands: `perceive`, `render`, `bench sim`.

`stamp perceive` builds a scene from the knowledge base, prints the percept facts of the simulated
world and the states the reasoner infers from them; `stamp render` draws it; both are how a user
checks a new scene file. The live simulator is also registered as the percept source `sim` of the
knowledge commands (`stamp ask --percepts-from sim ...`).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any, Sequence

from stamp.reasoner.errors import AssetError, KBError, StampError
from stamp.reasoner.paths import kb_dir

DEFAULT_SCENE = "cup_table"


def build_world(scene: str, kb: str | None = None, seed: int | None = None, randomize: float = 0.0, gui: bool = False) -> Any:
    """A World of ``kb/scenes/<scene>.ttl``; simulator errors become StampErrors."""
    from stamp.reasoner.scene import load_scene_graph, scene_description
    from stamp.sim.errors import SimAssetError, SimError
    from stamp.sim.types import SceneSpec
    from stamp.sim.world import World

    spec = SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(kb), scene), scene))
    try:
        return World(spec, seed=seed, randomize=randomize, gui=gui)
    except SimAssetError as exc:
        raise AssetError(str(exc)) from exc
    except SimError as exc:
        raise KBError(f"scene {scene}: {exc}") from exc


def sim_percepts(scene: str, kb: str | None = None, seed: int | None = None, noise: float = 0.0) -> list[str]:
    """Percept facts (clingo text, no dot) of a freshly built scene."""
    world = build_world(scene, kb, seed)
    try:
        return [str(f) for f in world.perceive(noise, seed).facts]
    finally:
        world.close()


def _register_percept_source() -> None:
    try:
        from stamp.planner.app.cli_knowledge import PERCEPT_SOURCES
    except ImportError:  # the knowledge commands are not there: nothing to register with
        return
    PERCEPT_SOURCES.setdefault("sim", lambda scene: sim_percepts(scene))


def _states(args: argparse.Namespace, scene: str, percepts: Sequence[str]) -> tuple[list[str] | None, str]:
    """States inferred by the knowledge manager, or None with the reason it is not available."""
    try:
        from stamp.reasoner.knowledge import KnowledgeManager
    except ImportError as exc:
        return None, f"the knowledge manager is not available ({exc})"
    km = KnowledgeManager(kb_dir=args.kb, rules_dir=args.rules)
    inf = km.infer_states(scene, percepts, tuple(args.context or ()))
    return list(inf.states), ""


def _cmd_perceive(args: argparse.Namespace) -> int:
    scene = args.scene or DEFAULT_SCENE
    world = build_world(scene, args.kb, args.seed, args.randomize)
    try:
        percepts = world.perceive(args.noise, args.seed)
    finally:
        world.close()
    facts = [str(f) for f in percepts.facts]
    print(f"% percepts of scene {scene} (mm, centi-degrees; rules/README.md)")
    for f in facts:
        print(f + ".")
    states, why = _states(args, scene, facts)
    print("% states inferred by rules/states.lp")
    if states is None:
        print(f"% (no states: {why})")
    else:
        for s in states:
            print(s + ".")
    if args.json:
        data = {"scene": scene, "seed": args.seed, "noise": args.noise, "percepts": facts, "states": states, "sim_time": percepts.sim_time}
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    scene = args.scene or DEFAULT_SCENE
    if not args.out.lower().endswith(".png"):
        raise StampError(f"--out {args.out}: expected a .png path")
    world = build_world(scene, args.kb, args.seed, args.randomize)
    try:
        world.render(args.out, size=(args.width, args.height))
    finally:
        world.close()
    print(args.out)
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from stamp.reasoner.kb import scene_names
    from stamp.reasoner.scene import load_scene_graph, scene_description
    from stamp.sim.bench import bench_sim
    from stamp.sim.types import SceneSpec

    if args.trials < 1:
        raise StampError("--trials must be at least 1")
    names = args.scenes or scene_names(kb_dir(args.kb))
    specs = {n: SceneSpec.from_dict(scene_description(load_scene_graph(kb_dir(args.kb), n), n)) for n in names}
    data = {"kind": "sim", "machine": {"platform": platform.platform(), "python": platform.python_version(), "cpus": os.cpu_count()},
            **bench_sim(specs, args.trials)}
    for r in data["per_scene"]:
        print(f"{r['scene']:16s} build {r['build_s'] * 1000:7.1f} ms  perceive {r['perceive_s'] * 1000:6.2f} ms  "
              f"physics {r['steps_per_s']:8.0f} steps/s  ({r['bodies']} bodies, {r['particles']} particles)")
    print(f"physics without particles {data['steps_per_s_without_particles']:.0f} steps/s, "
          f"with particles {data['steps_per_s_with_particles']:.0f} steps/s (medians, 240 Hz steps)")
    for label in ("position", "approach_x"):
        ik = data["ik"][label]
        print(f"IK {label:10s} success {ik['success_rate'] * 100:5.1f}% of {ik['targets']}, median {ik['median_s'] * 1000:.1f} ms")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return 0


def _world_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", metavar="NAME", help=f"kb/scenes/NAME.ttl (default {DEFAULT_SCENE})")
    p.add_argument("--seed", type=int, default=None, help="seed of randomization and perception noise")
    p.add_argument("--randomize", type=float, default=0.0, metavar="F", help="0..1: move movable objects up to F*3 cm, F*8 deg")


def register(sub: Any, bench_sub: Any, common: argparse.ArgumentParser) -> None:
    """Add `perceive`, `render` and `bench sim` to the stamp parser."""
    p = sub.add_parser("perceive", parents=[common], help="percept facts and inferred states of a built scene")
    _world_args(p)
    p.add_argument("--noise", type=float, default=0.0, metavar="M", help="std of position noise on object poses (m)")
    p.add_argument("--context", nargs="*", metavar="ATOM", help="situation facts for the state rules")
    p.add_argument("--json", metavar="PATH", help="also write percepts and states as JSON")
    p.set_defaults(handler=_cmd_perceive)
    r = sub.add_parser("render", parents=[common], help="a picture of the scene (PNG, headless)")
    _world_args(r)
    r.add_argument("--out", required=True, metavar="PATH.png")
    r.add_argument("--width", type=int, default=800)
    r.add_argument("--height", type=int, default=600)
    r.set_defaults(handler=_cmd_render)
    b = bench_sub.add_parser("sim", parents=[common], help="scene build, perception and physics speed")
    b.add_argument("--trials", type=int, default=5)
    b.add_argument("--scenes", nargs="*", metavar="NAME", help="scenes (default all)")
    b.add_argument("--json", metavar="PATH")
    b.set_defaults(handler=_cmd_bench)
    _register_percept_source()


if __name__ == "__main__":  # pragma: no cover
    from stamp.planner.app.cli import main

    sys.exit(main(["perceive", *sys.argv[1:]]))
