"""py_trees leaves of slide-and-hold tasks, with typed ports so BT XML can use them.

Friction mode (Sec. V-C): :class:`SetFrictionMode`, :class:`WaitForFrictionMode`,
:class:`FrictionModeGuard` (with :class:`Guarded` / :func:`guarded`), and
:class:`Calibrate`. Finding the tube by touch: :class:`CentreOnTube`. Arm
motions on the scene: :class:`MoveTo`, :class:`SlideAlongTube`,
:class:`SlideUntil` (closed loop on the robot's sensors),
:class:`WrapAroundCylinder`, :class:`HookOnPin`, :class:`HookWithSearch` (a
tug checks the seating; a bounded search on a miss), :class:`Release`,
:class:`Retreat`. A person's step: :class:`OperatorStep`. A measured value
checked: :class:`CheckRange`. The tube's stiffness measured:
:class:`EstimateAxialStiffness` (stretch in SC and read the wrist). The
tube stretched to a strain or to the grip's limit before the wrap, by feel:
:class:`Prestretch`. The
wrist zeroed and an SC hold squeezed as the pull rises: :class:`TareWrist`,
:class:`PullReaction`.

Drivers arrive through ``setup(**kwargs)``: ``robot``, ``friction``,
``planner``, ``operator`` (and optionally ``thresholds``; ``hands`` and
``operator_timeout_s`` for operator steps). Blackboard keys are
listed in :mod:`cavs_tasks.behaviours.keys`. Importing this package registers
every leaf's XML tag with py_trees' ports registry.
"""

from cavs_tasks.behaviours import keys
from cavs_tasks.behaviours.base import CavsBehaviour, PortCheck
from cavs_tasks.behaviours.calibrate import Calibrate
from cavs_tasks.behaviours.centre import CentreOnTube
from cavs_tasks.behaviours.check import CheckRange
from cavs_tasks.behaviours.friction import SetFrictionMode, WaitForFrictionMode
from cavs_tasks.behaviours.guard import FrictionModeGuard, Guarded, guarded
from cavs_tasks.behaviours.hook_search import HookWithSearch
from cavs_tasks.behaviours.motions import (
    HookOnPin,
    Motion,
    MotionPlanner,
    MoveTo,
    Release,
    Retreat,
    SlideAlongTube,
    TubePlanner,
    WrapAroundCylinder,
)
from cavs_tasks.behaviours.open_fingers import OpenFingers
from cavs_tasks.behaviours.operator import OperatorStep
from cavs_tasks.behaviours.prestretch import Prestretch
from cavs_tasks.behaviours.pull import PullReaction, TareWrist
from cavs_tasks.behaviours.slide_until import SlideCondition, SlideUntil
from cavs_tasks.behaviours.stiffness import EstimateAxialStiffness

LEAVES: tuple[type[CavsBehaviour], ...] = (
    SetFrictionMode,
    WaitForFrictionMode,
    FrictionModeGuard,
    Calibrate,
    CheckRange,
    OpenFingers,
    CentreOnTube,
    MoveTo,
    SlideAlongTube,
    SlideUntil,
    WrapAroundCylinder,
    HookOnPin,
    HookWithSearch,
    Release,
    Retreat,
    OperatorStep,
    EstimateAxialStiffness,
    Prestretch,
    TareWrist,
    PullReaction,
)
"""Every leaf of the library, by XML tag (the class name)."""

MOTIONS: tuple[type[Motion], ...] = (
    MoveTo,
    SlideAlongTube,
    SlideUntil,
    WrapAroundCylinder,
    HookOnPin,
    Release,
    Retreat,
)
"""The arm motions (replaced by OperatorStep in a manual run)."""

__all__ = [
    "LEAVES",
    "MOTIONS",
    "Calibrate",
    "CavsBehaviour",
    "CentreOnTube",
    "CheckRange",
    "EstimateAxialStiffness",
    "FrictionModeGuard",
    "Guarded",
    "HookOnPin",
    "HookWithSearch",
    "Motion",
    "MotionPlanner",
    "MoveTo",
    "OpenFingers",
    "OperatorStep",
    "PortCheck",
    "Prestretch",
    "PullReaction",
    "Release",
    "Retreat",
    "SetFrictionMode",
    "SlideAlongTube",
    "SlideCondition",
    "SlideUntil",
    "TareWrist",
    "TubePlanner",
    "WaitForFrictionMode",
    "WrapAroundCylinder",
    "guarded",
    "keys",
]
