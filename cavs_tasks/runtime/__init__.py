"""Running task trees: the friction-mode loop, the runner and its recorder."""

from cavs_tasks.runtime.friction_loop import FrictionModeLoop, LoopFault, LoopSettings

__all__ = ["FrictionModeLoop", "LoopFault", "LoopSettings"]
