"""Quaternion and matrix conversions: known rotations and round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cavs_tasks.drivers.base import Pose
from cavs_tasks.errors import ModelInputError
from cavs_tasks.kinematics import (
    matrix_to_pose,
    matrix_to_quaternion,
    pose_to_matrix,
    quaternion_to_matrix,
)

component = st.floats(-1.0, 1.0, allow_nan=False)
quaternions = st.tuples(component, component, component, component)


def test_quarter_turn_about_x() -> None:
    s = math.sqrt(0.5)
    np.testing.assert_allclose(
        quaternion_to_matrix((s, 0.0, 0.0, s)), [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12
    )


def test_half_turn_about_z_is_recovered_accurately() -> None:
    q = matrix_to_quaternion(np.diag([-1.0, -1.0, 1.0]))
    np.testing.assert_allclose(np.abs(q), (0.0, 0.0, 1.0, 0.0), atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(quaternions)
def test_quaternion_matrix_round_trip(q: tuple[float, float, float, float]) -> None:
    norm = math.sqrt(sum(v * v for v in q))
    assume(norm > 1e-3)
    unit = np.array(q) / norm
    r = quaternion_to_matrix(q)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    back = np.array(matrix_to_quaternion(r))
    assert back[3] >= 0
    # q and -q are the same rotation.
    assert min(np.max(np.abs(back - unit)), np.max(np.abs(back + unit))) < 1e-9


@settings(max_examples=100, deadline=None)
@given(quaternions, st.tuples(component, component, component))
def test_pose_matrix_round_trip(q: tuple[float, float, float, float], p: tuple[float, ...]) -> None:
    assume(math.sqrt(sum(v * v for v in q)) > 1e-3)
    pose = Pose(position=(p[0], p[1], p[2]), orientation=q)
    back = matrix_to_pose(pose_to_matrix(pose))
    np.testing.assert_allclose(back.position, pose.position, atol=1e-12)
    np.testing.assert_allclose(
        quaternion_to_matrix(back.orientation), quaternion_to_matrix(pose.orientation), atol=1e-9
    )


def test_zero_quaternion_is_refused() -> None:
    with pytest.raises(ModelInputError, match="quaternion"):
        quaternion_to_matrix((0.0, 0.0, 0.0, 0.0))


def test_a_sheared_transform_is_refused() -> None:
    t = np.eye(4)
    t[0, 1] = 0.2
    with pytest.raises(ModelInputError, match="transform"):
        matrix_to_pose(t)


def test_a_bad_last_row_is_refused() -> None:
    t = np.eye(4)
    t[3, 0] = 1.0
    with pytest.raises(ModelInputError, match=r"transform\[3\]"):
        matrix_to_pose(t)
