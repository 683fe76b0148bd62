"""Each drawn quantity reaches the simulator, and the simulator acts on it."""

from __future__ import annotations

import dataclasses

import pytest

from cavs_tasks.band import PENDING, QUANTITIES, WorldDraw, load_band, sim_world
from cavs_tasks.drivers.base import Finger
from cavs_tasks.drivers.sim import (
    CameraSettings,
    GripperSettings,
    SimConfig,
    SimWorld,
    sim_calibration,
)
from cavs_tasks.drivers.sim.config import CavsSpread
from cavs_tasks.drivers.sim.gripper import SimGripper
from cavs_tasks.errors import ConfigError
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.task.scene import Scene, load_scene


def _nominal() -> dict[str, float]:
    return load_band().nominal


def _world(values: dict[str, float]) -> tuple[Scene, SimConfig]:
    return sim_world(WorldDraw(0, "test", values), load_scene())


@pytest.mark.parametrize("name", [n for n in QUANTITIES if n not in PENDING])
def test_every_quantity_changes_the_simulated_world(name: str) -> None:
    q = load_band().quantities[name]
    values = _nominal()
    base_scene, base_cfg = _world(values)
    values[name] = q.high
    scene, cfg = _world(values)
    assert (scene, cfg) != (base_scene, base_cfg), f"{name} is drawn but not simulated"


def test_the_mapping_to_the_simulator_fields() -> None:
    v = _nominal() | {
        "mu_lc_factor": 0.8,
        "mu_ratio_lateral": 2.5,
        "mu_ratio_longitudinal": 3.5,
        "axial_stiffness_n": 15.0,
        "wall_stiffness_n_per_mm": 0.4,
        "tube_offset_mm": -3.0,
        "tube_angle_deg": 4.0,
        "pin_b_dx_mm": 0.5,
        "pin_b_dy_mm": -0.7,
        "hook_tolerance_mm": 1.6,
        "calibration_error_left": 0.02,
        "calibration_error_right": -0.01,
        "cavs_force_left": 0.95,
        "cavs_force_right": 1.05,
        "camera_noise_factor": 2.0,
        "gripper_lag_s": 0.04,
        "camera_latency_frames": 1.5,
    }
    nominal_scene = load_scene()
    scene, cfg = sim_world(WorldDraw(5, "test", v), nominal_scene)
    f = cfg.friction
    assert f.mu_lc_lateral == pytest.approx(0.30 * 0.8)
    assert f.mu_lc_longitudinal == pytest.approx(0.60 * 0.8)
    assert f.mu_sc_lateral == pytest.approx(0.24 * 2.5)
    assert f.mu_sc_longitudinal == pytest.approx(0.48 * 3.5)
    assert cfg.tube.axial_stiffness_n == 15.0
    assert cfg.tube.radial_stiffness_n_per_mm == 0.4
    assert cfg.tube.hook_tolerance_m == pytest.approx(0.0016)
    assert cfg.tube_offset_m == pytest.approx(-0.003)
    assert cfg.spread == CavsSpread((0.95, 1.05), (0.02, -0.01))
    assert cfg.camera.noise_sigma == pytest.approx(6.0)
    assert cfg.gripper.lag_s == 0.04
    assert cfg.camera.latency_s == pytest.approx(1.5 / 30.0)
    assert cfg.seed == 5
    assert scene.tube.initial_direction_deg == pytest.approx(4.0)
    x, y = nominal_scene.pin_b.center
    assert scene.pin_b.center == pytest.approx((x + 0.0005, y - 0.0007))
    assert nominal_scene == load_scene(), "the nominal scene is left alone"


def test_gripper_lag_delays_a_command_and_a_hold_drops_it() -> None:
    gripper = SimGripper(GripperSettings(lag_s=0.05))
    start = gripper.positions()[Finger.LEFT]
    gripper.command_positions({Finger.LEFT: start - 0.002})
    assert gripper.targets()[Finger.LEFT] == pytest.approx(start - 0.002)
    for _ in range(4):  # 40 ms: still in the dead time
        gripper.step(0.01)
    assert gripper.positions()[Finger.LEFT] == start
    gripper.step(0.01)
    gripper.step(0.01)
    assert gripper.positions()[Finger.LEFT] < start
    # A hold takes effect at once and drops what is still in the dead time.
    gripper.command_positions({Finger.LEFT: start})
    gripper.hold()
    held = gripper.positions()[Finger.LEFT]
    for _ in range(20):
        gripper.step(0.01)
    assert gripper.positions()[Finger.LEFT] == held
    with pytest.raises(ConfigError, match="lag_s"):
        GripperSettings(lag_s=-0.1)


def test_the_tube_starts_offset_sideways() -> None:
    scene = load_scene()
    for offset in (0.0, 0.004):
        world = SimWorld(scene, SimConfig(tube_offset_m=offset))
        grasp = scene.grip_points["grasp"].s
        nominal_xy = (scene.pin_a.center[0] + grasp, scene.pin_a.center[1])
        _, point, distance = world.tube.nearest(nominal_xy)
        assert distance == pytest.approx(offset, abs=1e-6)
        if offset:
            assert point[1] > nominal_xy[1], "positive offsets lie to the tube's left"


def test_each_cavs_has_its_own_force_curve() -> None:
    world = SimWorld(load_scene(), SimConfig(spread=CavsSpread(force_scale=(0.9, 1.1))))
    for f in (Finger.LEFT, Finger.RIGHT):
        world.contacts[f].update(2.0)
    left, right = (world.contacts[f] for f in (Finger.LEFT, Finger.RIGHT))
    assert left.d_mm != right.d_mm
    curve = SimConfig().force_curve
    assert left.force_n == pytest.approx(0.9 * curve.force_n(left.d_mm), rel=1e-3)
    assert right.force_n == pytest.approx(1.1 * curve.force_n(right.d_mm), rel=1e-3)


def test_a_calibration_error_scales_the_measured_r_img() -> None:
    detector = RedAreaDetector()
    scene = load_scene()
    exact = sim_calibration(SimWorld(scene, SimConfig(camera=_quiet())), detector)
    off = sim_calibration(
        SimWorld(
            scene, SimConfig(camera=_quiet(), spread=CavsSpread(calibration_error=(0.03, -0.03)))
        ),
        detector,
    )
    # The reference is the red area at r_img 1 + e: a measured r_img is the true one / (1 + e).
    assert off[Finger.LEFT] / exact[Finger.LEFT] == pytest.approx(1.03, abs=0.005)
    assert off[Finger.RIGHT] / exact[Finger.RIGHT] == pytest.approx(0.97, abs=0.005)


def _quiet() -> CameraSettings:
    return dataclasses.replace(SimConfig().camera, noise_sigma=0.0)


def test_a_value_beyond_the_simulator_limits_is_an_error_not_a_clip() -> None:
    # 11 x 3 DN exceeds the renderer's 32 DN: refused by the camera settings, never clipped.
    with pytest.raises(ConfigError, match="noise_sigma"):
        _world(_nominal() | {"camera_noise_factor": 11.0})
