"""Friction-mode control (Sec. V-C): eq. (12), a model-based controller, and per-finger state.

Pure: no clock, no I/O, no drivers. The runtime loop calls
:meth:`FrictionModeControl.update` once per camera frame per finger and sends
the returned position to the gripper.
"""

from cavs_tasks.control.bang_bang import BangBangController
from cavs_tasks.control.controller import FrictionController, check_r_img
from cavs_tasks.control.convergence import (
    DEFAULT_CONVERGENCE,
    NOISE_MARGIN,
    ConvergenceRule,
    ConvergenceWindow,
)
from cavs_tasks.control.mode_control import FingerCommand, FrictionModeControl
from cavs_tasks.control.model_based import ModelBasedController

__all__ = [
    "DEFAULT_CONVERGENCE",
    "NOISE_MARGIN",
    "BangBangController",
    "ConvergenceRule",
    "ConvergenceWindow",
    "FingerCommand",
    "FrictionController",
    "FrictionModeControl",
    "ModelBasedController",
    "check_r_img",
]
