"""Task trees: the tube routine (Python and BT XML), the XML loader, named tasks, pre-flight.

- :func:`tube_routine` builds the routine of Sec. V-C in Python;
  ``tube_routine.xml`` is the same tree in BT XML.
- :func:`load_tree` loads a user's BehaviorTree.CPP v4 XML file, reporting
  every fault with its file and line (:class:`~cavs_tasks.errors.TreeLoadError`);
  :mod:`.standard` holds BT.CPP's standard nodes, :mod:`.compat` the
  py_trees-only names and their BT.CPP equivalents.
- :func:`~cavs_tasks.trees.groot.tree_nodes_model`: Groot2's node palette
  (``cavs-tasks tree models``).
- :data:`TASKS` / :func:`find_tasks` / :func:`build_task`: the task files of
  the package ("tube-routine", "slide-to-regrasp", "pull-through", each
  composed only from the library) and of users' folders, each declaring its
  goal (:func:`read_task`).
- :func:`show_tree`: the body of ``cavs-tasks tree show TASK``.
- :func:`register_leaf` / :func:`register_leaves_from`: a user's own leaves
  as BT XML nodes (:mod:`.user_leaves`; also ``--leaves`` and plugins).
- :func:`preflight`: refuses a tree that would leave the arm's or the
  fingers' limits, before it moves.

Each name is imported from its module when first used, so ``cavs-tasks tree
list`` reads :data:`TASKS` without loading the behaviours and the model.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cavs_tasks.trees.loader import LEAF_TAGS, load_tree
    from cavs_tasks.trees.preflight import Problem, preflight
    from cavs_tasks.trees.routine import STEPS, check_scene_names, tube_routine
    from cavs_tasks.trees.show import port_summary, show_tree
    from cavs_tasks.trees.tasks import (
        TASKS,
        TREES_DIR,
        TaskSpec,
        build_task,
        find_tasks,
        read_task,
        task_file,
        task_spec,
    )
    from cavs_tasks.trees.user_leaves import register_leaf, register_leaves_from

_MODULE_OF = {
    "LEAF_TAGS": "loader",
    "load_tree": "loader",
    "Problem": "preflight",
    "preflight": "preflight",
    "STEPS": "routine",
    "check_scene_names": "routine",
    "tube_routine": "routine",
    "port_summary": "show",
    "show_tree": "show",
    "TASKS": "tasks",
    "TREES_DIR": "tasks",
    "TaskSpec": "tasks",
    "build_task": "tasks",
    "find_tasks": "tasks",
    "read_task": "tasks",
    "task_file": "tasks",
    "task_spec": "tasks",
    "register_leaf": "user_leaves",
    "register_leaves_from": "user_leaves",
}

__all__ = [
    "LEAF_TAGS",
    "STEPS",
    "TASKS",
    "TREES_DIR",
    "Problem",
    "TaskSpec",
    "build_task",
    "check_scene_names",
    "find_tasks",
    "load_tree",
    "port_summary",
    "preflight",
    "read_task",
    "register_leaf",
    "register_leaves_from",
    "show_tree",
    "task_file",
    "task_spec",
    "tube_routine",
]


def __getattr__(name: str) -> Any:
    """Import ``name`` from the module that defines it, on first use (PEP 562)."""
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value
