"""Assemble a run: scene, backend, calibration, friction loop, tree and runner.

One assembly serves every backend: :func:`task_tree` picks the tree and its
goal (the blackboard cleared), :func:`friction_loop_for` builds the loop of
Sec. V-C over any robot with the chosen controller, and :func:`assemble` puts
the runner together, sets the tree up and runs the pre-flight check.
:func:`sim_runner` (the simulator, the main job of ``cavs-tasks run`` and of
the integration tests) and :func:`ros2_runner` (the robot or sim-node over
ROS 2) differ only in how they build their backend and calibrate.

Calibration of a ROS 2 run (the SC reference of eq. (11) for each finger)
follows the config's ``calibration.source``: by default (``auto``) it is asked
of sim-node's ``/cavs_sim/calibration`` service, which measures the camera
held at d_SC with the default detector exactly as the in-process simulator
run does; against a real robot that service is absent, and the references
come from one :mod:`cavs_tasks.perception.calibration` record per finger
(``source: files``; each is checked against the finger, the camera's image
size and the detector settings), from the config (``source: config``,
``reference_px``), or from the tree itself (a ``Calibrate`` node).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import py_trees

from cavs_tasks.band import WorldDraw, sim_world
from cavs_tasks.control import (
    BangBangController,
    FrictionController,
    FrictionModeControl,
    ModelBasedController,
)
from cavs_tasks.drivers.base import Arm, Finger, Operator, OperatorTargets, Robot
from cavs_tasks.drivers.sim import SimBackend, SimConfig, SimWorld, sim_calibration
from cavs_tasks.drivers.sim.hand_motion import PersonSettings
from cavs_tasks.drivers.sim.person import SimulatedPerson
from cavs_tasks.errors import ConfigError, DriverError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.perception.detector import DetectorConfig, RedAreaDetector
from cavs_tasks.recording import RecordingOptions
from cavs_tasks.runtime.friction_loop import FrictionModeLoop, LoopSettings
from cavs_tasks.runtime.recorder import Recorder
from cavs_tasks.runtime.runner import Backend, Runner, RunSettings
from cavs_tasks.task.goals import GOALS, TaskGoal, goal_named
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import Scene, load_scene
from cavs_tasks.trees import load_tree, preflight, read_task, task_spec

__all__ = [
    "CONTROLLERS",
    "assemble",
    "friction_loop_for",
    "make_controller",
    "recording_for",
    "ros2_runner",
    "sim_runner",
    "task_tree",
]

if TYPE_CHECKING:
    from cavs_tasks.drivers.ros2.backend import Ros2Backend
    from cavs_tasks.drivers.sim.tube import TubeModel
    from cavs_tasks.recording.stream import RunRecording

CONTROLLERS = ("eq12", "model")
"""Controller names: "eq12" is the paper's bang-bang law, "model" the model-based one."""


def make_controller(name: str, geometry: CavsGeometry) -> FrictionController:
    """The friction-mode controller called ``name``.

    Raises:
        ConfigError: For an unknown name; the message lists the valid ones.
    """
    if name == "eq12":
        return BangBangController()
    if name == "model":
        return ModelBasedController(geometry=geometry)
    raise ConfigError("controller", f"one of {list(CONTROLLERS)}", name)


def friction_loop_for(
    robot: Robot,
    controller: str,
    geometry: CavsGeometry,
    references_px: Mapping[Finger, float] | None = None,
    settings: LoopSettings | None = None,
) -> FrictionModeLoop:
    """The friction-mode loop over ``robot`` with the named controller."""
    control = FrictionModeControl(
        make_controller(controller, geometry), robot.gripper.limits, robot.gripper.positions()
    )
    return FrictionModeLoop(
        robot, control, dict(references_px or {}), RedAreaDetector(), settings=settings
    )


TickCallback = Callable[[float, int, py_trees.behaviour.Behaviour], None]
"""A live-progress callback: (time s, tick number, root), after each tick."""


def task_tree(
    planner: Planner,
    *,
    task: str = "tube-routine",
    tree_file: str | Path | None = None,
    tree: py_trees.behaviour.Behaviour | None = None,
    manual: bool = False,
    goal: str | None = None,
    tasks_dirs: Iterable[str | Path] = (),
) -> tuple[py_trees.behaviour.Behaviour, TaskGoal]:
    """The tree to run and its goal, on a cleared blackboard.

    Args:
        planner: The scene's planner, for the tree's motions.
        task: A named task (used unless ``tree_file`` or ``tree`` is given).
        tree_file: A BT XML file to load instead.
        tree: A tree to run instead.
        manual: Motions become operator steps.
        goal: A goal name overriding the task's (the CLI's ``--goal``).
        tasks_dirs: Users' task folders, searched after the package's.

    Returns:
        The root, and the goal: ``goal`` if given, else the one the task file
        declares (the tube routine's if it declares none, or for a tree);
        a name is looked up in the file's sidecar goals, then the packaged ones.

    Raises:
        ConfigError: For an unknown task or goal, or a bad sidecar goals file.
        TreeLoadError: For a bad XML file.
    """
    # The blackboard is process-wide: clear what an earlier tree left on it.
    py_trees.blackboard.Blackboard.clear()
    if tree is not None:
        return tree, goal_named(goal or "tube-routine")
    spec = read_task(tree_file) if tree_file is not None else task_spec(task, tasks_dirs)
    root = load_tree(spec.xml, planner, manual=manual)
    return root, spec.task_goal(goal)


def assemble(
    backend: Backend,
    root: py_trees.behaviour.Behaviour,
    loop: FrictionModeLoop,
    planner: Planner,
    *,
    operator: Operator | None = None,
    record: bool = False,
    settings: RunSettings | None = None,
    on_tick: TickCallback | None = None,
    hands: Arm | None = None,
    targets: OperatorTargets | None = None,
) -> Runner:
    """The runner of ``root`` on ``backend``, set up and checked before anything moves.

    Args:
        backend: The simulator or the robot.
        root: The tree (from :func:`task_tree`).
        loop: The friction-mode loop over the backend's robot (:func:`friction_loop_for`).
        planner: The scene's planner.
        operator: Who confirms operator steps.
        record: Keep a :class:`Recorder` on the runner.
        settings: Runner rates and limits.
        on_tick: Live-progress callback.
        hands: The arm as a simulated person moves it, for operator steps'
            motions (see :class:`~cavs_tasks.behaviours.operator.OperatorStep`).
        targets: Where operator steps without hands announce their motions.

    Raises:
        SafetyLimitError: If the pre-flight finds a command outside the limits.
    """
    recorder = Recorder(loop) if record else None
    runner = Runner(
        root, backend, loop, planner, operator, settings, recorder, on_tick, hands, targets
    )
    runner.setup()
    preflight(root, planner, backend.robot)
    return runner


def recording_for(
    runner: Runner,
    scene: Scene,
    recording: RecordingOptions | None,
    run_dir: Path | None,
    tube: TubeModel | None = None,
    frame_id: str = "base",
) -> RunRecording | None:
    """Give the runner's recorder ``run.mcap`` / ``top_view.mp4`` in ``run_dir``, as asked.

    Called once the run is ready to start (after the pre-flight), so a run
    refused before it moves leaves no recording behind.

    Args:
        runner: The assembled runner (its recorder, if any, gets the recording).
        scene: The task plate.
        recording: What to record besides the CSVs; None, or nothing enabled,
            records nothing more.
        run_dir: The run folder; required when ``recording`` is enabled.
        tube: The simulator's tube (drawn in the recording), None on the robot.
        frame_id: The robot's base frame, in which poses and markers are written.

    Returns:
        The recording, or None when none was asked for or the runner records nothing.

    Raises:
        ConfigError: If a recording is asked for without a run folder.
    """
    recorder = runner.recorder
    if recorder is None or recording is None or not recording.enabled:
        return None
    if run_dir is None:
        raise ConfigError("run_dir", "a run folder for the recording", None)
    from cavs_tasks.recording.stream import RunRecording

    robot = runner.backend.robot
    recorder.stream = RunRecording(run_dir, recording, scene, robot, runner.loop, tube, frame_id)
    return recorder.stream


def sim_runner(
    *,
    task: str = "tube-routine",
    tree_file: str | Path | None = None,
    tree: py_trees.behaviour.Behaviour | None = None,
    scene: Scene | None = None,
    scene_file: str | Path | None = None,
    seed: int = 0,
    controller: str = "model",
    config: SimConfig | None = None,
    manual: bool = False,
    operator: Operator | None = None,
    record: bool = False,
    settings: RunSettings | None = None,
    on_tick: TickCallback | None = None,
    goal: str | None = None,
    recording: RecordingOptions | None = None,
    run_dir: Path | None = None,
    draw: WorldDraw | None = None,
    tasks_dirs: Iterable[str | Path] = (),
    person: PersonSettings | None = None,
) -> tuple[Runner, SimWorld]:
    """A ready-to-run simulated run of a task, an XML file or a given tree.

    Args:
        task: A named task (used unless ``tree_file`` or ``tree`` is given).
        tree_file: A BT XML file to load instead.
        tree: A tree to run instead.
        scene: The scene (else loaded from ``scene_file`` or the package).
        scene_file: A scene YAML file.
        seed: Seed of the simulator.
        controller: "eq12" or "model".
        config: Simulator configuration (its seed is replaced by ``seed``).
        manual: Motions become operator steps (Sec. V-C's operator mode),
            each moved, once confirmed, by a simulated person
            (:class:`~cavs_tasks.drivers.sim.person.SimulatedPerson`, seeded
            by ``seed``).
        operator: Who confirms operator steps (a person at a terminal, or
            :class:`~cavs_tasks.drivers.sim.person.AutoOperator`).
        record: Keep a :class:`Recorder` on the runner.
        settings: Runner rates and limits.
        on_tick: Live-progress callback.
        goal: The referee's goal by name, overriding the one the task declares
            (see :func:`task_tree`).
        tasks_dirs: Users' task folders, searched after the package's.
        person: How the simulated person moves (default
            :class:`~cavs_tasks.drivers.sim.hand_motion.PersonSettings`); used
            with ``manual``.
        recording: With ``record``, what to record besides the CSVs
            (``run.mcap``, ``top_view.mp4``; see :func:`recording_for`).
        run_dir: The run folder the recording writes into.
        draw: A world drawn from a band (:mod:`cavs_tasks.band`): only the
            simulator gets it (its scene and physics, over ``config``); the
            planner, the tree and the friction loop keep the nominal scene
            and the nominal CAVS model.

    Raises:
        ConfigError: For an unknown task, goal or controller, or a bad scene.
        TreeLoadError: For a bad XML file.
    """
    scene = scene or load_scene(scene_file)
    planner = Planner(scene)
    nominal = dataclasses.replace(config or SimConfig(), seed=seed)
    world_scene, cfg = (scene, nominal) if draw is None else sim_world(draw, scene, nominal)
    world = SimWorld(world_scene, cfg)
    root, task_goal = task_tree(
        planner,
        task=task,
        tree_file=tree_file,
        tree=tree,
        manual=manual,
        goal=goal,
        tasks_dirs=tasks_dirs,
    )
    # The controller is told the nominal camera model, never the drawn world's.
    loop = friction_loop_for(
        world.robot, controller, nominal.geometry, sim_calibration(world, RedAreaDetector())
    )
    backend = SimBackend(world, task_goal)
    hands = SimulatedPerson(world.arm, cfg.arm, person, seed) if manual else None
    runner = assemble(
        backend,
        root,
        loop,
        planner,
        operator=operator,
        record=record,
        settings=settings,
        on_tick=on_tick,
        hands=hands,
    )
    recording_for(runner, scene, recording, run_dir, world.tube)
    return runner, world


def ros2_runner(
    *,
    task: str = "tube-routine",
    tree_file: str | Path | None = None,
    scene_file: str | Path | None = None,
    controller: str = "model",
    config_file: str | Path | None = None,
    manual: bool = False,
    record: bool = False,
    on_tick: TickCallback | None = None,
    settings: RunSettings | None = None,
    goal: str | None = None,
    recording: RecordingOptions | None = None,
    run_dir: Path | None = None,
    tasks_dirs: Iterable[str | Path] = (),
    operator_auto: bool = False,
) -> tuple[Runner, Ros2Backend]:
    """A ready-to-run run of a task over ROS 2, as :func:`sim_runner` is over the simulator.

    It connects (:class:`~cavs_tasks.drivers.ros2.backend.Ros2Backend`), waits
    for the first frame of each camera and the first states, calibrates (see
    the module docstring), builds the friction-mode loop, the tree and the
    runner, runs the pre-flight check of the tree against the limits, and
    (with ``services.wait_for_start``) waits for ``/cavs_tasks/start``. The
    referee (sim-node's) judges ``goal``: by default the named task's, or the
    tube routine's for a tree file. Operator steps announce their motions
    (:mod:`~cavs_tasks.drivers.ros2.operator_targets`) and are confirmed on
    ``/cavs_tasks/continue``, or with ``operator_auto`` also when sim-node's
    simulated person (``--operator-hands``) reports done; the TCP's distance
    gate decides either way. Close the backend when done. rclpy is imported
    only when this is called.

    Args:
        task: A named task (used unless ``tree_file`` is given).
        tree_file: A BT XML file to load instead.
        scene_file: A scene YAML file (default: the packaged plate).
        controller: "eq12" or "model".
        config_file: ROS 2 config YAML (default: the packaged defaults).
        manual: Motions become operator steps.
        record: Keep a :class:`~cavs_tasks.runtime.recorder.Recorder` on the runner.
        on_tick: Live-progress callback, called after each tick (after the tree
            snapshot is published).
        settings: Runner rates and limits.
        goal: The referee's goal by name, overriding the task's; sim-node
            judges the packaged goals (:data:`cavs_tasks.task.goals.GOALS`) only.
        tasks_dirs: Users' task folders, searched after the package's.
        recording: With ``record``, what to record besides the CSVs
            (``run.mcap`` of what the robot publishes, ``top_view.mp4``).
        run_dir: The run folder the recording writes into.
        operator_auto: With ``manual``, sim-node's simulated person confirms
            each step by letting go (``--operator auto``).

    Raises:
        ConfigError: For a bad config, scene, task, goal or controller, or
            ``operator_auto`` without ``manual``.
        TreeLoadError: For a bad XML file.
        StaleDataError: If a topic delivers nothing within the start-up timeout
            (the message names it), or (``operator_auto``) no simulated person
            publishes its done topic within it.
        CalibrationError: If a calibration record does not fit (see above).
        SafetyLimitError: If the pre-flight finds a command outside the limits.
        DriverError: If a required calibration service does not answer, or a
            stop is requested before the start.
    """
    from cavs_tasks.drivers.ros2.backend import Ros2Backend
    from cavs_tasks.drivers.ros2.config import load_config
    from cavs_tasks.drivers.ros2.operator_targets import PersonOperator

    if operator_auto and not manual:
        raise ConfigError("operator_auto", "manual as well (operator steps exist only there)", None)
    config = load_config(None if config_file is None else str(config_file))
    scene = load_scene(scene_file)
    planner = Planner(scene)
    root, task_goal = task_tree(
        planner, task=task, tree_file=tree_file, manual=manual, goal=goal, tasks_dirs=tasks_dirs
    )
    if GOALS.get(task_goal.name) != task_goal:
        raise ConfigError(
            "goal", f"a packaged goal over ROS 2 (sim-node judges {list(GOALS)})", task_goal.name
        )
    geometry = CavsGeometry()
    deadband = float(getattr(make_controller(controller, geometry), "epsilon", math.nan))
    backend = Ros2Backend(config, scene.workspace, task_goal.name, operator_auto=operator_auto)
    try:
        backend.wait_ready()
        targets = backend.operator_targets if manual else None
        operator: Operator = backend.operator
        if operator_auto:
            backend.operator_targets.wait_for_person(config.startup_timeout_s)
            operator = PersonOperator(backend.operator, backend.operator_targets)
        # friction_loop_for measures with the default detector settings.
        references = backend.calibration(DetectorConfig())
        loop = friction_loop_for(backend.robot, controller, geometry, references)
        backend.attach(loop, deadband, loop.settings.stale_after_s)

        def ticked(t: float, tick: int, tree_root: py_trees.behaviour.Behaviour) -> None:
            backend.reporter.publish_tree(tree_root)
            if on_tick is not None:
                on_tick(t, tick, tree_root)

        runner = assemble(
            backend,
            root,
            loop,
            planner,
            operator=operator,
            record=record,
            settings=settings,
            on_tick=ticked,
            targets=targets,
        )
        if not backend.wait_for_start():
            raise DriverError(
                config.services.start, "a call to start the run", backend.services.stop_reason
            )
        recording_for(runner, scene, recording, run_dir, frame_id=config.base_frame)
    except BaseException:
        backend.close()
        raise
    return runner, backend
