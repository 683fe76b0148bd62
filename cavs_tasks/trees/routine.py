"""The tube routine of Sec. V-C, built in Python (``tube_routine.xml`` is the same tree).

Six steps, each a BehaviorTree.CPP Sequence (:mod:`.standard`) named as in
the issue: ``Grasp`` (SC), ``SlideToWrap`` (LC), ``Wrap`` (SC),
``SlideToHook`` (LC), ``Hook`` (SC) and ``Release`` (LC). Each sets its
friction mode, waits for r_img to settle there, then moves the arm guarded
by a FrictionModeGuard. The Wait and the Guard follow the mode set by their
step's SetFrictionMode (blackboard
:data:`~cavs_tasks.behaviours.keys.TARGET_MODE`).
"""

from __future__ import annotations

from collections.abc import Sequence as Sequence_

from py_trees.behaviour import Behaviour

from cavs_tasks.behaviours import (
    Calibrate,
    CavsBehaviour,
    FrictionModeGuard,
    HookOnPin,
    Motion,
    MoveTo,
    OperatorStep,
    Release,
    Retreat,
    SetFrictionMode,
    SlideAlongTube,
    WaitForFrictionMode,
    WrapAroundCylinder,
    guarded,
)
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import Scene
from cavs_tasks.trees.loader import scene_problem
from cavs_tasks.trees.names import qualify_names
from cavs_tasks.trees.standard import Sequence

__all__ = ["STEPS", "check_scene_names", "tube_routine"]

STEPS = ("Grasp", "SlideToWrap", "Wrap", "SlideToHook", "Hook", "Release")
"""The routine's subtrees, in order (Sec. V-C steps 1-5, then the release)."""

LC, SC = FrictionMode.LC, FrictionMode.SC


def check_scene_names(root: Behaviour, planner: Planner) -> None:
    """Check every pose name and grip point of a built tree against the planner's scene.

    Raises:
        ConfigError: Naming the node and port, listing the valid names.
    """
    for node in root.iterate():
        if not isinstance(node, CavsBehaviour):
            continue
        for port, value in node.read_inputs().items():
            if isinstance(value, str):
                problem = scene_problem(type(node), port, value, planner)
                if problem:
                    raise ConfigError(f"{node.name}.{port}", problem, value)


def tube_routine(
    planner_or_scene: Planner | Scene, manual: bool = False, calibrate: bool = False
) -> Sequence:
    """Build the tube routine of Sec. V-C.

    Args:
        planner_or_scene: The planner (or the scene to plan on) whose names
            the motions use.
        manual: Replace every motion by an OperatorStep: the operator moves
            the arm by hand, as in the paper, while the friction mode stays
            automatic and guarded.
        calibrate: Calibrate the SC reference on the tube (Calibrate) at the
            grasp pose, before the first SC.

    Returns:
        The root Sequence "TubeRoutine", not yet set up.

    Raises:
        ConfigError: If a pose or grip point the routine uses is not in the scene.
    """
    planner = (
        planner_or_scene if isinstance(planner_or_scene, Planner) else Planner(planner_or_scene)
    )

    def arm(motion: Motion) -> CavsBehaviour:
        check_scene_names(motion, planner)
        if not manual:
            return motion
        return OperatorStep(motion=motion)

    def step(
        name: str, mode: FrictionMode, *rest: Behaviour, before: Sequence_[Behaviour] = ()
    ) -> Sequence:
        children = [
            *before,
            SetFrictionMode(mode, name="SetMode"),
            WaitForFrictionMode(name="WaitMode"),
            *rest,
        ]
        return Sequence(name, children=children)

    def moving(name: str, motion: Motion) -> Behaviour:
        return guarded(arm(motion), FrictionModeGuard(name="GuardMode"), name=name)

    approach: list[Behaviour] = [
        arm(MoveTo("pregrasp", name="ToPregrasp")),
        arm(MoveTo("grasp", name="ToGrasp")),
    ]
    if calibrate:
        approach.append(Calibrate(name="Calibrate"))
    routine = Sequence(
        "TubeRoutine",
        children=[
            step("Grasp", SC, moving("GuardedLift", MoveTo("lift", name="Lift")), before=approach),
            step("SlideToWrap", LC, moving("GuardedSlide", SlideAlongTube("wrap", name="Slide"))),
            step("Wrap", SC, moving("GuardedWrap", WrapAroundCylinder(name="WrapTube"))),
            step("SlideToHook", LC, moving("GuardedSlide", SlideAlongTube("hook", name="Slide"))),
            step("Hook", SC, moving("GuardedHook", HookOnPin(name="HookTube"))),
            step(
                "Release",
                LC,
                arm(Release(name="SlideOff")),
                arm(Retreat("home", name="Retreat")),
            ),
        ],
    )
    qualify_names(routine)
    return routine
