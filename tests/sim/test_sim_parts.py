"""The simulator's parts: scene validation, routes, arm, fingers, CAVS contact, cameras, referee."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from cavs_tasks.drivers.base import Finger, MotionState, Pose
from cavs_tasks.drivers.sim import CameraFault, CameraSettings, SimConfig, SimWorld, TubePhysics
from cavs_tasks.drivers.sim.contact import CavsContact, TubeWall
from cavs_tasks.drivers.sim.tube import GripLoad, TubeModel
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.model import DEFAULT_FORCE_CURVE
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.route import Circle, taut_route
from cavs_tasks.task.scene import DEFAULT_SCENE, load_scene

DOWN = (1.0, 0.0, 0.0, 0.0)


def _scene_file(tmp_path: Path, edit: dict[str, object]) -> Path:
    data = yaml.safe_load(DEFAULT_SCENE.read_text())
    for dotted, value in edit.items():
        *path, key = dotted.split(".")
        node = data
        for p in path:
            node = node[p]
        if value is None:
            del node[key]
        else:
            node[key] = value
    out = tmp_path / "scene.yaml"
    out.write_text(yaml.safe_dump(data))
    return out


@pytest.mark.parametrize(
    "edit, field, words",
    [
        ({"plate.cylinder.diameter": None}, "plate.cylinder.diameter", "required"),
        ({"plate.cylinder.colour": "red"}, "plate.cylinder.colour", "known field"),
        ({"tube.length": 5.0}, "tube.length", "[0.05, 2]"),
        ({"speeds.slide": "fast"}, "speeds.slide", "a number"),
        ({"winding": "up"}, "winding", "ccw"),
        ({"schema_version": 9}, "schema_version", "1"),
        ({"poses.home": [5.0, 0.0, 0.2]}, "poses.home", "inside the workspace"),
    ],
)
def test_a_bad_scene_field_is_named_with_its_allowed_range(
    tmp_path: Path, edit: dict[str, object], field: str, words: str
) -> None:
    with pytest.raises(ConfigError) as exc:
        load_scene(_scene_file(tmp_path, edit))
    assert field in str(exc.value) and words in str(exc.value)


def test_a_missing_or_corrupt_scene_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="readable"):
        load_scene(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("plate: [unclosed")
    with pytest.raises(ConfigError, match="valid YAML"):
        load_scene(bad)


def test_the_default_scene_wraps_the_tube_round_the_cylinder_over_150_deg() -> None:
    planner = Planner(load_scene())
    assert planner.final_route.sigma == 1
    assert math.degrees(planner.final_route.theta) == pytest.approx(150.0, abs=0.5)
    assert planner.hook_strain == pytest.approx(0.09 + 0.0025 / 0.16, abs=0.003)


def test_a_taut_string_catches_on_the_cylinder_and_unwraps() -> None:
    circle = Circle((0.0, 0.0), 0.04)
    anchor = np.array([-0.1, -0.06])
    straight = taut_route(anchor, np.array([0.1, -0.06]), circle)
    assert straight.sigma == 0 and straight.length == pytest.approx(0.2)
    # Carry the end counter-clockwise round the cylinder, following the history.
    sigma, theta, arcs = 0, 0.0, []
    for a in np.linspace(-0.5, 2.5, 61):
        rt = taut_route(anchor, 0.15 * np.array([np.cos(a), np.sin(a)]), circle, sigma, theta)
        sigma, theta = rt.sigma, rt.theta
        arcs.append(theta)
    assert sigma == 1
    assert np.all(np.diff(arcs) >= -1e-12) and arcs[-1] > math.radians(120)
    # Carried back, it unwinds to straight.
    for a in np.linspace(2.5, -0.5, 61):
        rt = taut_route(anchor, 0.15 * np.array([np.cos(a), np.sin(a)]), circle, sigma, theta)
        sigma, theta = rt.sigma, rt.theta
    assert sigma == 0 and theta == 0.0


def test_the_planner_refuses_a_pose_outside_the_workspace() -> None:
    planner = Planner(load_scene())
    with pytest.raises(SafetyLimitError, match="workspace"):
        planner.move_to(planner.resolve_pose("home"), "2.0,0.0,0.2")
    with pytest.raises(ConfigError, match="pose name"):
        planner.resolve_pose("nowhere")


def _world(**kw: object) -> SimWorld:
    return SimWorld(load_scene(), SimConfig(**kw))  # type: ignore[arg-type]


def test_the_arm_tracks_waypoints_within_its_speed_limit() -> None:
    world = _world()
    start = world.arm.pose()
    goal = Pose((start.position[0] + 0.1, start.position[1], start.position[2]), DOWN)
    world.arm.move_to(goal, 0.05)
    positions = []
    while world.arm.status().state is MotionState.RUNNING:
        world.step()
        positions.append(world.arm.position)
    assert world.arm.status().state is MotionState.SUCCEEDED
    steps = np.linalg.norm(np.diff(np.array(positions), axis=0), axis=1)
    assert steps.max() <= 0.05 * world.dt + 1e-9
    assert world.arm.pose().position == pytest.approx(goal.position)


def test_commands_outside_the_limits_are_refused_counted_and_not_executed() -> None:
    world = _world()
    before = world.arm.pose().position
    with pytest.raises(SafetyLimitError, match="workspace"):
        world.arm.move_to(Pose((1.5, 0.0, 0.2), DOWN), 0.05)
    with pytest.raises(SafetyLimitError, match="speed"):
        world.arm.move_to(Pose(before, DOWN), 5.0)
    fingers = world.gripper.positions()
    with pytest.raises(SafetyLimitError, match=r"finger\.left"):
        world.gripper.command_positions({Finger.LEFT: 0.5, Finger.RIGHT: 0.01})
    world.advance(0.5)
    assert world.arm.pose().position == before
    assert world.gripper.positions() == fingers  # neither finger moved
    assert world.verdict().refused_commands == 3


def test_the_arm_cancels_by_decelerating_and_stops_at_once() -> None:
    world = _world()
    start = world.arm.pose()
    world.arm.move_to(Pose((start.position[0] + 0.2, 0.0, 0.2), DOWN), 0.1)
    world.advance(1.0)
    world.arm.cancel()
    world.advance(1.0)
    assert world.arm.status().state is MotionState.CANCELLED
    world.arm.move_to(Pose((start.position[0], 0.0, 0.2), DOWN), 0.1)
    world.advance(0.5)
    world.arm.stop()
    held = world.arm.pose().position
    world.advance(0.5)
    assert world.arm.status().state is MotionState.FAILED
    assert world.arm.pose().position == held


def test_the_cavs_follows_its_branch_through_buckling_without_jumping() -> None:
    """A soft wall makes Fig. 3's fall fold: the CAVS snaps, but only where the branch ends."""
    contact = CavsContact(DEFAULT_FORCE_CURVE, wall=0.3, d_bottom_mm=5.0)
    assert not contact.monotonic
    up = [contact.update(p) for p in np.linspace(0.0, 9.0, 400)]
    down = [contact.update(p) for p in np.linspace(9.0, 0.0, 400)]
    jumps_up = np.flatnonzero(np.diff(up) > 0.2)
    jumps_down = np.flatnonzero(np.diff(down) < -0.2)
    assert len(jumps_up) == 1 and len(jumps_down) == 1
    # Hysteresis: it snaps forward past the LC peak and back before the SC valley.
    assert up[jumps_up[0]] >= DEFAULT_FORCE_CURVE.d_lc_end_mm - 0.05
    assert down[jumps_down[0]] <= DEFAULT_FORCE_CURVE.d_sc_start_mm + 0.05
    stiff = CavsContact(DEFAULT_FORCE_CURVE, wall=3.0, d_bottom_mm=5.0)
    assert stiff.monotonic
    path = [stiff.update(p) for p in np.linspace(0.0, 6.0, 600)]
    assert np.all(np.diff(path) >= 0) and np.max(np.diff(path)) < 0.05


def test_the_default_wall_is_a_ring_until_its_bore_closes() -> None:
    tube = TubePhysics()
    wall = TubeWall(
        tube.radial_stiffness_n_per_mm, tube.wall_closure_mm, tube.closed_wall_stiffness_n_per_mm
    )
    f_close = tube.radial_stiffness_n_per_mm * tube.wall_closure_mm  # 1.05 N
    forces = np.array([0.0, 0.7, f_close, 1.40, 2.0])
    w = wall.compression_mm(forces)
    assert w[:3] == pytest.approx([0.0, 2.0, 3.0])  # the ring: 0.35 N/mm
    assert w[3] == pytest.approx(3.0 + 0.35 / 10.0)  # the flattened wall: 10 N/mm
    assert (wall.stiffness_at(1.0), wall.stiffness_at(1.2)) == (0.35, 10.0)
    # The bore is closed through most of Fig. 3's fall (1.43 -> 0.97 N); it reopens at
    # 1.05 N, where the softer ring folds the equilibrium by microns: a snap of about
    # 0.1 mm of deformation, each way, and no other.
    contact = CavsContact(DEFAULT_FORCE_CURVE, wall, d_bottom_mm=5.0)
    assert not contact.monotonic
    up = np.diff([contact.update(p) for p in np.linspace(0.0, 9.0, 3000)])
    down = np.diff([contact.update(p) for p in np.linspace(9.0, 0.0, 3000)])
    assert 0.05 < up.max() < 0.15 and np.count_nonzero(up > 0.05) == 1
    assert -0.15 < down.min() < -0.05 and np.count_nonzero(down < -0.05) == 1


@pytest.mark.parametrize("kind", ["freeze", "blackout", "drop", "noise"])
def test_camera_faults_on_request(kind: str) -> None:
    fault = CameraFault(kind, finger="left", start_s=0.42, rate=1.0, sigma=30.0)
    world = _world(camera=CameraSettings(faults=(fault,)))
    world.advance(0.4)
    before = world.cameras.latest(Finger.LEFT)
    world.advance(0.5)
    after = world.cameras.latest(Finger.LEFT)
    right = world.cameras.latest(Finger.RIGHT)
    assert before is not None and after is not None and right is not None
    assert right.stamp > 0.85  # the other camera is unaffected
    if kind in ("freeze", "drop"):
        assert after.stamp == before.stamp
    elif kind == "blackout":
        assert after.stamp > before.stamp and int(after.image.max()) == 0
    else:
        noisy = float(np.std(after.image.astype(float) - right.image.astype(float)))
        assert noisy > 15.0


def test_a_bad_fault_or_camera_setting_is_named() -> None:
    with pytest.raises(ConfigError, match=r"camera_fault\.kind"):
        CameraFault("smoke")
    with pytest.raises(ConfigError, match=r"camera\.rate_hz"):
        CameraSettings(rate_hz=0.0)
    with pytest.raises(ConfigError, match=r"camera\.noise_sigma.*\[0, 32\] DN"):
        CameraSettings(noise_sigma=32.5)
    assert CameraSettings(noise_sigma=32.0).noise_sigma == 32.0


# -- hook B lifted off its pin: the lift, not a jitter, decides -------------------------


def _held_near_hook_b() -> tuple[TubeModel, tuple[float, float]]:
    """A tube held 20 mm from hook B, the hook seated on pin B (as after a hooking)."""
    from cavs_tasks.task.route import Circle
    from cavs_tasks.task.scene import load_scene

    scene = load_scene()
    circle = Circle(scene.cylinder.center, (scene.cylinder.diameter + scene.tube.diameter) / 2)
    # Hooks that never pull off, so that the lift alone decides (the tail here is not
    # laid to pin B, and its tension means nothing).
    physics = dataclasses.replace(SimConfig().tube, hook_hold_n=1e6)
    tube = TubeModel(scene, physics, circle)
    a, b, length = tube.lying_points[0], tube.lying_points[-1], tube.length
    s_g = length - 0.02
    xy = (a[0] + (b[0] - a[0]) * s_g / length, a[1] + (b[1] - a[1]) * s_g / length)
    tube.grasp(0.0, s_g, 0.0, 0.0)
    return tube, xy


@pytest.mark.parametrize(
    ("vertical_n", "lift_m", "off"),
    [
        (5.0, 0.0005, False),  # an SC grip, lifted under 1 mm: the hook stays (jitter)
        (5.0, 0.0012, True),  # an SC grip lifted past 1 mm lifts the hook off
        (1.0, 0.0050, False),  # an LC grip slides up the tube: the hook stays
    ],
)
def test_hook_b_comes_off_when_a_firm_grip_lifts_it_past_hook_lift_m(
    vertical_n: float, lift_m: float, off: bool
) -> None:
    tube, xy = _held_near_hook_b()
    z0 = tube.lying_z
    load = GripLoad(in_plane_n=5.0, vertical_n=vertical_n)
    tube.step_held(0.0, xy, z0, load)
    tube.hook_b_on = True
    for k in range(1, 11):  # lifted in ten equal steps
        tube.step_held(0.01 * k, xy, z0 + lift_m * k / 10, load)
    assert tube.hook_b_on is not off
    kinds = [e.kind for e in tube.events]
    assert ("hook_b_off" in kinds) is off
    if off:
        assert "lifted 1." in tube.events[-1].text  # came off at the first step past 1 mm
