"""The knowledge manager (paper Sec. 2.2.1): command + percepts + situation -> states, goal, constraints.

The system calls :class:`KnowledgeManager`; everything it decides comes from ``kb/`` and
``rules/``.  An ontology is loaded once per scene and its ASP facts are cached, so an inference
only parses the command, adds percept/context facts and solves (a few milliseconds).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Sequence

import rdflib

from stamp.reasoner import atoms, grammar
from stamp.reasoner.command import Lexicon
from stamp.reasoner.errors import FactError, GoalError, KBError, QueryError, RuleError
from stamp.reasoner.facts import Translation, translate
from stamp.reasoner.kb import KB, kb_files, load_kb, parse_files, scene_names
from stamp.reasoner.paths import kb_dir as default_kb_dir
from stamp.reasoner.paths import rules_dir as default_rules_dir
from stamp.reasoner.slicing import state_slice
from stamp.reasoner.solver import Session, SolveResult, parse_fact, parse_files as parse_rule_files, parse_program

if TYPE_CHECKING:
    from stamp.reasoner.explain import Explanation

# The rule files of knowledge reasoning, in load order (the planner's files are the planner's).
INFERENCE_RULES = ("states.lp", "goals.lp", "social.lp")
_NAME = re.compile(r"\b([a-z_][A-Za-z0-9_']*)\s*\(")


@dataclass(frozen=True)
class Inference:
    """One answer of the knowledge manager (atoms in clingo text form, sorted)."""

    command: str
    scene: str
    context: tuple[str, ...]
    requests: tuple[str, ...]
    states: tuple[str, ...]
    goal: tuple[str, ...]  # the goal states, e.g. "graspedBy(obj_human,obj_cup)"
    constraints: tuple[str, ...]  # "constraint(Action,Key,Value)"
    suitable: tuple[str, ...]  # "suitable(Drink,Cup)"
    targets: tuple[str, ...]  # "target(Class,Individual)": what each request resolved to
    percepts: tuple[str, ...]
    facts: tuple[str, ...]  # the ontology facts the rules read
    timings: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()  # e.g. a context fact no rule reads (a typo?)
    ignored: tuple[str, ...] = ()  # words of the command left out as fillers ("quickly")
    feedback: tuple[str, ...] = ()  # what the executive said failed in this command (failed/4, motion_failure/3, ...)

    def to_dict(self) -> dict[str, object]:
        """The keys DESIGN.md gives for ``--json`` (reasoning part)."""
        return {
            "command": self.command,
            "scene": self.scene,
            "context": list(self.context),
            "requests": list(self.requests),
            "goal": list(self.goal),
            "states": list(self.states),
            "constraints": list(self.constraints),
            "suitable": list(self.suitable),
            "targets": list(self.targets),
            "timings": dict(self.timings),
            "warnings": list(self.warnings),
            "ignored": list(self.ignored),
        }


@dataclass
class SceneKnowledge:
    """A loaded scene: the ontology stores, its translation and the facts the rules read."""

    kb: KB
    translation: Translation
    solver_facts: tuple[str, ...]
    solver_text: str
    solver_program: list = field(default_factory=list)  # solver_text parsed once (clingo AST)


class KnowledgeManager:
    """Load the ontology once per scene, parse commands, infer states, goals and constraints.

    :param kb_dir: the ontology folder (default: the packaged ``kb/``)
    :param rules_dir: the rule folder (default: the packaged ``rules/``)
    """

    def __init__(self, kb_dir: str | Path | None = None, rules_dir: str | Path | None = None) -> None:
        self.kb_dir = default_kb_dir(kb_dir)
        self.rules_dir = default_rules_dir(rules_dir)
        self._scenes: dict[str, SceneKnowledge] = {}
        self._lexicon: Lexicon | None = None
        self.last: Inference | None = None
        self.reload_rules()

    # -- rules ------------------------------------------------------------------------------
    @property
    def rule_files(self) -> list[Path]:
        return [self.rules_dir / name for name in INFERENCE_RULES]

    def reload_rules(self) -> None:
        """Re-read the rule files (after an edit): check they exist and note the predicates they use."""
        missing = [p for p in self.rule_files if not p.is_file()]
        if missing:
            raise RuleError(
                f"rule file{'s' if len(missing) > 1 else ''} missing in {self.rules_dir}: " + ", ".join(p.name for p in missing)
            )
        # Parsed once: a session then adds statements instead of re-parsing the files (~1.5 ms).
        self._rules = parse_rule_files(self.rule_files)
        self._state_rules = state_slice(self._rules) or self._rules  # what the states alone need
        self._text = "\n".join(p.read_text(encoding="utf-8") for p in self.rule_files)
        self._used = set(_NAME.findall(self._text))
        for sk in self._scenes.values():
            self._select_facts(sk)

    def _select_facts(self, sk: SceneKnowledge) -> None:
        # Only the facts whose predicate some rule reads go to the solver: a small ground program.
        used = tuple(f for f in sk.translation.facts if f.split("(", 1)[0] in self._used)
        sk.solver_facts = used
        sk.solver_text = "".join(f"{f}.\n" for f in used)
        sk.solver_program = parse_program(sk.solver_text)

    # -- ontology ---------------------------------------------------------------------------
    def scenes(self) -> list[str]:
        """The scene names of the kb folder."""
        return scene_names(self.kb_dir)

    def scene(self, name: str) -> SceneKnowledge:
        """The loaded scene (loaded on first use, then cached)."""
        if name not in self._scenes:
            kb = load_kb(self.kb_dir, name)
            sk = SceneKnowledge(kb, translate(kb.graph), (), "")
            self._select_facts(sk)
            self._scenes[name] = sk
        return self._scenes[name]

    def reload_kb(self) -> None:
        """Forget loaded scenes and words (after an ontology edit)."""
        self._scenes.clear()
        self._lexicon = None

    def load_seconds(self, scene: str) -> float:
        return self.scene(scene).kb.load_s

    @property
    def lexicon(self) -> Lexicon:
        """The words of the core ontology (any loaded scene's graph, else the T-box alone)."""
        if self._lexicon is None:
            graph: rdflib.Graph
            if self._scenes:
                graph = next(iter(self._scenes.values())).kb.graph
            else:
                graph = parse_files(kb_files(self.kb_dir, None))
            self._lexicon = Lexicon.from_graph(graph)
        return self._lexicon

    def ontology_facts(self, scene: str) -> list[str]:
        """Every ASP fact the scene's ontology becomes (the solver reads the subset its rules use)."""
        return list(self.scene(scene).translation.facts)

    def facts_of(self, scene: str, individual: str) -> list[str]:
        """The ASP facts about one individual (``obj_mug`` -> ``isa(obj_mug,mug)``, ...)."""
        tr = self.scene(scene).translation
        if individual not in tr.by_subject:
            raise KBError(f"no individual {individual!r} in scene {scene!r}; it has: {', '.join(sorted(tr.individuals))}")
        return list(tr.by_subject[individual])

    # -- commands ---------------------------------------------------------------------------
    def parse_command(self, text: str) -> list[str]:
        """``"Give me a coffee"`` -> ``["request(give,coffee)"]`` (CommandError if not understood).

        Adjectives and place phrases add ``request_kind/2`` and ``request_place/3`` facts
        (stamp.reasoner.grammar); every fact is input of the inference rules.
        """
        return grammar.parse(self.lexicon, text)

    # -- inference --------------------------------------------------------------------------
    def _session(self, sk: SceneKnowledge, percepts: Sequence[str], extra: Iterable[str], states_only: bool = False) -> Session:
        s = Session()
        s.add_statements(self._state_rules if states_only else self._rules, self.rule_files)
        s.add_statements(sk.solver_program)
        text = "\n".join(p.strip() if p.strip().endswith(".") else p.strip() + "." for p in percepts if p.strip())
        try:
            s.add(text)
        except RuleError:
            for p in percepts:  # find the malformed one and say which
                if p.strip():
                    try:
                        parse_fact(p)
                    except FactError as exc:
                        raise FactError(f"percept: {exc}") from exc
            raise
        s.add_facts(extra)
        return s

    @staticmethod
    def check_context(context: Sequence[str]) -> list[str]:
        """Validate situation facts (each a ground atom) and return them in clingo text form."""
        out = []
        for c in context:
            try:
                out.append(str(parse_fact(c)))
            except FactError as exc:
                raise FactError(f"context fact {c!r}: {exc}") from exc
        return out

    def _unread(self, context: Sequence[str]) -> list[str]:
        """Context facts whose predicate no inference rule mentions (probably a typo)."""
        out = []
        for c in context:
            name = c.split("(", 1)[0]
            if name not in self._used and not re.search(rf"\b{re.escape(name)}\b", self._text):
                out.append(f"context fact {c!r}: no rule reads {name!r}, so it changes nothing")
        return out

    def solve(self, scene: str, percepts: Sequence[str], facts: Iterable[str], shown: bool = True) -> SolveResult:
        """Solve the inference rules over the scene's ontology facts, ``percepts`` and ``facts``."""
        s = self._session(self.scene(scene), percepts, facts)
        s.ground()
        return s.solve_or_raise(shown=shown)

    def infer(self, command: str, scene: str, percepts: Iterable[str], context: Sequence[str] = (),
              feedback: Sequence[str] = ()) -> Inference:
        """States, goal and social constraints for a command in a scene.

        :param command: the user's words ("Give me a cup")
        :param scene: a scene name (``kb/scenes/<scene>.ttl``)
        :param percepts: percept facts (rules/README.md vocabulary), strings
        :param context: situation facts a user states (``"respectful(obj_human)"``)
        :param feedback: what failed earlier in this command (the executive's ``failed/4``,
            ``motion_failure/3``, ... of rules/README.md): a social rule may change its mind on it
        :raises CommandError: the words are not understood
        :raises GoalError: nothing in the scene matches the request (the robot goes to Standby)
        """
        load = self._ensure_loaded(scene, words=True)
        t0 = time.perf_counter()
        understood = grammar.understand(self.lexicon, command)
        inf, unmet = self._infer(command, understood.facts(), scene, percepts, context, t0, load, understood.ignored,
                                 tuple(feedback))
        if not inf.goal:
            raise GoalError(self._why_no_goal(inf, unmet))
        return inf

    def infer_states(self, scene: str, percepts: Iterable[str], context: Sequence[str] = ()) -> Inference:
        """The states of a scene without a request (no goal, no constraints): for `ask` and `why`."""
        load = self._ensure_loaded(scene)
        return self._infer("", [], scene, percepts, context, time.perf_counter(), load)[0]

    def check_states(self, scene: str, percepts: Iterable[str], requests: Sequence[str] = (), context: Sequence[str] = (),
                     feedback: Sequence[str] = ()) -> Inference:
        """The states alone, from the rules the states depend on (:func:`stamp.reasoner.slicing.state_slice`):
        the checks of each action's preconditions and effects between two plans. Its goal and constraints
        are empty (the plan's stay as they were); the states are those :meth:`infer` gives."""
        load = self._ensure_loaded(scene)
        return self._infer("", list(requests), scene, percepts, context, time.perf_counter(), load, (), tuple(feedback),
                           states_only=True)[0]

    def _ensure_loaded(self, scene: str, words: bool = False) -> float:
        """Load the scene and the words if not yet done; the seconds it took (0 when cached).

        Kept out of ``knowledge_reasoning``: the ontology (and, for a command, the dictionary of
        word forms) is loaded once, reasoning happens per request.
        """
        t = time.perf_counter()
        self.scene(scene)
        if words:
            self.lexicon.prepare()
        else:
            _ = self.lexicon
        return time.perf_counter() - t

    def _infer(self, command: str, requests: list[str], scene: str, percepts: Iterable[str], context: Sequence[str],
               t0: float, load: float, ignored: tuple[str, ...] = (), feedback: tuple[str, ...] = (),
               states_only: bool = False) -> tuple[Inference, list[str]]:
        ctx = self.check_context(context)
        t1 = time.perf_counter()
        sk = self.scene(scene)
        plist = tuple(str(p).strip().rstrip(".") for p in percepts if str(p).strip())
        s = self._session(sk, plist, [*requests, *ctx, *feedback], states_only)
        t2 = time.perf_counter()
        s.ground()
        res = s.solve_or_raise()
        t3 = time.perf_counter()
        parts = atoms.classify(res.symbols)
        timings = {
            "ontology_load_s": load,
            "parse_s": t1 - t0,
            "setup_s": t2 - t1,
            "ground_s": s.timings["ground_s"],
            "solve_s": s.timings["solve_s"],
            "knowledge_reasoning": t3 - t0,
        }
        inf = Inference(
            command, scene, tuple(ctx), tuple(requests), tuple(parts["states"]), tuple(parts["goal"]),
            tuple(parts["constraints"]), tuple(parts["suitable"]), tuple(parts["targets"]), plist,
            sk.solver_facts, timings, tuple(self._unread(ctx)), ignored, feedback,
        )
        self.last = inf
        return inf, parts["unmet"]

    def _why_no_goal(self, inf: Inference, unmet: list[str]) -> str:
        tr = self.scene(inf.scene).translation
        things = sorted(
            i for i in tr.individuals if f"isa({i},object)" in tr.by_subject.get(i, ()) or f"isa({i},drink)" in tr.by_subject.get(i, ())
        )
        reasons = []
        lx = self.lexicon
        for u in unmet:
            _, (cls, why) = atoms.split_atom(u)
            word = lx.label(cls) if cls in lx.class_labels else (" ".join(tr.labels.get(tr.classes.get(cls, ""), ())[:1]) or cls)
            asked = [atoms.split_atom(r) for r in inf.requests]
            if why == "not_of_kind":
                kinds = " and ".join(f"a {lx.label(a[1])}" for n, a in asked if n == atoms.REQUEST_KIND and a[0] == cls)
                reasons.append(f"no {word} in scene {inf.scene!r} is {kinds}")
            elif why == "not_there":
                places = " or ".join(dict.fromkeys(f"{lx.relation(a[1])} a {lx.label(a[2])}" for n, a in asked
                                                   if n == atoms.REQUEST_PLACE and a[0] == cls))
                reasons.append(f"no {word} in scene {inf.scene!r} is {places}")
            elif why == "nothing_in_scene":
                reasons.append(f"nothing in scene {inf.scene!r} is a {word}")
            elif why == "cannot_be_carried":
                reasons.append(f"the {word} in scene {inf.scene!r} cannot be carried")
            elif why == "not_a_thing":
                reasons.append(f"a {word} is not something the robot can bring")
            elif why == "no_person":
                reasons.append(f"no person in scene {inf.scene!r} to give the {word} to")
            else:
                reasons.append(f"{word}: {why}")
        reason = "; ".join(reasons) or "the rules infer no goal"
        return f"no goal for {inf.command!r}: {reason} (the scene has: {', '.join(things)}); back to Standby"

    def constraints_for_plan(self, inference: Inference, compound_plan: Sequence[str]) -> list[atoms.BoundConstraint]:
        """Bind the inferred constraints to the steps of a compound plan (paper: GetConstraints).

        :param compound_plan: action atoms in order (``"hold_object(right_hand,obj_cup)"`` or
            ``"occurs(hold_object(right_hand,obj_cup),1)"``)
        :returns: one :class:`BoundConstraint` per step and constraint that applies to it
        """
        facts = [*inference.requests, *inference.context, *inference.feedback, *atoms.plan_facts(compound_plan)]
        res = self.solve(inference.scene, inference.percepts, facts)
        return atoms.bound_constraints(a for a in res.atoms() if a.startswith(atoms.BOUND + "("))

    def explain(self, atom: str, inference: Inference | None = None, depth: int = 3) -> "Explanation":
        """Why ``atom`` holds (see :func:`explain`): rules with file:line and comment, and their facts."""
        return explain(self, atom, inference, depth)

    def model(self, inference: Inference | None = None) -> list[str]:
        """Every atom of an inference's model (inputs and derived) plus all ontology facts, for queries."""
        inf = inference or self.last
        if inf is None:
            raise RuleError("nothing inferred yet: run a command first")
        res = self.solve(inf.scene, inf.percepts, [*inf.requests, *inf.context], shown=False)
        return sorted(set(res.atoms()) | set(self.scene(inf.scene).translation.facts))


def read_facts(path: str | Path) -> list[str]:
    """The ground facts of a ``.lp`` file (e.g. hand-written percepts), in clingo text form.

    :raises RuleError: when the file does not parse (``file:line:col: message``)
    """
    s = Session([Path(path)])
    s.ground()
    return s.solve_or_raise(shown=False).atoms()


def explain(km: KnowledgeManager, atom: str, inference: Inference | None = None, depth: int = 3) -> "Explanation":
    """Why an atom holds in an inference: the rules (file:line, comment) and the facts they used.

    :param atom: a ground atom, e.g. ``constraint(pour_object,target_object,obj_glass)``
    :param inference: the inference to explain (default: the manager's last one)
    :param depth: how many levels of derived atoms to explain in turn
    """
    from stamp.reasoner.explain import check_ground, explain_from_model, inputs_reached, probe_program, rules_of

    target = check_ground(atom)
    inf = inference or km.last
    if inf is None:
        raise RuleError("nothing inferred yet: run a command first")
    rules = rules_of(km.rule_files)
    program = probe_program(rules)
    s = km._session(km.scene(inf.scene), inf.percepts, [*inf.requests, *inf.context])
    s.add(program)
    s.ground()
    res = s.solve_or_raise(shown=False)
    sources = {f: "ontology" for f in inf.facts}
    sources.update({p: "percept" for p in inf.percepts})
    sources.update({c: "context" for c in inf.context})
    sources.update({r: "command" for r in inf.requests})
    model_atoms = {str(x) for x in res.symbols}
    if target not in model_atoms and not inf.requests:
        needs = inputs_reached(rules, atoms.split_atom(target)[0], atoms.COMMAND_FACTS)
        if needs:
            raise QueryError(
                f"{target} depends on what a command asks for (the rules reach it from the command's"
                f" {', '.join(needs)} facts) and no command was given: add --command \"CMD\" to `stamp why`"
                " (e.g. --command \"Give me a cup\"), or run `infer CMD` first in the shell"
            )
    return explain_from_model(target, model_atoms, rules, res.symbols, sources, depth)
