"""The files the commands ship with, found as package data.

The scenario files the benches run (``case*.toml``, ``fault_*.toml``), the scenes' hand-written
percepts (``--percepts fixture``, the shell's default) and the command corpus (``stamp bench
commands``) are kept in the repository beside the tests that also read them, and ship in the
distribution as the ``stamp.data.scenarios``, ``stamp.data.percepts`` and ``stamp.data.commands``
packages (pyproject's package-dir mapping, as the kb and the rules): one copy of each file.
"""

from __future__ import annotations

from pathlib import Path

from stamp.reasoner.errors import ScenarioError
from stamp.reasoner.paths import packaged


def _folder(package: str) -> Path:
    found = packaged(package)
    if found is None:
        raise ScenarioError(f"package data {package} is not installed (pip install the project)")
    return found


def scenarios_dir() -> Path:
    """The shipped scenario files (``case*.toml``, ``fault_*.toml``)."""
    return _folder("stamp.data.scenarios")


def percepts_dir() -> Path:
    """The scenes' hand-written percept fixtures (``<scene>.lp``)."""
    return _folder("stamp.data.percepts")


def command_corpus() -> Path:
    """The command corpus of ``stamp bench commands``."""
    return _folder("stamp.data.commands") / "corpus.toml"


def fixture_percepts(scene: str) -> list[str]:
    """The hand-written percepts of a scene; a ScenarioError if the scene has none."""
    from stamp.reasoner.knowledge import read_facts  # lazily: the CLI starts without the reasoner

    path = percepts_dir() / f"{scene}.lp"
    if not path.is_file():
        raise ScenarioError(f"no percepts for scene {scene!r}: {path} is missing (run with the simulator)")
    return read_facts(path)


def fixture_percepts_or_none(scene: str, folder: Path | None = None) -> list[str]:
    """The hand-written percepts of a scene (in ``folder``, default the shipped ones); none if absent."""
    from stamp.reasoner.knowledge import read_facts

    path = (folder or percepts_dir()) / f"{scene}.lp"
    return read_facts(path) if path.is_file() else []
