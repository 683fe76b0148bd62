"""cavs_tasks: behaviour-tree manipulation tasks on a gripper with sensible CAVS fingertips."""

__all__ = ["__version__"]

__version__ = "0.1.0"
