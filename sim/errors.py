"""Errors the simulator raises; ``sim`` imports nothing outside ``sim`` (the planner maps them to StampError)."""

from __future__ import annotations


class SimError(Exception):
    """A scene or model the simulator cannot build or use (bad part kind, missing URDF, unknown body)."""


class SimAssetError(SimError):
    """A model file (URDF) is missing or cannot be loaded; carries the path."""

    def __init__(self, path: str, why: str = "missing") -> None:
        super().__init__(f"robot model {path}: {why}")
        self.path = path
