"""A numpy model of one arm's kinematic chain, for inverse kinematics of many tool poses at once.

PyBullet's IK solves one pose from one seed per call, and a pose the arm cannot take costs it every
iteration of every seed. A look-ahead asks "does any of these poses have a solution?" of dozens of
poses, most of them out of reach; here they are solved together, each from several seeds, as one
batch of damped-least-squares steps. The chain (fixed offsets and joint axes) is read off the robot
model in PyBullet once, with the joints at zero, and its forward kinematics agrees with PyBullet's to
1e-7 m. Answers are only candidates: :meth:`stamp.sim.planning.PlanningScene.ik_many` checks each one
by PyBullet's own forward kinematics before giving it out.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from stamp.sim import bullet

SOLVE_ITERATIONS = 40  # damped-least-squares steps for a batch (a reachable pose converges in about 10-25)
DAMPING = 0.05  # lambda of the damped least squares (rad / m of the error)
MAX_STEP_RAD = 0.4  # largest joint change of one step
CONVERGED_M = 0.003  # a pose is solved within this (and CONVERGED_RAD): the stricter tolerances of the single IK
CONVERGED_RAD = math.radians(3.0)


def _mat(q: Sequence[float]) -> np.ndarray:
    return np.reshape(bullet.pb.getMatrixFromQuaternion(q), (3, 3))


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


class Chain:
    """The revolute joints ``names`` of a robot (each the child of the one before, maybe through fixed
    links) and the tool link after them, as offsets and axes; :meth:`solve` works from the pose of the
    first joint's parent link, read when it is called (the base and the joints before the chain as they are).

    :param client: a PyBullet client; ``body``: the robot's id; ``joints``: their indices in the body;
        ``tool``: the tool link's index; ``lower`` / ``upper``: the joints' limits.
    """

    def __init__(self, client: Any, body: int, joints: Sequence[int], tool: int, lower: Sequence[float],
                 upper: Sequence[float]) -> None:
        self.c, self.body, self.joints, self.tool = client, body, list(joints), tool
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        info = [client.getJointInfo(body, j) for j in self.joints]
        self.root = int(info[0][16])  # the first joint's parent link
        self.axes = [np.asarray(i[13], float) / np.linalg.norm(i[13]) for i in info]  # in the child link's frame
        self._k = [_skew(a) for a in self.axes]
        self._k2 = [k @ k for k in self._k]
        saved = [client.getJointState(body, j)[0] for j in self.joints]
        for j in self.joints:
            client.resetJointState(body, j, 0.0, 0.0)
        frames = [self.link_frame(self.root)] + [self.link_frame(j) for j in self.joints]
        rel = [np.linalg.inv(frames[k]) @ frames[k + 1] for k in range(len(self.joints))]
        self._fixed_r = [m[:3, :3] for m in rel]
        self._fixed_p = [m[:3, 3] for m in rel]
        tool_rel = np.linalg.inv(frames[-1]) @ self.link_frame(tool)
        self._tool_r, self._tool_p = tool_rel[:3, :3], tool_rel[:3, 3]
        for j, v in zip(self.joints, saved):
            client.resetJointState(body, j, v, 0.0)

    def link_frame(self, link: int) -> np.ndarray:
        """A link's URDF frame in the world now, as a 4x4 matrix (-1: the body's base)."""
        if link == -1:
            p, q = self.c.getBasePositionAndOrientation(self.body)
        else:
            s = self.c.getLinkState(self.body, link, computeForwardKinematics=True)
            p, q = s[4], s[5]
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = _mat(q), p
        return m

    def forward(self, root: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For joint values ``q`` (B, n) with the root link at ``root`` (4x4): the joints' origins and axes in
        the world (B, n, 3 each) and the tool's position (B, 3) and rotation (B, 3, 3)."""
        b, n = q.shape
        r = np.broadcast_to(root[:3, :3], (b, 3, 3))
        p = np.broadcast_to(root[:3, 3], (b, 3))
        origins = np.empty((b, n, 3))
        axes = np.empty((b, n, 3))
        for i in range(n):
            p = p + r @ self._fixed_p[i]
            r = r @ self._fixed_r[i]
            origins[:, i] = p
            axes[:, i] = r @ self.axes[i]
            s, c = np.sin(q[:, i])[:, None, None], np.cos(q[:, i])[:, None, None]
            r = r @ (np.eye(3) + s * self._k[i] + (1.0 - c) * self._k2[i])
        return origins, axes, p + r @ self._tool_p, r @ self._tool_r

    def solve(self, targets: Sequence[tuple[Sequence[float], Sequence[float] | None]], seeds: Sequence[Sequence[float]],
              iterations: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint values (P, S, n) reached from each of the S ``seeds`` towards each of the P tool poses
        (position, quaternion xyzw or None for the position alone), within the limits, with the tool's
        distance (m) and turn (rad) from its pose there (P, S each): damped least squares, every pose
        from every seed at once; a pair stops once within CONVERGED_M and CONVERGED_RAD. What comes
        back is where each pair ended, solved or not."""
        n = len(self.joints)
        P, S = len(targets), len(seeds)
        pos = np.repeat(np.asarray([t[0] for t in targets], float), S, 0)
        turn = targets[0][1] is not None if targets else False
        rot = np.repeat(np.asarray([_mat(t[1]) for t in targets]), S, 0) if turn else None
        q = np.tile(np.asarray(seeds, float), (P, 1))
        live = np.arange(P * S)
        eye = np.eye(6 if turn else 3) * DAMPING ** 2
        root = self.link_frame(self.root)
        for _ in range(SOLVE_ITERATIONS if iterations is None else iterations):
            if live.size == 0:
                break
            qa = q[live]
            origins, axes, tp, tr = self.forward(root, qa)
            err_p = pos[live] - tp
            jac = np.cross(axes, tp[:, None, :] - origins)  # (B, n, 3): each joint's effect on the tool point
            done = np.linalg.norm(err_p, axis=1) < CONVERGED_M
            if turn:
                err_r, angle = _rotation_error(rot[live], tr)
                done &= angle < CONVERGED_RAD
                err = np.concatenate([err_p, err_r], 1)
                jac = np.concatenate([jac, axes], 2)
            else:
                err = err_p
            # jac is (B, n, m), the Jacobian transposed: the step is J^T (J J^T + damping^2 I)^-1 err
            step = (jac @ np.linalg.solve(np.transpose(jac, (0, 2, 1)) @ jac + eye, err[..., None]))[..., 0]
            big = np.abs(step).max(axis=1, keepdims=True)
            step *= np.minimum(1.0, MAX_STEP_RAD / np.maximum(big, 1e-12))
            step[done] = 0.0
            # clamped onto the limits every step (clamped only every few steps, as PyBullet's rounds do, more
            # poses end short of their solution here)
            q[live] = np.clip(qa + step, self.lower, self.upper)
            live = live[~done]
        np.clip(q, self.lower, self.upper, out=q)  # (a seed a hair past a limit, solved as it was)
        _, _, tp, tr = self.forward(root, q)
        dist = np.linalg.norm(pos - tp, axis=1)
        angle = _rotation_error(rot, tr)[1] if turn else np.zeros(P * S)
        return q.reshape(P, S, n), dist.reshape(P, S), angle.reshape(P, S)


def _rotation_error(target: np.ndarray, now: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rotation vectors w (B, 3) with target = exp(w) now, and their angles (B,)."""
    e = target @ np.transpose(now, (0, 2, 1))
    cos = np.clip((e[:, 0, 0] + e[:, 1, 1] + e[:, 2, 2] - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    v = np.stack([e[:, 2, 1] - e[:, 1, 2], e[:, 0, 2] - e[:, 2, 0], e[:, 1, 0] - e[:, 0, 1]], 1)
    sin = np.sin(angle)
    w = v * np.where(sin > 1e-6, angle / (2.0 * np.maximum(sin, 1e-12)), 0.5)[:, None]
    flip = angle > math.pi - 1e-3  # half a turn: the axis from the symmetric part (v vanishes)
    for b in np.nonzero(flip)[0]:
        i = int(np.argmax(np.diag(e[b])))
        col = (e[b][:, i] + np.eye(3)[i]) / 2.0
        w[b] = col / max(float(np.linalg.norm(col)), 1e-9) * angle[b]
    return w, angle
