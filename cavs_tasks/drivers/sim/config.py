"""Configuration of the simulated robot and task plate: every physical default, with its source.

The paper gives the plate's dimensions and the CAVS's behaviour (Figs. 3, 4,
7); it does not give the tube's stiffness, the hooks' holding force, the
friction between tube and plate or cylinder, or the robot's limits. Each of
those is a named default here with the reason for its value. The physics
contracts (``tests/sim/test_contracts.py``) hold over +-20 % around each of
them, not only at these points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from cavs_tasks.errors import ConfigError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.limits import DEFAULT_OVERLOAD, OverloadLimit
from cavs_tasks.model.mechanics import (
    DEFAULT_FORCE_CURVE,
    DEFAULT_FRICTION,
    ForceCurve,
    FrictionCoefficients,
)
from cavs_tasks.perception.render import MAX_NOISE_DN

__all__ = [
    "ArmLimits",
    "CameraFault",
    "CameraSettings",
    "CavsSpread",
    "GripperSettings",
    "SimConfig",
    "TubePhysics",
    "WrenchSettings",
]


def _positive(obj: object, *, skip: tuple[str, ...] = ()) -> None:
    """Check that every number field of a dataclass (but ``skip``) is finite and positive."""
    for f in fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        if f.name in skip or isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{type(obj).__name__}.{f.name}", "a positive finite number", value)


@dataclass(frozen=True)
class TubePhysics:
    """The silicone tube (Ø8 mm x 320 mm, Sec. V-B) and its hooks. SI units.

    Args:
        axial_stiffness_n: EA, force per unit strain, N. Not in the paper:
            a soft silicone tube, 8 mm outer and 6 mm inner diameter (22 mm²)
            with E about 0.9 MPa (Shore 20A-25A silicone), gives about 20 N.
        radial_stiffness_n_per_mm: Stiffness of one half of the tube's wall as
            one finger squeezes it while the bore is open, N/mm, in series
            with the CAVS. Not in the paper: a thin ring (mean radius 3.5 mm,
            wall 1 mm, the E of 0.91 MPa behind EA = 20 N) squeezed between
            two flat fingers over an effective length of 15 mm (the CAVS's 5 mm
            face plus the shell's decay length on each side, within the 25 mm
            CAVS) gives 2 E I / ((pi/4 - 2/pi) R^3) = 0.36 N/mm a side; 0.35.
            See the README ("The tube's wall").
        wall_closure_mm: Compression of one side at which the bore has
            closed, mm: half the 6 mm bore, 3.0. The ring reaches it at 1.05 N,
            below the LC (1.40 N at r_img 0.40) and SC (1.14 N) holding loads.
        closed_wall_stiffness_n_per_mm: Stiffness of one side of the flattened
            tube beyond closure, N/mm. Not in the paper: one 1 mm silicone
            layer pressed over the contact, E A / t with A about 11 mm^2 for a
            line contact (a 1 mm line across the 11 mm flattened tube), 10 N/mm;
            a surface contact is stiffer.
        plate_friction: Coefficient of friction of the tube on the plate. Not
            in the paper; 0.6, silicone on an acrylic plate.
        linear_weight_n_per_m: Weight per length, N/m; 22 mm² of silicone at
            1.1 g/cm³ is 0.24 N/m.
        cylinder_friction: Coefficient of the capstan friction of the tube on
            the cylinder. Not in the paper; 0.6, silicone rubber on a smooth
            plastic or metal part (rubber friction is high).
        hook_hold_n: In-plane pull at which a hook slides off its pin, N. Not
            in the paper; a hook seated on a pin and pulled along the tube holds
            well: 4 N, above every tension an SC grip can apply (about 2.4 N),
            so the hooks stay on and a wrong mode shows in where the tube is.
        hook_lift_n: Vertical pull that lifts a hook off its pin, N. Not in the
            paper; between the LC and SC longitudinal grip capacities, so that
            fingertips in LC slide up off a hooked tube while SC lifts the hook.
        hook_lift_m: Upward travel of the held tube, with hook B on its pin and
            a grip of at least ``hook_lift_n``, that lifts the hook off, m. Not
            in the paper: 1 mm, far below the 17 mm pin but above the
            sub-micrometre vertical jitter of a motion sent as joint points
            (the IK and forward-kinematics round trip over ROS 2); a release in
            SC lifts by centimetres.
        hook_tolerance_m: Largest distance from hook B to pin B's axis at which
            lowering hooks it, m. Not in the paper; ±2.5 mm, a hook loop of 9 mm
            inner diameter on a 4 mm pin.
        cavs_half_length_m: Half the CAVS length along the finger, m (25 mm,
            Sec. V-A): the fingertips lose the tube when it is further than
            this along the finger axis.
        free_across_grip: Let the held tube find its place between the
            fingers, where their normal forces balance the pull across the
            grip, so tube loads reach each finger's r_img (README, "Tube
            loads on the CAVS"). Off by default: with it, the per-finger
            friction loop cannot correct a difference between the fingers
            (moving both the same way only moves the tube), and over ROS 2
            the routine end to end failed with it on (a finger lost contact,
            then overload); a gap controller that holds the fingers' midpoint
            is not built. Without it the tube keeps the offset it was grasped at.
    """

    axial_stiffness_n: float = 20.0
    radial_stiffness_n_per_mm: float = 0.35
    wall_closure_mm: float = 3.0
    closed_wall_stiffness_n_per_mm: float = 10.0
    plate_friction: float = 0.6
    linear_weight_n_per_m: float = 0.24
    cylinder_friction: float = 0.6
    hook_hold_n: float = 4.0
    hook_lift_n: float = 3.0
    hook_lift_m: float = 0.001
    hook_tolerance_m: float = 0.0025
    cavs_half_length_m: float = 0.0125
    free_across_grip: bool = False

    def __post_init__(self) -> None:
        _positive(self)


@dataclass(frozen=True)
class ArmLimits:
    """Cartesian limits of the simulated arm's TCP. Not in the paper; moderate UR5 values.

    Args:
        max_speed_m_s: Largest commanded linear speed, m/s.
        max_accel_m_s2: Linear acceleration limit, m/s².
        max_angular_speed_rad_s: Largest rotation rate of the tool, rad/s.
    """

    max_speed_m_s: float = 0.25
    max_accel_m_s2: float = 0.5
    max_angular_speed_rad_s: float = 1.5

    def __post_init__(self) -> None:
        _positive(self)


@dataclass(frozen=True)
class GripperSettings:
    """The parallel gripper's two fingers (Sec. V-A). Metres, opening positive.

    Args:
        min_m: Closest a finger's undeformed CAVS surface may come to the
            centre plane, m. Negative: the CAVS stands 8.66 mm proud of the
            finger (Table I), so the two surfaces can be driven 4 mm past the
            centre plane each, squeezing whatever is between them, before the
            rigid fingers come anywhere near each other.
        max_m: Widest opening of one finger, m (a 40 mm stroke in all).
        speed_m_s: Finger speed, m/s; one eq. (12) close step of 0.5 mm takes
            17 ms, under one 30 Hz frame.
        initial_m: Position of both fingers at the start, m (open: the 8 mm
            tube fits between them).
        lag_s: Dead time from a position command to the fingers starting
            toward it, s. Not in the paper; 0 (an ideal gripper) by default,
            drawn by a world band.
    """

    min_m: float = -0.004
    max_m: float = 0.020
    speed_m_s: float = 0.030
    initial_m: float = 0.012
    lag_s: float = 0.0

    def __post_init__(self) -> None:
        _positive(self, skip=("min_m", "initial_m", "lag_s"))
        if not (math.isfinite(self.lag_s) and 0.0 <= self.lag_s <= 1.0):
            raise ConfigError("GripperSettings.lag_s", "a dead time in [0, 1] s", self.lag_s)
        if not (math.isfinite(self.min_m) and self.min_m < self.max_m):
            raise ConfigError(
                "GripperSettings.min_m", f"a position below max_m = {self.max_m} m", self.min_m
            )
        if not self.min_m <= self.initial_m <= self.max_m:
            raise ConfigError(
                "GripperSettings.initial_m",
                f"a position in [{self.min_m}, {self.max_m}] m",
                self.initial_m,
            )


@dataclass(frozen=True)
class CameraFault:
    """A fault injected into one fingertip camera over a window of sim time.

    Args:
        kind: "freeze" (the last frame repeats, stamp unchanged), "blackout"
            (fresh black frames), "drop" (each frame lost with ``rate``) or
            "noise" (extra Gaussian noise of ``sigma`` DN).
        finger: "left", "right" or "both".
        start_s: Sim time the fault begins, s.
        end_s: Sim time it ends, s (inf: never).
        rate: Drop probability for "drop".
        sigma: Extra noise for "noise", DN.
    """

    kind: str
    finger: str = "both"
    start_s: float = 0.0
    end_s: float = math.inf
    rate: float = 0.0
    sigma: float = 0.0

    def __post_init__(self) -> None:
        kinds = ("freeze", "blackout", "drop", "noise")
        if self.kind not in kinds:
            raise ConfigError("camera_fault.kind", f"one of {list(kinds)}", self.kind)
        if self.finger not in ("left", "right", "both"):
            raise ConfigError("camera_fault.finger", "left, right or both", self.finger)
        if not (self.start_s >= 0 and self.end_s > self.start_s):
            raise ConfigError(
                "camera_fault.window", "0 <= start_s < end_s", (self.start_s, self.end_s)
            )
        if not 0.0 <= self.rate <= 1.0:
            raise ConfigError("camera_fault.rate", "a probability in [0, 1]", self.rate)
        if not (math.isfinite(self.sigma) and self.sigma >= 0):
            raise ConfigError("camera_fault.sigma", "a noise level >= 0 DN", self.sigma)


@dataclass(frozen=True)
class CameraSettings:
    """The fingertip cameras. Defaults: 320 x 240 at 30 Hz with sensor noise.

    Args:
        width: Frame width, px.
        height: Frame height, px.
        rate_hz: Frame rate, Hz.
        noise_sigma: Sensor noise, DN (8-bit), in [0, 32].
        faults: Faults to inject.
        latency_s: Time from a frame's capture (its stamp) until the friction
            loop can read it, s, in [0, 1). Not in the paper: 0 by default, so
            nominal traces are those of a camera read at once; a real camera
            and its transport take 0 to 2 frame periods (0-67 ms at 30 Hz).
    """

    width: int = 320
    height: int = 240
    rate_hz: float = 30.0
    noise_sigma: float = 3.0
    faults: tuple[CameraFault, ...] = ()
    latency_s: float = 0.0

    def __post_init__(self) -> None:
        for name, lo in (("width", 16), ("height", 16)):
            value = getattr(self, name)
            if not isinstance(value, int) or value < lo:
                raise ConfigError(f"camera.{name}", f"an integer >= {lo} px", value)
        if not (math.isfinite(self.rate_hz) and 0 < self.rate_hz <= 1000):
            raise ConfigError("camera.rate_hz", "a rate in (0, 1000] Hz", self.rate_hz)
        if not (isinstance(self.latency_s, (int, float)) and 0.0 <= self.latency_s < 1.0):
            raise ConfigError("camera.latency_s", "a latency in [0, 1) s", self.latency_s)
        if not (math.isfinite(self.noise_sigma) and 0 <= self.noise_sigma <= MAX_NOISE_DN):
            raise ConfigError(
                "camera.noise_sigma", f"a noise level in [0, {MAX_NOISE_DN:g}] DN", self.noise_sigma
            )


@dataclass(frozen=True)
class CavsSpread:
    """How the two fingertips differ from the nominal CAVS, and so from each other (Fig. 7).

    Args:
        force_scale: Left and right factor on Fig. 3's forces (a stiffer or
            softer moulding), each in (0.5, 2).
        calibration_error: Left and right error of the SC calibration: the
            reference frame of eq. (11) was taken at a true r_img of 1 + this,
            so the measured r_img is the true one over (1 + this). Each in
            [-0.2, 0.2].
    """

    force_scale: tuple[float, float] = (1.0, 1.0)
    calibration_error: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for side, k in zip(("left", "right"), self.force_scale, strict=True):
            if not (math.isfinite(k) and 0.5 <= k <= 2.0):
                raise ConfigError(f"cavs_spread.force_scale.{side}", "a factor in [0.5, 2]", k)
        for side, e in zip(("left", "right"), self.calibration_error, strict=True):
            if not (math.isfinite(e) and -0.2 <= e <= 0.2):
                raise ConfigError(
                    f"cavs_spread.calibration_error.{side}", "an error in [-0.2, 0.2]", e
                )


@dataclass(frozen=True)
class WrenchSettings:
    """The simulated wrist force/torque sensor. Not in the paper (its arm was driven by hand).

    Args:
        force_noise_n: Sensor noise on each force axis, N (one standard
            deviation). 0.1 N is the signal noise of a wrist-mounted 6-axis
            sensor of the Robotiq FT 300 class; the UR5e's own flange sensor
            is coarser (3.5 N precision on its data sheet), too coarse for the
            1-2 N pulls of this task.
        torque_noise_nm: Noise on each torque axis, N m (0.005, the same class).
        force_bias_n: Largest offset of each force axis, N: each run draws a
            constant bias in [-b, b] (an untared sensor). Leaves read changes
            from a reading of their own, so it cancels.
        torque_bias_nm: Largest offset of each torque axis, N m.
        tcp_offset_m: Distance from the sensor (the flange) to where the
            fingers hold the tube, along the tool's z axis, m. Not in the
            paper: 0.15 m, a parallel gripper with its fingers (Fig. 8).
    """

    force_noise_n: float = 0.1
    torque_noise_nm: float = 0.005
    force_bias_n: float = 0.5
    torque_bias_nm: float = 0.02
    tcp_offset_m: float = 0.15

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(f"wrench.{f.name}", "a finite number >= 0", value)


@dataclass(frozen=True)
class SimConfig:
    """Everything the simulator needs besides the scene.

    Args:
        seed: Seed of every random draw (camera noise, drops); equal seeds give
            equal traces.
        physics_rate_hz: Rate of the quasi-static physics step, Hz. 30 Hz, the
            camera rate: at the routine's speeds (<= 0.1 m/s) a step moves the
            tool at most 3.3 mm and a finger one eq. (12) step, and every
            contract holds at 150 Hz as at 30 Hz (measured); lower is faster.
        tube: The tube and its hooks.
        arm: The arm's limits.
        gripper: The gripper's fingers.
        camera: The fingertip cameras.
        wrench: The wrist force/torque sensor.
        geometry: The CAVS camera model (Table I).
        force_curve: The CAVS force-deformation curve (Fig. 3).
        friction: The CAVS friction lines (Fig. 4).
        overload: The overload limit; the referee fails a run in which a
            finger's true pressing force exceeds its ``force_n`` (2.0 N).
        spread: How the left and right CAVS differ from ``force_curve`` and
            in their calibration (none by default).
        tube_offset_m: How far sideways of its nominal line the tube lies at
            the start, m (it bends to it within ``TUBE_OFFSET_BEND_M`` of hook
            A); 0 by default, drawn by a world band.
    """

    seed: int = 0
    physics_rate_hz: float = 30.0
    tube: TubePhysics = field(default_factory=TubePhysics)
    arm: ArmLimits = field(default_factory=ArmLimits)
    gripper: GripperSettings = field(default_factory=GripperSettings)
    camera: CameraSettings = field(default_factory=CameraSettings)
    wrench: WrenchSettings = field(default_factory=WrenchSettings)
    geometry: CavsGeometry = field(default_factory=CavsGeometry)
    force_curve: ForceCurve = DEFAULT_FORCE_CURVE
    friction: FrictionCoefficients = DEFAULT_FRICTION
    overload: OverloadLimit = DEFAULT_OVERLOAD
    spread: CavsSpread = field(default_factory=CavsSpread)
    tube_offset_m: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tube_offset_m) and abs(self.tube_offset_m) <= 0.02):
            raise ConfigError("tube_offset_m", "an offset in [-0.02, 0.02] m", self.tube_offset_m)
        if not (math.isfinite(self.physics_rate_hz) and 10 <= self.physics_rate_hz <= 10000):
            raise ConfigError("physics_rate_hz", "a rate in [10, 10000] Hz", self.physics_rate_hz)
