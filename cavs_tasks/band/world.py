"""A drawn world as the simulator runs it: the draw applied to the scene and the physics.

Only the simulator sees what this builds. The planner and the trees keep
the nominal scene and are told the band's nominal values
(:func:`nominal_model`); nothing here is handed to them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from cavs_tasks.band.band import WorldBand, WorldDraw
from cavs_tasks.drivers.sim.config import CavsSpread, SimConfig
from cavs_tasks.model.mechanics import DEFAULT_FRICTION, FrictionCoefficients
from cavs_tasks.task.scene import Scene

__all__ = ["PENDING", "NominalModel", "nominal_model", "sim_world"]

#: Quantities drawn and reported but not yet acted on by the simulator: none
#: (camera latency became :attr:`CameraSettings.latency_s` with the
#: capture-time stepping of the eq. (12) work).
PENDING: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class NominalModel:
    """What the planner and the trees may know of the physics: the band's nominal values.

    Args:
        axial_stiffness_n: The tube's nominal EA, N.
        friction: The nominal friction lines of Fig. 4.
    """

    axial_stiffness_n: float
    friction: FrictionCoefficients


def _friction(values: Mapping[str, float], base: FrictionCoefficients) -> FrictionCoefficients:
    """Fig. 4's slopes from the LC factor and the two SC/LC ratios; adhesion unchanged."""
    k = values["mu_lc_factor"]
    lc_lat = base.mu_lc_lateral * k
    lc_lon = base.mu_lc_longitudinal * k
    return dataclasses.replace(
        base,
        mu_lc_lateral=lc_lat,
        mu_lc_longitudinal=lc_lon,
        mu_sc_lateral=lc_lat * values["mu_ratio_lateral"],
        mu_sc_longitudinal=lc_lon * values["mu_ratio_longitudinal"],
    )


def nominal_model(band: WorldBand, base: FrictionCoefficients = DEFAULT_FRICTION) -> NominalModel:
    """The nominal physics of ``band``: built from its nominal values only."""
    nominal = band.nominal
    return NominalModel(nominal["axial_stiffness_n"], _friction(nominal, base))


def sim_world(
    draw: WorldDraw, scene: Scene, base: SimConfig | None = None
) -> tuple[Scene, SimConfig]:
    """The scene and the simulator configuration of one drawn world.

    Args:
        draw: The world's true values.
        scene: The nominal scene (what the planner uses); pin B and the
            tube's start are moved in the returned copy only.
        base: Physics the band does not draw (the simulator's defaults if
            None); its seed is replaced by the draw's.

    Returns:
        (the simulator's scene, the simulator's configuration).
    """
    v = draw.values
    base = base or SimConfig()
    x, y = scene.pin_b.center
    world_scene = dataclasses.replace(
        scene,
        pin_b=dataclasses.replace(
            scene.pin_b, center=(x + v["pin_b_dx_mm"] / 1000, y + v["pin_b_dy_mm"] / 1000)
        ),
        tube=dataclasses.replace(
            scene.tube,
            initial_direction_deg=scene.tube.initial_direction_deg + v["tube_angle_deg"],
        ),
    )
    config = dataclasses.replace(
        base,
        seed=draw.seed,
        tube=dataclasses.replace(
            base.tube,
            axial_stiffness_n=v["axial_stiffness_n"],
            radial_stiffness_n_per_mm=v["wall_stiffness_n_per_mm"],
            hook_tolerance_m=v["hook_tolerance_mm"] / 1000,
        ),
        gripper=dataclasses.replace(base.gripper, lag_s=v["gripper_lag_s"]),
        camera=dataclasses.replace(
            base.camera,
            noise_sigma=base.camera.noise_sigma * v["camera_noise_factor"],
            # Capture to delivery, in frame periods of the camera's rate.
            latency_s=v["camera_latency_frames"] / base.camera.rate_hz,
        ),
        friction=_friction(v, base.friction),
        spread=CavsSpread(
            force_scale=(v["cavs_force_left"], v["cavs_force_right"]),
            calibration_error=(v["calibration_error_left"], v["calibration_error_right"]),
        ),
        tube_offset_m=v["tube_offset_mm"] / 1000,
    )
    return world_scene, config
