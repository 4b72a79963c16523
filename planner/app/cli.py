"""The ``stamp`` command line (DESIGN.md "The command line").

Each group of subcommands lives in its own ``planner/cli_*.py`` module that exposes
``register(subparsers)``; a subcommand's handler takes the parsed namespace and returns the exit
status: 0 success, 1 the task failed (ended in Standby with a reason), 2 bad input or usage.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from stamp.reasoner.errors import StampError

# Modules that add subcommands; a module that fails to import is reported, not fatal for the others.
_COMMAND_MODULES = (
    "stamp.planner.app.cli_knowledge",  # kb check, rules check, shell, query, ask, bench reasoning
    "stamp.planner.app.cli_task",  # plan, pddl, bench planning
    "stamp.planner.app.cli_sim",  # perceive, render, bench sim
    "stamp.planner.app.cli_motion",  # bench motion
    "stamp.planner.app.cli_run",  # run, scenario, bench cases, bench faults
    "stamp.planner.app.cli_commands",  # bench commands
)


def create_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--kb", metavar="DIR", help="use the ontology in DIR instead of the packaged kb/")
    common.add_argument("--rules", metavar="DIR", help="use the rule files in DIR instead of the packaged rules/")
    common.add_argument("--debug", action="store_true", help="show tracebacks")
    parser = argparse.ArgumentParser(
        prog="stamp",
        description="Social task-and-motion planning for a dual-arm service robot.",
        parents=[common],
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    bench = sub.add_parser("bench", help="benchmarks: print figures and write JSON", parents=[common])
    bench_sub = bench.add_subparsers(dest="kind", metavar="KIND")
    bench_sub.required = True
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(sub, bench_sub, common)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = create_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except StampError as exc:
        if args.debug:
            raise
        print(f"stamp: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("stamp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `stamp plan ... | head`: the reader has gone, nothing is wrong with stamp
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        except (OSError, ValueError, AttributeError):
            pass
        return 0
    except Exception as exc:  # a failure of a module (the simulator, a planner library): said, not dumped
        if args.debug:
            raise
        where = type(exc).__module__.split(".")[0]
        print(f"stamp: error: {type(exc).__name__} in {where}: {exc} (run with --debug for the traceback)", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
