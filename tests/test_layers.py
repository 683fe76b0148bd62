"""Imports flow downward only: every module of the package sits in one layer of LAYERS.

A module may import its own unit and the units of lower layers, never a higher
layer nor a sibling unit of its own layer (the simulator and the ROS 2 drivers
are siblings: neither imports the other). Every import counts: at module top,
inside functions and under ``TYPE_CHECKING``. There is no allow-list; a new
package gets a place in LAYERS or the test fails.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cavs_tasks"

#: Lowest first. Each layer holds units; a unit is the module prefixes it covers.
LAYERS: tuple[tuple[tuple[str, ...], ...], ...] = (
    (("errors", "yaml_file"), ("arguments",)),
    (("model",),),
    (("perception",),),
    (("control",),),
    (("drivers", "drivers.base"),),
    (("kinematics",),),
    (("task", "task.scene", "task.route", "task.goals", "task.verdict"),),
    (("drivers.sim",), ("drivers.ros2",)),
    (("task.plan",), ("band",)),
    (("behaviours",),),
    (("trees",),),
    (("recording",),),
    (("runtime",),),
    (("campaign",),),
    (("plots",),),
    (("recording.inspect",),),
    (("nodes",),),
    # The MuJoCo engine: above the simulator whose arm, gripper commands and
    # cameras it reuses; its run assembly above the runtime it assembles.
    (("drivers.mujoco",),),
    (("drivers.mujoco.session",),),
    (("cli",), ("testing",)),
)


def _unit_of(module: str) -> tuple[int, tuple[str, ...]] | None:
    """(layer, unit) of a module path relative to the package, by its longest prefix."""
    best: tuple[int, tuple[str, ...], int] | None = None
    for layer, units in enumerate(LAYERS):
        for unit in units:
            for prefix in unit:
                if (module == prefix or module.startswith(prefix + ".")) and (
                    best is None or len(prefix) > best[2]
                ):
                    best = (layer, unit, len(prefix))
    return None if best is None else (best[0], best[1])


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def package_imports(source: str, module: str, is_package: bool) -> list[tuple[int, str]]:
    """(line, module) of every import of the package in ``source``, relative ones resolved.

    Args:
        source: Python source text.
        module: The importing module, relative to the package ("" for the package itself).
        is_package: Whether it is a package's ``__init__``.
    """
    found: list[tuple[int, str]] = []
    here = module.split(".") if module else []
    base = here if is_package else here[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [
                (node.lineno, a.name.removeprefix("cavs_tasks").lstrip("."))
                for a in node.names
                if a.name == "cavs_tasks" or a.name.startswith("cavs_tasks.")
            ]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[: len(base) - (node.level - 1)]
                target = ".".join([*anchor, *([node.module] if node.module else [])])
            elif node.module == "cavs_tasks" or (node.module or "").startswith("cavs_tasks."):
                target = (node.module or "").removeprefix("cavs_tasks").lstrip(".")
            else:
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}" if target else alias.name
                found.append((node.lineno, sub if _is_module(sub) else target))
    return found


def _is_module(name: str) -> bool:
    path = PACKAGE.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Each import in ``source`` that goes up or sideways, as a sentence."""
    own = _unit_of(module)
    if own is None:
        return [f"{module or 'cavs_tasks'}: not in any layer"]
    out = []
    for line, target in package_imports(source, module, is_package):
        if not target:
            continue  # the package's root: imports nothing
        theirs = _unit_of(target)
        if theirs is None:
            out.append(f"{module}:{line} imports {target}, which is in no layer")
        elif theirs[1] != own[1] and theirs[0] >= own[0]:
            way = "sideways" if theirs[0] == own[0] else "up"
            out.append(f"{module}:{line} imports {target} ({way}: layer {theirs[0]} from {own[0]})")
    return out


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if p != PACKAGE / "__init__.py")


@pytest.mark.parametrize("path", _modules(), ids=lambda p: _module_name(p))
def test_imports_flow_downward(path: Path) -> None:
    module = _module_name(path)
    assert violations(path.read_text(), module, path.name == "__init__.py") == []


def test_an_upward_import_inside_a_function_is_caught() -> None:
    source = "def f():\n    from cavs_tasks.runtime.friction_loop import FrictionModeLoop\n"
    assert violations(source, "drivers.ros2.backend") == [
        "drivers.ros2.backend:2 imports runtime.friction_loop (up: layer 12 from 7)"
    ]


def test_a_sibling_driver_and_a_type_checking_import_are_caught() -> None:
    source = (
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from cavs_tasks.drivers.sim import arm\n"
    )
    assert violations(source, "drivers.ros2.arm") == [
        "drivers.ros2.arm:3 imports drivers.sim.arm (sideways: layer 7 from 7)"
    ]


def test_a_relative_import_is_resolved() -> None:
    assert violations("from . import tube\n", "drivers.sim.world") == []
    assert violations("from ...runtime import runner\n", "drivers.sim.world") == [
        "drivers.sim.world:1 imports runtime.runner (up: layer 12 from 7)"
    ]


def test_the_simulator_may_use_the_plate_but_not_the_planner() -> None:
    assert violations("from cavs_tasks.task.scene import Scene\n", "drivers.sim.tube") == []
    assert violations("from cavs_tasks.task.plan import Planner\n", "drivers.sim.tube") != []


def test_a_module_outside_every_layer_is_refused() -> None:
    assert violations("", "gadgets.widget") == ["gadgets.widget: not in any layer"]
