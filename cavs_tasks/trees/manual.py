"""Operator mode (Sec. V-C): a built tree's arm motions handed to a person.

"The other operations were conducted by manually controlling the robotic
arm": :func:`to_manual` replaces every arm motion of a tree (a
:class:`~cavs_tasks.behaviours.motions.Motion`, the library's or a user's)
by an :class:`~cavs_tasks.behaviours.operator.OperatorStep` that carries it,
so its target gives the distance readout and its pre-flight still applies;
every other leaf (the friction mode, its waits and guards, sensing and
calibration) stays as it is.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour

from cavs_tasks.behaviours import Motion, OperatorStep

__all__ = ["to_manual"]


def _swap(parent: Behaviour, old: Behaviour, new: Behaviour) -> None:
    """Put ``new`` where ``old`` is among ``parent``'s children (and a decorator's or policy's)."""
    parent.children[parent.children.index(old)] = new
    new.parent, old.parent = parent, None
    if getattr(parent, "decorated", None) is old:
        parent.decorated = new  # type: ignore[attr-defined]
    selected = getattr(getattr(parent, "policy", None), "children", None)
    if isinstance(selected, list) and old in selected:
        selected[selected.index(old)] = new


def to_manual(root: Behaviour) -> Behaviour:
    """Replace every arm motion of a built tree by an OperatorStep carrying it.

    Returns:
        The root (a new OperatorStep when the root itself is a motion). Node
        names are kept: each step is named as its motion.
    """
    if isinstance(root, Motion):
        return OperatorStep(motion=root)
    for node in list(root.iterate()):
        for child in list(node.children):
            if isinstance(child, Motion):
                _swap(node, child, OperatorStep(motion=child))
    return root
