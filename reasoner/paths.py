"""Where the knowledge base and the rule files live.

One function per kind of data, as pyrobosim's ``get_data_folder()``: in a source checkout they are
the top-level ``kb/`` and ``rules/`` folders; in an installed distribution they ship as the
``stamp.data.kb`` and ``stamp.data.rules`` packages. ``--kb DIR`` / ``--rules DIR`` override both.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

_REPO = Path(__file__).resolve().parent.parent


def packaged(name: str) -> Path | None:
    """The folder of an installed data package (``stamp.data.kb``, ...), or None if it is not installed."""
    try:
        spec = importlib.util.find_spec(name)
    except ModuleNotFoundError:
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations)))


def kb_dir(override: str | Path | None = None) -> Path:
    """The ontology folder: ``override`` if given, else the checkout's ``kb/``, else the packaged one."""
    if override is not None:
        return Path(override)
    local = _REPO / "kb"
    if local.is_dir():
        return local
    return packaged("stamp.data.kb") or local


def rules_dir(override: str | Path | None = None) -> Path:
    """The rule folder: ``override`` if given, else the checkout's ``rules/``, else the packaged one."""
    if override is not None:
        return Path(override)
    local = _REPO / "rules"
    if local.is_dir():
        return local
    return packaged("stamp.data.rules") or local
