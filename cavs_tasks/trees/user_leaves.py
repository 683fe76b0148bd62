"""Users' own leaves in BT XML, by tag: BehaviorTree.CPP's ``registerNodeType`` and plugins.

A leaf a user writes (a :class:`~cavs_tasks.behaviours.base.CavsBehaviour`
subclass, README "Your own leaf") is usable in BT XML once registered, in one
of three ways:

- in Python, :func:`register_leaf` (a class, under its class name or another
  tag), as BT.CPP's ``factory.registerNodeType<T>("Tag")``;
- from the command line, ``--leaves MODULE`` (``run``, ``campaign``, ``tree``;
  a module name or a ``.py`` file): the module is imported and every class in
  its ``LEAVES`` sequence is registered (:func:`register_leaves_from`);
- as an installed plugin: a distribution's entry point in the group
  ``cavs_tasks.leaves`` names a module (``any = "pkg.leaves"``: its
  ``LEAVES``) or one class (``Tag = "pkg.leaves:MyLeaf"``: the entry point's
  name is the tag); plugins are loaded the first time a tree is loaded, as
  BT.CPP loads its plugins.

A registered leaf is checked, pre-flighted and drawn in Groot2's palette like
the library's own: its ports, ``SCENE_REFS`` and ``limit_problems`` are all
the loader and pre-flight read. A tag already taken by the library's nodes,
or by another class, is refused.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import re
import sys
from collections.abc import Iterable, Mapping
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType

from cavs_tasks.behaviours import LEAVES, CavsBehaviour
from cavs_tasks.errors import ConfigError
from cavs_tasks.trees.standard import STANDARD_NODES

__all__ = [
    "ENTRY_POINT_GROUP",
    "register_leaf",
    "register_leaves",
    "register_leaves_from",
    "user_leaves",
]

ENTRY_POINT_GROUP = "cavs_tasks.leaves"
"""The entry-point group of installed leaf plugins (a module with ``LEAVES``, or a class)."""

_TAG = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = frozenset({*(c.__name__ for c in LEAVES), *STANDARD_NODES, "Guarded", "SubTree"})
_USER: dict[str, type[CavsBehaviour]] = {}
_PLUGINS_LOADED = False


def register_leaf(cls: type[CavsBehaviour], tag: str | None = None) -> str:
    """Make ``cls`` a BT XML node named ``tag`` (its class name by default); returns the tag.

    Registering the same class under the same tag again does nothing.

    Raises:
        ConfigError: If ``cls`` is not a CavsBehaviour subclass, the tag is not
            an XML name, or the tag is the library's or another class's.
    """
    if not (isinstance(cls, type) and issubclass(cls, CavsBehaviour)):
        raise ConfigError("leaf", "a CavsBehaviour subclass", cls)
    name = cls.__name__ if tag is None else tag
    if not (isinstance(name, str) and _TAG.match(name)):
        raise ConfigError(f"{cls.__name__}.tag", "an XML name (letters, digits, _)", name)
    if name in _RESERVED:
        raise ConfigError(f"{cls.__name__}.tag", "a tag none of the library's nodes has", name)
    taken = _USER.get(name)
    if taken is not None and taken is not cls:
        raise ConfigError(
            f"{cls.__name__}.tag",
            f"a tag not taken ({taken.__module__}.{taken.__qualname__} has it)",
            name,
        )
    _USER[name] = cls
    return name


def register_leaves(classes: Iterable[type[CavsBehaviour]], owner: str = "leaves") -> list[str]:
    """Register each class under its class name; returns the tags.

    Raises:
        ConfigError: As :func:`register_leaf`, or if ``classes`` is not a sequence.
    """
    if isinstance(classes, (str, bytes)) or not isinstance(classes, Iterable):
        raise ConfigError(owner, "a sequence of CavsBehaviour subclasses", classes)
    return [register_leaf(cls) for cls in classes]


def register_leaves_from(module: str) -> list[str]:
    """Import ``module`` and register every class of its ``LEAVES``; returns the tags.

    Args:
        module: A module name (``my_lab.leaves``) or the path of a ``.py`` file.

    Raises:
        ConfigError: If the module cannot be imported, has no ``LEAVES``, or a
            class cannot be registered (:func:`register_leaf`).
    """
    try:
        loaded = _import(module)
    except Exception as exc:  # any import failure of a user's module is a usage error
        raise ConfigError(
            "--leaves",
            "an importable Python module or .py file",
            module,
            detail=f"{type(exc).__name__}: {exc}",
        ) from None
    return _register_module(loaded, f"--leaves {module}")


def _import(module: str) -> ModuleType:
    """A module by name, or a ``.py`` file imported once (by its resolved path)."""
    if not module.endswith(".py"):
        return importlib.import_module(module)
    path = Path(module).resolve()
    digest = hashlib.sha1(str(path).encode(), usedforsecurity=False).hexdigest()[:8]
    name = f"cavs_user_leaves_{path.stem}_{digest}"  # one module per file, not per file name
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"not a Python file: {module}")
    loaded = importlib.util.module_from_spec(spec)
    sys.modules[name] = loaded
    try:
        spec.loader.exec_module(loaded)
    except BaseException:
        del sys.modules[name]
        raise
    return loaded


def user_leaves() -> Mapping[str, type[CavsBehaviour]]:
    """Every registered user leaf by tag, the installed plugins loaded first (once).

    Raises:
        ConfigError: If a plugin cannot be loaded or registered.
    """
    global _PLUGINS_LOADED
    if not _PLUGINS_LOADED:
        _PLUGINS_LOADED = True
        for point in entry_points(group=ENTRY_POINT_GROUP):
            owner = f"entry point {ENTRY_POINT_GROUP}:{point.name}"
            try:
                value = point.load()
            except Exception as exc:  # a broken plugin is named, not a traceback
                raise ConfigError(
                    owner,
                    "a loadable module or class",
                    point.value,
                    detail=f"{type(exc).__name__}: {exc}",
                ) from None
            if isinstance(value, ModuleType):
                _register_module(value, owner)
            else:
                register_leaf(value, point.name)
    return dict(_USER)


def _register_module(module: ModuleType, owner: str) -> list[str]:
    classes = getattr(module, "LEAVES", None)
    if classes is None:
        raise ConfigError(
            owner, "a module with LEAVES, a sequence of its CavsBehaviour classes", module.__name__
        )
    return register_leaves(classes, f"{owner}.LEAVES")
