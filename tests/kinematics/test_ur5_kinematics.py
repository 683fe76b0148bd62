"""UR5 forward/inverse kinematics: hand-derived values, round trips, nearest choice, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cavs_tasks.drivers.base import Pose
from cavs_tasks.errors import ModelInputError, SafetyLimitError
from cavs_tasks.kinematics import (
    UR5,
    UR5_JOINT_NAMES,
    forward,
    forward_pose,
    inverse,
    joint_distance,
    nearest,
    unwrap_near,
    wrap_to_pi,
)

D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


def reference_fk(q: np.ndarray) -> np.ndarray:
    """An independent standard-DH product, written from the textbook formula."""
    t = np.eye(4)
    for theta, d, a, alpha in zip(q, D, A, ALPHA, strict=True):
        rz = np.array(
            [
                [math.cos(theta), -math.sin(theta), 0, 0],
                [math.sin(theta), math.cos(theta), 0, 0],
                [0, 0, 1, 0],
                [0, 0, 0, 1],
            ]
        )
        tz = np.eye(4)
        tz[2, 3] = d
        tx = np.eye(4)
        tx[0, 3] = a
        rx = np.array(
            [
                [1, 0, 0, 0],
                [0, math.cos(alpha), -math.sin(alpha), 0],
                [0, math.sin(alpha), math.cos(alpha), 0],
                [0, 0, 0, 1],
            ]
        )
        t = t @ rz @ tz @ tx @ rx
    return t


angle = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
joint_vectors = st.lists(angle, min_size=6, max_size=6).map(np.array)


def away_from_singularities(q: np.ndarray) -> None:
    """Reject wrist, elbow and shoulder singular configurations (hypothesis assume)."""
    assume(abs(math.sin(q[4])) > 0.05)  # wrist: theta5 = 0 or pi
    assume(abs(math.sin(q[2])) > 0.05)  # elbow: arm stretched or folded
    t = reference_fk(q)
    p05 = t @ np.array([0.0, 0.0, -UR5.d6, 1.0])
    # Shoulder: the two theta1 branches meet when the wrist centre is d4 from the base axis.
    assume(math.hypot(p05[0], p05[1]) ** 2 - UR5.d4**2 > 0.02**2)


def test_joint_names_are_the_ur_driver_names() -> None:
    assert UR5_JOINT_NAMES == (
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    )


def test_forward_at_zero_joints_matches_the_hand_derivation() -> None:
    # At q = 0 every Rz is the identity. The rotations chain Rx(pi/2) Rx(pi/2) Rx(-pi/2)
    # = Rx(pi/2). Translations: d1 up; a2 and a3 along x; d4 along z3 = -y; d5 along
    # z4 = -z; d6 along z5 = -y. So p = (a2 + a3, -(d4 + d6), d1 - d5).
    expected = np.array(
        [
            [1.0, 0.0, 0.0, -0.425 - 0.39225],
            [0.0, 0.0, -1.0, -(0.10915 + 0.0823)],
            [0.0, 1.0, 0.0, 0.089159 - 0.09465],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    np.testing.assert_allclose(forward(np.zeros(6)), expected, atol=1e-12)
    pose = forward_pose(np.zeros(6))
    np.testing.assert_allclose(pose.position, (-0.81725, -0.19145, -0.005491), atol=1e-12)
    s = math.sqrt(0.5)
    np.testing.assert_allclose(pose.orientation, (s, 0.0, 0.0, s), atol=1e-12)


def test_tool_offset_moves_the_tcp_along_the_flange_z_axis() -> None:
    q = np.array([0.3, -1.2, 1.1, -0.4, 1.3, 0.2])
    flange = forward(q)
    tcp = forward(q, tool_z_m=0.15)
    np.testing.assert_allclose(tcp[:3, 3], flange[:3, 3] + 0.15 * flange[:3, 2], atol=1e-12)
    np.testing.assert_allclose(tcp[:3, :3], flange[:3, :3], atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(joint_vectors)
def test_forward_matches_an_independent_dh_product(q: np.ndarray) -> None:
    np.testing.assert_allclose(forward(q), reference_fk(q), atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(joint_vectors)
def test_every_ik_solution_reproduces_the_pose_and_the_original_is_among_them(
    q: np.ndarray,
) -> None:
    away_from_singularities(q)
    target = reference_fk(q)
    solutions = inverse(target)
    assert 1 <= len(solutions) <= 8
    for s in solutions:
        assert np.all(s > -math.pi) and np.all(s <= math.pi)
        reached = reference_fk(s)
        np.testing.assert_allclose(reached[:3, 3], target[:3, 3], atol=1e-6)
        np.testing.assert_allclose(reached[:3, :3], target[:3, :3], atol=1e-6)
    distances = [joint_distance(s, q) for s in solutions]
    assert min(distances) < 1e-6
    # Distinct solutions.
    for i in range(len(solutions)):
        for j in range(i):
            assert joint_distance(solutions[i], solutions[j]) > 1e-7


@settings(max_examples=100, deadline=None)
@given(joint_vectors, st.floats(0.0, 0.3))
def test_ik_of_a_tcp_pose_with_tool_offset_round_trips(q: np.ndarray, tool: float) -> None:
    away_from_singularities(q)
    pose = forward_pose(q, tool_z_m=tool)
    solutions = inverse(pose, tool_z_m=tool)
    assert min(joint_distance(s, q) for s in solutions) < 1e-6
    for s in solutions:
        back = forward_pose(s, tool_z_m=tool)
        np.testing.assert_allclose(back.position, pose.position, atol=1e-6)


def test_wrist_singularity_gives_solutions_that_reach_the_pose() -> None:
    q = np.array([0.4, -1.0, 1.2, -0.5, 0.0, 0.7])  # theta5 = 0: wrist_1 and wrist_3 parallel
    target = forward(q)
    for singular_theta6 in (0.0, 2.0):
        solutions = inverse(target, singular_theta6=singular_theta6)
        for s in solutions:
            np.testing.assert_allclose(reference_fk(s), target, atol=1e-6)
        assert any(abs(s[5] - singular_theta6) < 1e-12 for s in solutions)
    # Given the current wrist_3 angle, the original configuration is found again.
    solutions = inverse(target, singular_theta6=q[5])
    assert min(joint_distance(s, q) for s in solutions) < 1e-6


def test_nearest_uses_wrapped_joint_differences() -> None:
    a = np.array([3.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    b = np.array([-2.9, 0.0, 0.0, 0.0, 0.0, 0.0])
    current = np.array([-3.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    # Naively b is nearer (0.2 vs 6.2 rad); across the +-pi seam a is 0.083 rad away.
    np.testing.assert_array_equal(nearest([a, b], current), a)
    np.testing.assert_array_equal(nearest([b, a], current), a)
    assert joint_distance(a, current) == pytest.approx(2 * math.pi - 6.2)


@settings(max_examples=100, deadline=None)
@given(joint_vectors, st.integers(-1, 1), st.lists(st.floats(-1e-3, 1e-3), min_size=6, max_size=6))
def test_nearest_picks_the_solution_of_the_current_arm_configuration(
    q: np.ndarray, turns: int, noise: list[float]
) -> None:
    away_from_singularities(q)
    solutions = inverse(forward(q))
    separation = min(
        (
            joint_distance(solutions[i], solutions[j])
            for i in range(len(solutions))
            for j in range(i)
        ),
        default=math.inf,
    )
    assume(separation > 0.01)
    current = q + 2 * math.pi * turns + np.array(noise)
    chosen = nearest(solutions, current)
    assert joint_distance(chosen, q) < 1e-6
    assert all(joint_distance(chosen, current) <= joint_distance(s, current) for s in solutions)


@settings(max_examples=200, deadline=None)
@given(joint_vectors, st.lists(st.floats(-20.0, 20.0), min_size=6, max_size=6))
def test_unwrap_near_shifts_by_whole_turns_to_within_pi(q: np.ndarray, ref: list[float]) -> None:
    out = unwrap_near(q, ref)
    turns = (out - q) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    assert np.all(np.abs(out - np.array(ref)) <= math.pi + 1e-9)


def test_wrap_to_pi_is_half_open_at_minus_pi() -> None:
    np.testing.assert_allclose(
        wrap_to_pi([math.pi, -math.pi, 3 * math.pi, 0.5, -4.0]),
        [math.pi, math.pi, math.pi, 0.5, -4.0 + 2 * math.pi],
    )


def test_a_target_out_of_reach_raises_naming_it() -> None:
    target = Pose(position=(1.5, 0.3, 0.4))  # beyond a2 + a3 + wrist
    with pytest.raises(SafetyLimitError) as info:
        inverse(target)
    assert info.value.field == "ik.target"
    assert "1.5" in str(info.value) and "0.3" in str(info.value)


def test_a_wrist_centre_on_the_base_axis_is_unreachable() -> None:
    # Flange z up: the wrist centre is straight above the base, closer than d4 to its axis.
    with pytest.raises(SafetyLimitError, match=r"ik\.target"):
        inverse(Pose(position=(0.0, 0.0, 0.5)))


@pytest.mark.parametrize("joints", [np.zeros(5), np.zeros(7), [0, 0, 0, float("nan"), 0, 0]])
def test_forward_refuses_malformed_joints(joints: object) -> None:
    with pytest.raises(ModelInputError, match="joints"):
        forward(joints)  # type: ignore[arg-type]


def test_inverse_refuses_a_non_rigid_matrix() -> None:
    target = forward(np.zeros(6))
    target[:3, :3] *= 1.1
    with pytest.raises(ModelInputError, match=r"ik\.target"):
        inverse(target)


def test_nearest_refuses_no_solutions() -> None:
    with pytest.raises(ModelInputError, match="solutions"):
        nearest(np.zeros((0, 6)), np.zeros(6))
