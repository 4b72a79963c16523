"""`stamp shell`: ask the knowledge base (SPARQL) and the last inferred model (ASP), and why.

Built on :class:`cmd.Cmd` with injectable stdin/stdout (tests call ``onecmd``).  Every error is
printed and the shell goes on; names complete with Tab; history comes from readline.
"""

from __future__ import annotations

import cmd
import shlex
from pathlib import Path
from typing import IO, Callable, Sequence

from stamp.reasoner.errors import StampError
from stamp.reasoner.knowledge import Inference, KnowledgeManager, explain, read_facts
from stamp.reasoner.query import ask, prefix_header, sparql

_SPARQL_START = ("select", "ask", "construct", "describe", "prefix", "base")
HISTORY = Path.home() / ".stamp_history"


class KnowledgeShell(cmd.Cmd):
    """Interactive queries over one scene's ontology and inferences.

    :param km: the knowledge manager (its caches are shared)
    :param scene: the scene to start in
    :param percepts: a function scene -> percept facts (the perception source)
    """

    intro = "stamp knowledge shell: `help` lists commands, `help CMD` explains one, `quit` leaves."
    prompt = "stamp> "

    def __init__(
        self,
        km: KnowledgeManager,
        scene: str,
        percepts: Callable[[str], Sequence[str]] = lambda _s: (),
        stdin: IO[str] | None = None,
        stdout: IO[str] | None = None,
    ) -> None:
        super().__init__(stdin=stdin, stdout=stdout)
        if stdin is not None:
            self.use_rawinput = False
        self.km = km
        self.percept_source = percepts
        self.scene = scene
        self.context: list[str] = []
        self.percepts: list[str] = list(percepts(scene))
        self.inference: Inference | None = None
        self._model: list[str] | None = None
        km.scene(scene)  # load now so the first query is quick and a bad scene fails early

    # -- plumbing ---------------------------------------------------------------------------
    def say(self, text: str) -> None:
        self.stdout.write(text.rstrip("\n") + "\n")

    def onecmd(self, line: str) -> bool:
        try:
            return bool(super().onecmd(line))
        except StampError as exc:
            self.say(f"error: {exc}")
        except (ValueError, KeyError) as exc:  # e.g. shlex on an unclosed quote
            self.say(f"error: {exc}")
        return False

    def emptyline(self) -> bool:
        return False

    def default(self, line: str) -> None:
        if line.strip().lower().startswith(_SPARQL_START):
            self.do_sparql(line)
        elif line.strip() == "EOF":
            raise SystemExit
        else:
            self.say(f"unknown command {line.split()[0]!r}: type `help`")

    def _names(self) -> list[str]:
        tr = self.km.scene(self.scene).translation
        preds = {f.split("(", 1)[0] for f in tr.facts}
        return sorted(set(tr.individuals) | set(tr.classes) | preds)

    def completenames(self, text: str, *ignored: object) -> list[str]:
        return super().completenames(text, *ignored)

    def completedefault(self, text: str, line: str, begidx: int, endidx: int) -> list[str]:
        return [n for n in self._names() if n.startswith(text)]

    def _current_model(self) -> list[str]:
        if self._model is None:
            if self.inference is not None:
                self._model = self.km.model(self.inference)
            else:  # states of the scene without a request
                self._model = self.km.solve(self.scene, self.percepts, self.context, shown=False).atoms()
        return self._model

    # -- commands ---------------------------------------------------------------------------
    def do_scene(self, arg: str) -> None:
        """scene [NAME]: show the scene, or switch to NAME (its percepts are read anew)."""
        name = arg.strip()
        if not name:
            self.say(f"scene {self.scene} (scenes: {', '.join(self.km.scenes())})")
            return
        self.km.scene(name)
        self.scene, self.inference, self._model = name, None, None
        self.percepts = list(self.percept_source(name))
        self.say(f"scene {name}: {len(self.percepts)} percept facts")

    def do_percepts(self, arg: str) -> None:
        """percepts [FILE.lp]: show the percept facts, or read them from a file."""
        if arg.strip():
            self.percepts = read_facts(arg.strip())
            self.inference, self._model = None, None
        self.say("\n".join(self.percepts) or "(no percepts)")

    def do_context(self, arg: str) -> None:
        """context [ATOM ...]: show the situation facts, or set them (`context -` clears)."""
        if arg.strip() == "-":
            self.context = []
        elif arg.strip():
            self.context = self.km.check_context(shlex.split(arg))
            for w in self.km._unread(self.context):
                self.say(f"warning: {w}")
        self.inference, self._model = None, None
        self.say(" ".join(self.context) or "(no context facts)")

    def do_infer(self, arg: str) -> None:
        """infer COMMAND: run a command in the scene (e.g. `infer Give me a cup`)."""
        self._model = None
        self.inference = self.km.infer(arg, self.scene, self.percepts, self.context)
        inf = self.inference
        self.say(f"requests:    {' '.join(inf.requests)}")
        if inf.ignored:
            self.say(f"left out:    {' '.join(inf.ignored)} (fillers: English knows them only as adverbs)")
        self.say(f"goal:        {' '.join(inf.goal)}")
        self.say(f"constraints: {' '.join(inf.constraints) or '(none)'}")
        if inf.suitable:
            self.say(f"suitable:    {' '.join(inf.suitable)}")
        self.say(f"states:      {' '.join(inf.states)}")
        for w in inf.warnings:
            self.say(f"warning: {w}")
        self.say(f"({inf.timings['knowledge_reasoning'] * 1000:.1f} ms)")

    def do_ask(self, arg: str) -> None:
        """ask PATTERN: atoms of the last model that match, e.g. `ask graspedBy(H,O)` or `ask isa(O,cup), reachable(O)`."""
        self.say(ask(self._current_model(), arg).format())

    def do_sparql(self, arg: str) -> None:
        """sparql QUERY: a SPARQL query over the ontology (prefixes stamp: rdf: rdfs: owl: xsd: skos: predefined).
        A line starting with SELECT, ASK, CONSTRUCT, DESCRIBE or PREFIX is taken as SPARQL too."""
        self.say(sparql(self.km.scene(self.scene).kb, arg).format())

    def do_prefixes(self, arg: str) -> None:
        """prefixes: the predefined SPARQL prefixes."""
        self.say(prefix_header())

    def do_why(self, arg: str) -> None:
        """why ATOM [DEPTH]: the rules (file:line, comment) and facts that give ATOM, following derived
        atoms DEPTH levels (default 3), e.g. `why constraint(pour_object,target_object,obj_glass)`."""
        words = arg.split()
        depth = 3
        if len(words) > 1 and words[-1].isdigit():
            depth, arg = int(words[-1]), " ".join(words[:-1])
        if self.inference is None:
            self.inference = self.km.infer_states(self.scene, self.percepts, self.context)
        self.say(explain(self.km, arg, self.inference, depth).format())

    def do_classes(self, arg: str) -> None:
        """classes [CLASS]: all classes, or the subclasses of CLASS (ASP names, e.g. `classes cup`)."""
        facts = self.km.scene(self.scene).translation.facts
        root = arg.strip()
        if root:
            names = sorted(f[len("subclass(") : -1].split(",")[0] for f in facts if f.startswith("subclass(") and f.endswith(f",{root})"))
        else:
            names = sorted(f[len("class(") : -1] for f in facts if f.startswith("class("))
        self.say("\n".join(names) or f"(no subclasses of {root})")

    def do_individuals(self, arg: str) -> None:
        """individuals [CLASS]: the individuals of the scene, or those of CLASS (e.g. `individuals drink`)."""
        tr = self.km.scene(self.scene).translation
        root = arg.strip()
        names = sorted(i for i in tr.individuals if not root or f"isa({i},{root})" in tr.by_subject.get(i, ()))
        self.say("\n".join(names) or f"(no individuals of {root})")

    def do_affordances(self, arg: str) -> None:
        """affordances OBJECT: the affordances of an object with their boxes (mm, cdeg, object frame)."""
        tr = self.km.scene(self.scene).translation
        obj = arg.strip()
        facts = self.km.facts_of(self.scene, obj)
        rows = []
        for f in facts:
            if f.startswith("affordance("):
                _, kind, aff = f[len("affordance(") : -1].split(",")
                box = next((b for b in tr.by_subject.get(aff, ()) if b.startswith("box(")), "(no box)")
                rows.append(f"{kind:12s} {aff:22s} {box}")
        self.say("\n".join(rows) or f"{obj} has no affordances")

    def do_facts(self, arg: str) -> None:
        """facts INDIVIDUAL: the ASP facts an individual of the ontology becomes."""
        self.say("\n".join(self.km.facts_of(self.scene, arg.strip())))

    def do_reload(self, arg: str) -> None:
        """reload [kb]: re-read the rule files after an edit (`reload kb`: the ontology too)."""
        self.km.reload_rules()
        if arg.strip() == "kb":
            self.km.reload_kb()
            self.km.scene(self.scene)
        self.inference, self._model = None, None
        self.say("rules reloaded" + (" and ontology" if arg.strip() == "kb" else "") + "; run `infer` again")

    def do_quit(self, arg: str) -> bool:
        """quit: leave the shell."""
        return True

    do_exit = do_quit
    do_EOF = do_quit

    # -- history ----------------------------------------------------------------------------
    def preloop(self) -> None:
        if self.use_rawinput:
            try:
                import readline

                readline.set_completer_delims(" \t\n(),")
                if HISTORY.is_file():
                    readline.read_history_file(str(HISTORY))
            except (ImportError, OSError):
                pass

    def postloop(self) -> None:
        if self.use_rawinput:
            try:
                import readline

                readline.write_history_file(str(HISTORY))
            except (ImportError, OSError):
                pass
