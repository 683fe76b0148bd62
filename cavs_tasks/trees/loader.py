"""Loading users' BehaviorTree.CPP v4 XML trees, checked with the file and line of every fault.

:func:`load_tree` reads the XML with line numbers (:mod:`.xml_source`),
validates every element against the node and port tables *before* py_trees
sees it, then builds the tree with py_trees' BT XML parser
(:mod:`py_trees.parsers.behaviour_tree_xml`, marked experimental: the subset
used here is tested). Any fault is a :class:`~cavs_tasks.errors.TreeLoadError`
naming the file, the line and the field.

The accepted format is BehaviorTree.CPP v4's:

- ``<root BTCPP_format="4" main_tree_to_execute="ID">`` holding
  ``<BehaviorTree ID="...">`` elements, each with exactly one child; the
  root may declare the task's ``goal`` (a goal name, see
  :func:`cavs_tasks.trees.tasks.read_task`) and a one-line ``summary``;
- BT.CPP's standard nodes (:mod:`.standard`), with their ports as attributes;
  ``Guarded`` (:class:`~cavs_tasks.behaviours.guard.Guarded`): a motion and
  its guards; every leaf of :data:`cavs_tasks.behaviours.LEAVES`;
- ``<SubTree ID="..." name="..." port="{key}|value"/>``: instantiates a
  BehaviorTree, remapping the keys its nodes use (a remapping must name one
  of them, or a port its ``TreeNodesModel`` declares, whose default applies
  when it is not remapped, and which must be remapped without one);
  ``_autoremap="true"`` shares every key of the same name with the parent
  (BT.CPP's autoremap); ``port="{=}"`` is ``port="{port}"``;
- BT.CPP's explicit spelling, ``<Action ID="MoveTo" .../>`` (or Condition,
  Control, Decorator), is the compact ``<MoveTo .../>``;
- Groot2's ``<TreeNodesModel>`` (the palette: its SubTree models declare
  subtree ports, the rest is ignored, as BT.CPP ignores it) and editor
  metadata: attributes starting with "_" (``_uid``, ``_fullpath``, positions)
  are ignored, as BT.CPP ignores attributes that cannot be port names;
  BT.CPP's scripted conditions (``_skipIf``, ``_onSuccess``...) are refused.

A port given as ``{key}`` reads or writes a blackboard key. An input's key
must have been written before, in document order: by an output port of an
earlier node, by a SubTree remapping (a constant is checked here, at the port
that uses it), or by the caller (``inputs``); its type must be the one
written. An output port takes only a ``{key}``. py_trees-only names
(``memory=``, ``Selector``...) are refused with their BT.CPP equivalent
(:mod:`.compat`).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from py_trees.behaviour import Behaviour
from py_trees.parsers.behaviour_tree_xml import (
    build_bt_index,
    build_subtree_remapping,
    build_tree_from_xml,
)
from py_trees.ports_utils import NOOP_LOGGER, get_base_name

from cavs_tasks.behaviours import LEAVES, CavsBehaviour, Guarded
from cavs_tasks.behaviours.base import TypedPorts, bool_check
from cavs_tasks.errors import ConfigError
from cavs_tasks.task.plan import Planner
from cavs_tasks.trees.compat import PY_TREES_ATTRIBUTES, PY_TREES_TAGS, SCRIPT_ATTRIBUTES
from cavs_tasks.trees.manual import to_manual
from cavs_tasks.trees.names import qualify_names
from cavs_tasks.trees.standard import STANDARD_NODES, IfThenElse, Parallel, WhileDoElse, threshold
from cavs_tasks.trees.user_leaves import user_leaves
from cavs_tasks.trees.xml_source import XmlSource, read_xml

__all__ = ["LEAF_TAGS", "NODE_TAGS", "load_tree", "scene_problem"]

LEAF_TAGS: Mapping[str, type[CavsBehaviour]] = {cls.__name__: cls for cls in LEAVES}
"""Leaf tag -> class (exact case, as py_trees' registry matches it)."""

NODE_TAGS: Mapping[str, type[TypedPorts]] = {**LEAF_TAGS, **STANDARD_NODES}
"""Every node with ports by tag: the library's leaves and BT.CPP's standard nodes."""

_REGISTRY: dict[str, type] = {**NODE_TAGS, "Guarded": Guarded}
_KEY = re.compile(r"^\{([^{}]+)\}$")
_EXPLICIT = ("Action", "Condition", "Control", "Decorator")
_MODELS = (*_EXPLICIT, "SubTree")
_PORT_TAGS = ("input_port", "output_port", "inout_port")


def scene_problem(cls: type[TypedPorts], port: str, value: str, planner: Planner) -> str:
    """Why ``value`` of ``cls.port`` is not a name of ``planner``'s scene ("" if it is).

    Which ports name what is the node's own declaration (``cls.scene_refs()``).
    """
    kind = cls.scene_refs().get(port)
    try:
        if kind == "pose":
            planner.resolve_pose(value)
        elif kind == "grip_point":
            planner.scene.grip_point(value)
        elif kind is not None:
            raise ConfigError(f"{cls.__name__}.SCENE_REFS.{port}", '"pose" or "grip_point"', kind)
    except ConfigError as exc:
        return exc.expected
    return ""


def _key(src: XmlSource, elem: ET.Element, attr: str, value: str) -> str | None:
    """The key of a ``{key}`` reference, None for a plain value."""
    if "{" not in value and "}" not in value:
        return None
    match = _KEY.match(value)
    if match is None:
        raise src.error(elem, f"{elem.tag}.{attr}", 'a value or a "{key}" reference', value)
    return match.group(1)


def _metadata(attr: str) -> bool:
    """Whether ``attr`` is an editor's (Groot2's) or BT.CPP's own, not a port."""
    return attr.startswith("_")


def _flag(src: XmlSource, elem: ET.Element, attr: str) -> bool:
    value = elem.get(attr, "false")
    try:
        flag: bool = bool_check()(f"{elem.tag}.{attr}", value)
    except ConfigError as exc:
        raise src.error(elem, exc.field, exc.expected, value) from None
    return flag


@dataclass(frozen=True)
class _Const:
    """A SubTree remapping to a constant value."""

    value: str


@dataclass(frozen=True)
class _Ref:
    """A blackboard key, absolute."""

    key: str


@dataclass(frozen=True)
class _Written:
    """What wrote a key: its type and the line of the writer."""

    kind: Any
    line: int
    by: str


_Resolve = Callable[[str], "_Const | _Ref"]


def _type_name(kind: Any) -> str:
    return getattr(kind, "__name__", str(kind))


class _Validator:
    """Walks the trees reachable from the main one in document order, raising the first fault."""

    def __init__(
        self,
        src: XmlSource,
        planner: Planner | None,
        inputs: Mapping[str, Any],
        tags: Mapping[str, type[TypedPorts]],
    ) -> None:
        self.src = src
        self.tags = tags
        self.planner = planner
        self.trees: dict[str, ET.Element] = {}
        self.models: dict[str, dict[str, str | None]] = {}
        self.written = {f"/{k}": _Written(t, 0, "an input of load_tree") for k, t in inputs.items()}

    def run(self) -> str:
        src, root = self.src, self.src.root
        if root.tag != "root":
            raise src.error(root, "root", "a <root> document element", root.tag)
        self._attrs(root, ("main_tree_to_execute", "BTCPP_format", "goal", "summary"))
        fmt = root.get("BTCPP_format")
        if fmt is not None and fmt.strip() != "4":
            raise src.error(root, "root.BTCPP_format", '"4" (BehaviorTree.CPP v4)', fmt)
        for child in root:
            if child.tag == "BehaviorTree":
                tree_id = child.get("ID")
                if not tree_id:
                    raise src.error(child, "BehaviorTree.ID", "a tree ID", tree_id)
                if tree_id in self.trees:
                    raise src.error(child, "BehaviorTree.ID", "a unique tree ID", tree_id)
                self.trees[tree_id] = child
            elif child.tag == "TreeNodesModel":
                self._models(child)
            elif child.tag in PY_TREES_TAGS:
                raise src.error(child, child.tag, PY_TREES_TAGS[child.tag], child.tag)
            else:
                raise src.error(child, "root", "<BehaviorTree> children", child.tag)
        if not self.trees:
            raise src.error(root, "root", "at least one <BehaviorTree>", 0)
        main = root.get("main_tree_to_execute")
        if main is None:
            if len(self.trees) != 1:
                raise src.error(root, "main_tree_to_execute", f"one of {sorted(self.trees)}", None)
            main = next(iter(self.trees))
        if main not in self.trees:
            raise src.error(root, "main_tree_to_execute", f"one of {sorted(self.trees)}", main)
        self._tree(main, {}, (), root, "/", lambda key: _Ref(f"/{key}"))
        return main

    def _models(self, models: ET.Element) -> None:
        """Groot2's palette: SubTree models declare their ports; the rest is not needed here."""
        for model in models:
            if model.tag not in _MODELS:
                raise self.src.error(
                    model, "TreeNodesModel", f"a node model ({', '.join(_MODELS)})", model.tag
                )
            if not model.get("ID"):
                raise self.src.error(model, f"TreeNodesModel.{model.tag}.ID", "a node ID", None)
            if model.tag == "SubTree":
                self.models[str(model.get("ID"))] = {
                    str(port.get("name")): port.get("default")
                    for port in model
                    if port.tag in _PORT_TAGS
                }

    def _tree(
        self,
        tree_id: str,
        given: Mapping[str, _Const | _Ref],
        chain: tuple[str, ...],
        at: ET.Element,
        namespace: str,
        outer: _Resolve,
    ) -> None:
        if tree_id in chain:
            raise self.src.error(
                at, "SubTree.ID", "no cycle of subtrees", " -> ".join((*chain, tree_id))
            )
        bt = self.trees[tree_id]
        scope: dict[str, _Const | _Ref] = {}
        for attr, value in bt.attrib.items():
            if attr != "ID" and not _metadata(attr):
                key = _key(self.src, bt, attr, value)
                scope[attr] = _Const(value) if key is None else outer(key)
        scope.update(given)
        kids = list(bt)
        if len(kids) != 1:
            raise self.src.error(
                bt, f"BehaviorTree[{tree_id}]", "exactly one child (the tree's root)", len(kids)
            )
        base = namespace.rstrip("/")

        def resolve(key: str) -> _Const | _Ref:
            return scope.get(key, _Ref(f"{base}/{key}"))

        self._node(kids[0], resolve, (*chain, tree_id), namespace)

    def _attrs(self, elem: ET.Element, allowed: tuple[str, ...]) -> None:
        for attr in elem.attrib:
            if attr not in allowed and not _metadata(attr):
                raise self.src.error(
                    elem, f"{elem.tag}.{attr}", f"one of the attributes {sorted(allowed)}", attr
                )

    def _special(self, elem: ET.Element) -> None:
        """Names without dots; BT.CPP's scripts refused; ``_autoremap`` only on a SubTree."""
        name = elem.get("name")
        if name is not None and (not name.strip() or "." in name or "/" in name):
            raise self.src.error(
                elem, f"{elem.tag}.name", 'a non-empty name without "." or "/"', name
            )
        for attr in elem.attrib:
            if attr in SCRIPT_ATTRIBUTES:
                raise self.src.error(
                    elem,
                    f"{elem.tag}.{attr}",
                    "no BT.CPP script (scripted pre- and post-conditions are not supported; "
                    "use a condition node and a control)",
                    attr,
                )
            if attr == "_autoremap" and elem.tag != "SubTree":
                raise self.src.error(
                    elem, f"{elem.tag}.{attr}", "_autoremap only on a SubTree", attr
                )

    def _node(self, elem: ET.Element, resolve: _Resolve, chain: tuple[str, ...], ns: str) -> None:
        src, tag = self.src, elem.tag
        self._special(elem)
        kids = list(elem)
        if tag in self.tags:
            cls = self.tags[tag]
            self._children(elem, cls, kids)
            self._ports(elem, cls, resolve, len(kids))
        elif tag == "Guarded":
            self._attrs(elem, ("name",))
            if len(kids) < 2:
                raise src.error(elem, tag, "a motion followed by one or more guards", len(kids))
        elif tag == "SubTree":
            self._subtree(elem, resolve, chain, ns)
            return
        elif tag in PY_TREES_TAGS:
            raise src.error(elem, tag, PY_TREES_TAGS[tag], tag)
        else:
            known = sorted({*self.tags, "Guarded", "SubTree"})
            raise src.error(elem, "node", f"a known node ({', '.join(known)})", tag)
        for kid in kids:
            self._node(kid, resolve, chain, ns)

    def _children(self, elem: ET.Element, cls: type[TypedPorts], kids: list[ET.Element]) -> None:
        kind = getattr(cls, "MODEL_KIND", "Action")
        tag = elem.tag
        if issubclass(cls, CavsBehaviour) or kind == "Action":
            if kids:
                raise self.src.error(kids[0], tag, "no children (it is a leaf)", kids[0].tag)
        elif kind == "Decorator":
            if len(kids) != 1:
                raise self.src.error(elem, tag, "exactly one child (it is a decorator)", len(kids))
        elif cls in (IfThenElse, WhileDoElse):
            if len(kids) not in (2, 3):
                raise self.src.error(
                    elem, tag, "2 or 3 children (a condition, then one or two branches)", len(kids)
                )
        elif not kids:
            raise self.src.error(elem, tag, "at least one child", 0)

    def _subtree_ports(self, tree_id: str) -> set[str]:
        bt = self.trees[tree_id]
        own = {a for a in bt.attrib if a != "ID" and not _metadata(a)}
        return self._keys_used(tree_id, ()) | own | set(self.models.get(tree_id, {}))

    def _keys_used(self, tree_id: str, seen: tuple[str, ...]) -> set[str]:
        """The keys a BehaviorTree's nodes reference, with those of autoremapped subtrees."""
        if tree_id in seen or tree_id not in self.trees:
            return set()
        keys: set[str] = set()
        for elem in self.trees[tree_id].iter():
            if elem is self.trees[tree_id]:
                continue
            for attr, value in elem.attrib.items():
                match = _KEY.match(value)
                if match and attr not in ("ID", "name") and not _metadata(attr):
                    keys.add(match.group(1))
            if elem.tag == "SubTree" and _flag(self.src, elem, "_autoremap"):
                nested = self._keys_used(elem.get("ID", ""), (*seen, tree_id))
                keys |= {k for k in nested if k not in elem.attrib}
        return keys

    def autoremapped(self, elem: ET.Element) -> list[str]:
        """The keys an ``_autoremap="true"`` SubTree shares with its parent (private ones not)."""
        if not _flag(self.src, elem, "_autoremap"):
            return []
        used = self._keys_used(elem.get("ID", ""), ())
        return sorted(k for k in used if k not in elem.attrib and not k.startswith("_"))

    def model_defaults(self, elem: ET.Element) -> dict[str, str]:
        """The defaults of the TreeNodesModel ports a SubTree does not remap (BT.CPP's rule).

        Raises:
            TreeLoadError: For a model port with no default that is not remapped
                (unless the SubTree autoremaps).
        """
        tree_id = elem.get("ID", "")
        if _flag(self.src, elem, "_autoremap"):
            return {}
        defaults: dict[str, str] = {}
        for port, default in self.models.get(tree_id, {}).items():
            if port in elem.attrib:
                continue
            if default is None:
                raise self.src.error(
                    elem,
                    f"SubTree[{tree_id}].{port}",
                    "a remapping (the TreeNodesModel declares the port, with no default)",
                    None,
                )
            defaults[port] = default
        return defaults

    def _subtree(
        self, elem: ET.Element, resolve: _Resolve, chain: tuple[str, ...], ns: str
    ) -> None:
        src = self.src
        if list(elem):
            raise src.error(elem, elem.tag, "no children", len(elem))
        tree_id = elem.get("ID")
        if tree_id not in self.trees:
            raise src.error(elem, f"{elem.tag}.ID", f"one of {sorted(self.trees)}", tree_id)
        ports = self._subtree_ports(tree_id)
        given: dict[str, _Const | _Ref] = {}
        for attr, value in elem.attrib.items():
            if attr in ("ID", "name") or _metadata(attr):
                continue
            if attr not in ports:
                raise src.error(
                    elem,
                    f"SubTree[{tree_id}].{attr}",
                    f"a port of subtree {tree_id!r} ({', '.join(sorted(ports)) or 'none'})",
                    attr,
                )
            key = _key(src, elem, attr, value)
            given[attr] = _Const(value) if key is None else resolve(key)
        for port, value in self.model_defaults(elem).items():
            key = _key(src, elem, port, value)
            given[port] = _Const(value) if key is None else resolve(key)
        for key in self.autoremapped(elem):
            given[key] = resolve(key)
        name = elem.get("name") or f"{tree_id}@{src.line(elem)}"
        self._tree(tree_id, given, chain, elem, f"{ns.rstrip('/')}/{name}", resolve)

    def _ports(
        self, elem: ET.Element, cls: type[TypedPorts], resolve: _Resolve, n_kids: int
    ) -> None:
        src, tag = self.src, elem.tag
        inputs, outputs = cls.INPUT_PORTS, cls.OUTPUT_PORTS
        values: dict[str, Any] = {}
        writes: list[tuple[str, _Written]] = []
        for attr, raw in elem.attrib.items():
            if attr == "name" or _metadata(attr):
                continue
            if (tag, attr) in PY_TREES_ATTRIBUTES:
                raise src.error(
                    elem,
                    f"{tag}.{attr}",
                    f"BT.CPP ports only ({attr}= is py_trees'): {PY_TREES_ATTRIBUTES[tag, attr]}",
                    attr,
                )
            if attr not in inputs and attr not in outputs:
                known = ", ".join(sorted({*inputs, *outputs})) or "none"
                raise src.error(elem, f"{tag}.{attr}", f"a port of {tag} ({known})", attr)
            key = _key(src, elem, attr, raw)
            if attr in outputs:
                writes.append((attr, self._output(elem, attr, key, outputs[attr].data_type)))
                continue
            value, via = raw, ""
            if key is not None:
                bound = resolve(key)
                if isinstance(bound, _Ref):
                    self._read(elem, attr, key, bound, inputs[attr].data_type)
                    continue
                value, via = bound.value, f"from SubTree parameter {key!r}"
            try:
                values[attr] = cls.check(attr, value)
            except ConfigError as exc:
                raise src.error(elem, f"{tag}.{attr}", exc.expected, value, detail=via) from None
            self._scene(elem, cls, attr, value, via)
        for port, info in inputs.items():
            if info.required and not info.has_default and port not in elem.attrib:
                raise src.error(elem, f"{tag}.{port}", "a value (the port is required)", None)
            if port not in elem.attrib and info.has_default:
                self._scene(elem, cls, port, str(info.default_value), "its default")
        if cls is Parallel:
            self._thresholds(elem, values, n_kids)
        for attr, written in writes:
            bound = resolve(str(_key(src, elem, attr, elem.attrib[attr])))
            assert isinstance(bound, _Ref)
            self.written[bound.key] = written

    def _output(self, elem: ET.Element, attr: str, key: str | None, kind: Any) -> _Written:
        src, tag = self.src, elem.tag
        if key is None:
            raise src.error(
                elem, f"{tag}.{attr}", 'a "{key}" to write to (an output port)', elem.attrib[attr]
            )
        return _Written(kind, src.line(elem), f"{tag}.{attr}")

    def _read(self, elem: ET.Element, attr: str, key: str, bound: _Ref, kind: Any) -> None:
        src, tag = self.src, elem.tag
        written = self.written.get(bound.key)
        if written is None:
            raise src.error(
                elem,
                f"{tag}.{attr}",
                f'a "{{{key}}}" written before it is read (by an output port earlier in the '
                "tree, a SubTree remapping or an input of load_tree)",
                "{" + key + "}",
                detail="read before it is written",
            )
        if written.kind is not kind:
            raise src.error(
                elem,
                f"{tag}.{attr}",
                f'a "{{{key}}}" of type {_type_name(kind)}',
                _type_name(written.kind),
                detail=f"written as {_type_name(written.kind)} by {written.by} at line "
                f"{written.line}",
            )

    def _thresholds(self, elem: ET.Element, values: Mapping[str, Any], n_kids: int) -> None:
        for port, default in (("success_count", -1), ("failure_count", 1)):
            value = values.get(port, default if port not in elem.attrib else None)
            if value is not None and threshold(value, n_kids) > n_kids:
                raise self.src.error(
                    elem,
                    f"Parallel.{port}",
                    f"at most the number of children ({n_kids})",
                    value,
                )

    def _scene(
        self, elem: ET.Element, cls: type[TypedPorts], port: str, value: str, via: str
    ) -> None:
        if self.planner is None:
            return
        problem = scene_problem(cls, port, value, self.planner)
        if problem:
            raise self.src.error(
                elem,
                f"{elem.tag}.{port}",
                f"{problem} of scene {self.planner.scene.name!r}",
                value,
                detail=via,
            )


def _normalise(src: XmlSource) -> None:
    """BT.CPP's shorthand and explicit spellings, made compact.

    ``<Action ID="MoveTo" .../>`` is ``<MoveTo .../>`` (likewise Condition,
    Control, Decorator), and ``port="{=}"`` is ``port="{port}"``, the key of
    the port's own name.
    """
    for bt in src.root.findall("BehaviorTree"):
        for elem in bt.iter():
            if elem.tag in _EXPLICIT and elem.get("ID"):
                elem.tag = elem.attrib.pop("ID")
            for attr, value in elem.attrib.items():
                if value == "{=}":
                    elem.set(attr, "{" + attr + "}")


def _for_py_trees(src: XmlSource, validator: _Validator) -> None:
    """Expand ``_autoremap`` into remappings; drop editor metadata (py_trees would misread it)."""
    for elem in (e for bt in src.root.findall("BehaviorTree") for e in bt.iter()):
        if elem.tag == "SubTree":
            for port, value in validator.model_defaults(elem).items():
                elem.set(port, value)
            for key in validator.autoremapped(elem):
                elem.set(key, "{" + key + "}")
        for attr in [a for a in elem.attrib if _metadata(a)]:
            del elem.attrib[attr]


def load_tree(
    source: str | Path,
    planner: Planner | None = None,
    *,
    manual: bool = False,
    inputs: Mapping[str, type] | None = None,
) -> Behaviour:
    """Load, check and build a BT XML tree.

    Its nodes are the library's leaves, BT.CPP's standard nodes, and the
    users' leaves registered by :mod:`cavs_tasks.trees.user_leaves`
    (``register_leaf``, ``--leaves MODULE``, or an installed plugin).

    Args:
        source: A file path, or XML text (a string starting with "<").
        planner: When given, pose names and grip points are checked against
            its scene.
        manual: Replace every motion by an :class:`OperatorStep` (the arm is
            moved by hand; the friction mode stays automatic).
        inputs: Blackboard keys (at the root, by name) and their types that
            the caller writes before the first tick; ``{key}`` inputs may read them.

    Returns:
        The root of the tree, not yet set up. Node names are the XML
        ``name`` attributes (the tag when absent), qualified by their step
        (``Grasp/SetMode``, :func:`~cavs_tasks.trees.names.qualify_names`).

    Raises:
        TreeLoadError: For a file that cannot be read, malformed XML, an
            unknown node or attribute (a py_trees-only one names its BT.CPP
            equivalent), a missing or invalid port value, a ``{key}`` read
            before it is written or of another type, a remapping to an unknown
            port, an unknown scene name, or a tree py_trees cannot build.
        ConfigError: If an installed leaf plugin cannot be loaded.
    """
    src = read_xml(source)
    _normalise(src)
    users = user_leaves()
    validator = _Validator(src, planner, inputs or {}, {**NODE_TAGS, **users})
    main = validator.run()
    _for_py_trees(src, validator)
    bt_index = build_bt_index(src.root)
    try:
        remapping = build_subtree_remapping(bt_index[main], bt_index, {}, "/", NOOP_LOGGER)
        root = build_tree_from_xml(
            bt_index[main], remapping, {**_REGISTRY, **users}, bt_index, logger=NOOP_LOGGER
        )
    except Exception as exc:
        raise src.error(
            src.root,
            "py_trees",
            "a tree py_trees' XML parser can build",
            show_got=False,
            detail=f"{type(exc).__name__}: {exc}",
        ) from exc
    for node in root.iterate():
        node.name = get_base_name(node.name, strip_uuid=True)
    return qualify_names(to_manual(root) if manual else root)
