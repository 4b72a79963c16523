"""What the world's helpers (execution, liquids, perception, rendering) read and change of a world.

:class:`stamp.sim.world.World` is built from these helpers and satisfies this protocol; the helpers
depend on the protocol, not on the world module, so the dependency runs one way.
"""

from __future__ import annotations

from typing import Any, Protocol, Sequence

from stamp.sim.bodies import Built
from stamp.sim.robot import Robot
from stamp.sim.types import Pose7


class SimWorld(Protocol):
    """The state and queries of a built scene that the helper modules use."""

    client: Any  # the PyBullet client (stamp.sim.bullet)
    robot: Robot
    robot_id: int
    bodies: dict[str, Built]
    particles: dict[str, list[int]]
    grasps: dict[str, tuple[str, int]]
    grasp_rel: dict[str, Pose7]
    grasp_parent: dict[str, tuple[int, int]]
    grasp_link: dict[str, int]
    sim_time: float
    resting: Any  # stamp.sim.resting.Resting: drinks made static, and where a riding drink's particles are

    def step(self) -> None: ...
    def built(self, name: str) -> Built: ...
    def body_id(self, name: str) -> int: ...
    def body_pose(self, name: str) -> Pose7: ...
    def tool_pose(self, hand: str) -> Pose7: ...
    def part_frame(self, name: str, part: str) -> Pose7: ...
    def affordance_world(self, name: str, affordance: str) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]: ...
    def door_angle(self, name: str) -> float | None: ...
    def held_by(self, hand: str) -> str | None: ...
    def person_reach(self, person: str) -> dict[str, tuple[float, float, float]]: ...
    def person_arm_arc(self, person: str, fractions: Sequence[float] = ...) -> dict[str, list[tuple[float, float, float]]]: ...
