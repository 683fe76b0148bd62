"""UR5 forward and analytic inverse kinematics, standard Denavit-Hartenberg, pure numpy.

Link i transforms frame i-1 to frame i as Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
The nominal UR5 table (``DESIGN.md``; Universal Robots' published DH parameters):

    d     = (0.089159, 0, 0, 0.10915, 0.09465, 0.0823) m
    a     = (0, -0.425, -0.39225, 0, 0, 0) m
    alpha = (pi/2, 0, 0, pi/2, -pi/2, 0) rad

:func:`forward` gives the flange (tool0) in the base frame, optionally moved by
a tool offset along the flange's z axis (the TCP). :func:`inverse` solves for
every joint vector reaching a pose, up to eight, and :func:`nearest` picks the
one closest to the current joints.

The inverse follows the usual UR decomposition (shoulder, wrist, elbow), with
frame-1 geometry derived from the table:

1. The wrist centre p_05 = T_06 (0, 0, -d6) lies at distance >= d4 from the base
   z axis: theta1 = atan2(p_y, p_x) +- acos(d4 / r) + pi/2.
2. theta5 = +-acos((p_x sin theta1 - p_y cos theta1 - d4) / d6).
3. theta6 from the base x and y axes seen in the flange frame, divided by
   sin theta5. At the wrist singularity (sin theta5 = 0) the axes of wrist_1
   and wrist_3 are parallel and theta6 is free: it is set to ``singular_theta6``
   and theta2..theta4 take up the rest.
4. In frame 1, frame 4's origin is (a2 c2 + a3 c23, a2 s2 + a3 s23, d4): a planar
   two-link arm gives theta3 = +-acos(...) and theta2; theta4 follows from the
   rotation of T_14, Rz(theta2 + theta3 + theta4) Rx(pi/2).

Each candidate is checked by running :func:`forward` on it; only those that
reproduce the target (within :data:`POSITION_TOLERANCE_M` and
:data:`ROTATION_TOLERANCE`) are returned.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from cavs_tasks.drivers.base import Pose
from cavs_tasks.errors import ModelInputError, SafetyLimitError
from cavs_tasks.kinematics.transforms import check_transform, matrix_to_pose, pose_to_matrix

__all__ = [
    "UR5",
    "UR5_JOINT_NAMES",
    "UrDh",
    "forward",
    "forward_pose",
    "inverse",
    "joint_distance",
    "nearest",
    "unwrap_near",
    "wrap_to_pi",
]

FloatArray = npt.NDArray[np.float64]

#: The UR joint names, base to flange (ur_robot_driver's names).
UR5_JOINT_NAMES: tuple[str, str, str, str, str, str] = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)

#: A candidate IK solution must reproduce the target position this closely, m.
POSITION_TOLERANCE_M = 1e-6
#: ... and its rotation matrix this closely (max abs entry difference).
ROTATION_TOLERANCE = 1e-6
#: acos/asin arguments up to this far beyond +-1 are rounding at the edge of
#: the workspace and are taken as +-1; further beyond, the branch has no solution.
_ACOS_SLACK = 1e-9
#: |sin theta5| below this is the wrist singularity, where theta6 is set to 0.
_WRIST_SINGULAR = 1e-9
#: Two solutions closer than this (rad, every joint) are one.
_DUPLICATE_RAD = 1e-7

_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


@dataclass(frozen=True)
class UrDh:
    """The DH lengths of a UR arm, m; alpha is the UR family's (pi/2, 0, 0, pi/2, -pi/2, 0).

    Raises:
        ModelInputError: If a length is not finite, or d4 or d6 is not positive
            (the decomposition divides by them).
    """

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float

    def __post_init__(self) -> None:
        for name in ("d1", "a2", "a3", "d4", "d5", "d6"):
            if not math.isfinite(getattr(self, name)):
                raise ModelInputError(f"dh.{name}", "a finite length in m", getattr(self, name))
        for name in ("d4", "d6"):
            if not getattr(self, name) > 0:
                raise ModelInputError(f"dh.{name}", "a positive length in m", getattr(self, name))
        if self.a2 == 0 or self.a3 == 0:
            raise ModelInputError("dh.a2/a3", "non-zero upper-arm and forearm lengths", 0.0)

    @property
    def d(self) -> tuple[float, float, float, float, float, float]:
        """Link offsets d_1..d_6, m."""
        return (self.d1, 0.0, 0.0, self.d4, self.d5, self.d6)

    @property
    def a(self) -> tuple[float, float, float, float, float, float]:
        """Link lengths a_1..a_6, m."""
        return (0.0, self.a2, self.a3, 0.0, 0.0, 0.0)


#: The nominal UR5 (DESIGN.md; UR's published DH table).
UR5 = UrDh(d1=0.089159, a2=-0.425, a3=-0.39225, d4=0.10915, d5=0.09465, d6=0.0823)


def wrap_to_pi(angles: npt.ArrayLike) -> FloatArray:
    """Angles wrapped into (-pi, pi], rad."""
    a = np.asarray(angles, dtype=np.float64)
    wrapped = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    # np.mod may round a tiny negative remainder up to 2 pi, giving -pi: fold it to +pi.
    return np.where(wrapped <= -np.pi, wrapped + 2.0 * np.pi, wrapped)


def _joints(joints: npt.ArrayLike, field: str = "joints") -> FloatArray:
    q = np.asarray(joints, dtype=np.float64)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ModelInputError(field, "6 finite joint angles in rad", q.tolist())
    return q


def _link(theta: float, i: int, dh: UrDh) -> FloatArray:
    """A_i = Rz(theta) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(_ALPHA[i]), math.sin(_ALPHA[i])
    a, d = dh.a[i], dh.d[i]
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _tool(tool_z_m: float) -> FloatArray:
    if not math.isfinite(tool_z_m):
        raise ModelInputError("tool_z_m", "a finite tool offset in m", tool_z_m)
    t = np.eye(4)
    t[2, 3] = tool_z_m
    return t


def forward(joints: npt.ArrayLike, dh: UrDh = UR5, tool_z_m: float = 0.0) -> FloatArray:
    """The flange (or TCP) in the base frame, a 4 x 4 transform.

    Args:
        joints: The six joint angles, rad, in :data:`UR5_JOINT_NAMES` order.
        dh: The arm's DH lengths.
        tool_z_m: TCP offset along the flange z axis, m (0: the flange itself).

    Raises:
        ModelInputError: If ``joints`` is not six finite angles.
    """
    q = _joints(joints)
    transform = np.eye(4)
    for i in range(6):
        transform = transform @ _link(float(q[i]), i, dh)
    return transform @ _tool(tool_z_m)


def forward_pose(joints: npt.ArrayLike, dh: UrDh = UR5, tool_z_m: float = 0.0) -> Pose:
    """:func:`forward` as a :class:`~cavs_tasks.drivers.base.Pose`."""
    return matrix_to_pose(forward(joints, dh, tool_z_m))


def _acos(value: float) -> float | None:
    """acos with rounding slack at +-1; None when the argument is out of range."""
    if abs(value) > 1.0 + _ACOS_SLACK:
        return None
    return math.acos(max(-1.0, min(1.0, value)))


def _candidates(t06: FloatArray, dh: UrDh, singular_theta6: float) -> list[tuple[float, ...]]:
    """Every joint vector the decomposition produces for the flange pose t06."""
    p05 = t06 @ np.array([0.0, 0.0, -dh.d6, 1.0])
    r = math.hypot(p05[0], p05[1])
    if r == 0.0:
        return []
    phi = _acos(dh.d4 / r)
    if phi is None:
        return []
    psi = math.atan2(p05[1], p05[0])
    rot, p06 = t06[:3, :3], t06[:3, 3]
    out: list[tuple[float, ...]] = []
    for theta1 in {psi + phi + math.pi / 2, psi - phi + math.pi / 2}:
        s1, c1 = math.sin(theta1), math.cos(theta1)
        acos5 = _acos((p06[0] * s1 - p06[1] * c1 - dh.d4) / dh.d6)
        if acos5 is None:
            continue
        for theta5 in {acos5, -acos5}:
            s5 = math.sin(theta5)
            if abs(s5) < _WRIST_SINGULAR:
                theta6 = singular_theta6
            else:
                theta6 = math.atan2(
                    (-rot[0, 1] * s1 + rot[1, 1] * c1) / s5, (rot[0, 0] * s1 - rot[1, 0] * c1) / s5
                )
            t01 = _link(theta1, 0, dh)
            t46 = _link(theta5, 4, dh) @ _link(theta6, 5, dh)
            t14 = np.linalg.inv(t01) @ t06 @ np.linalg.inv(t46)
            x, y = float(t14[0, 3]), float(t14[1, 3])
            acos3 = _acos((x * x + y * y - dh.a2**2 - dh.a3**2) / (2 * dh.a2 * dh.a3))
            if acos3 is None:
                continue
            for theta3 in {acos3, -acos3}:
                theta2 = math.atan2(y, x) - math.atan2(
                    dh.a3 * math.sin(theta3), dh.a2 + dh.a3 * math.cos(theta3)
                )
                theta234 = math.atan2(t14[1, 0], t14[0, 0])
                theta4 = theta234 - theta2 - theta3
                out.append((theta1, theta2, theta3, theta4, theta5, theta6))
    return out


def inverse(
    target: Pose | npt.ArrayLike,
    dh: UrDh = UR5,
    tool_z_m: float = 0.0,
    singular_theta6: float = 0.0,
) -> FloatArray:
    """Every joint vector that puts the flange (or TCP) at ``target``.

    Args:
        target: The pose in the base frame, a Pose or a 4 x 4 rigid transform.
        dh: The arm's DH lengths.
        tool_z_m: TCP offset along the flange z axis, m; ``target`` is then the TCP.
        singular_theta6: wrist_3 angle to use at the wrist singularity (sin theta5
            = 0), where it is free, rad. Pass the current wrist_3 angle to keep it still.

    Returns:
        An N x 6 array, 1 <= N <= 8, each row in (-pi, pi] and in
        :data:`UR5_JOINT_NAMES` order; rows are distinct and each reproduces
        the target by :func:`forward`.

    Raises:
        ModelInputError: If a 4 x 4 ``target`` is not a finite rigid transform.
        SafetyLimitError: If no joint vector reaches the target (out of reach,
            or its wrist centre within d4 of the base axis); the message names it.
    """
    if isinstance(target, Pose):
        wanted = pose_to_matrix(target)
    else:
        wanted = check_transform(target, "ik.target")
    t06 = wanted @ np.linalg.inv(_tool(tool_z_m))
    solutions: list[FloatArray] = []
    if not math.isfinite(singular_theta6):
        raise ModelInputError("singular_theta6", "a finite angle in rad", singular_theta6)
    for candidate in _candidates(t06, dh, singular_theta6):
        q = wrap_to_pi(candidate)
        reached = forward(q, dh, tool_z_m)
        if np.max(np.abs(reached[:3, 3] - wanted[:3, 3])) > POSITION_TOLERANCE_M:
            continue
        if np.max(np.abs(reached[:3, :3] - wanted[:3, :3])) > ROTATION_TOLERANCE:
            continue
        if any(np.max(np.abs(wrap_to_pi(q - s))) < _DUPLICATE_RAD for s in solutions):
            continue
        solutions.append(q)
    if not solutions:
        pose = matrix_to_pose(wanted)
        raise SafetyLimitError(
            "ik.target",
            "a pose the arm can reach",
            {"position": pose.position, "orientation": pose.orientation},
            detail=f"no inverse-kinematics solution with tool_z_m={tool_z_m}",
        )
    return np.array(solutions)


def joint_distance(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """Euclidean distance between two joint vectors, each joint difference wrapped, rad."""
    return float(np.linalg.norm(wrap_to_pi(_joints(a, "joints") - _joints(b, "current_joints"))))


def nearest(
    solutions: npt.ArrayLike | Sequence[Sequence[float]], current_joints: npt.ArrayLike
) -> FloatArray:
    """The solution nearest ``current_joints`` by :func:`joint_distance` (first on ties).

    Args:
        solutions: N x 6 joint vectors, rad (as :func:`inverse` returns them).
        current_joints: The arm's joints now, rad (any range: distances wrap).

    Returns:
        A copy of the chosen row, unchanged (in the range it was given in).

    Raises:
        ModelInputError: If there are no solutions or a row or the current
            joints are not six finite angles.
    """
    rows = np.asarray(solutions, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[0] == 0:
        raise ModelInputError("solutions", "an N x 6 array with N >= 1", rows.shape)
    current = _joints(current_joints, "current_joints")
    distances = [joint_distance(row, current) for row in rows]
    return np.array(rows[int(np.argmin(distances))])


def unwrap_near(joints: npt.ArrayLike, reference: npt.ArrayLike) -> FloatArray:
    """``joints`` shifted by whole turns to lie within pi of ``reference``, joint by joint.

    UR joints turn +-2 pi; a solution in (-pi, pi] may be a full turn away from
    where the arm is. This gives the equivalent vector the arm reaches by the
    shortest motion of each joint.

    Raises:
        ModelInputError: If either is not six finite angles.
    """
    ref = _joints(reference, "reference")
    return ref + wrap_to_pi(_joints(joints) - ref)
