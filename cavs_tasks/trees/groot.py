"""Groot2's node palette: a ``TreeNodesModel`` of every node a tree here may use.

``cavs-tasks tree models`` writes it. The format is the one BehaviorTree.CPP
4 writes (``writeTreeNodesModelXML``) and Groot2 reads and saves: one
element per node, named by its kind (Action, Condition, Control, Decorator),
with ``ID`` its tag; one ``input_port`` / ``output_port`` per port, with
``name``, ``type`` (the C++ spelling BT.CPP uses: ``double``, ``int``,
``std::string``...), ``default`` when it has one and the description as text;
the node's own description as ``<MetadataFields><Metadata description=.../>``.

A port's description is its ``PortInformation.description``, else its entry
in the class docstring's ``Args:`` (where every leaf documents its ports with
units), so the palette says what the code says.
"""

from __future__ import annotations

import inspect
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from enum import Enum
from typing import Any

from py_trees.ports import PortInformation

from cavs_tasks.behaviours import LEAVES, Guarded
from cavs_tasks.trees.standard import STANDARD_NODES
from cavs_tasks.trees.user_leaves import user_leaves

__all__ = ["cpp_type", "node_models", "tree_nodes_model"]

_CPP = {str: "std::string", float: "double", int: "int", bool: "bool"}
_ARG = re.compile(r"^    (\w+): (.*)$")
_ROLE = re.compile(r":\w+:`~?([^`]+)`")


def _plain(text: str) -> str:
    """Docstring text without Sphinx markup (roles keep their last name; no double backquotes)."""
    return _ROLE.sub(lambda m: m.group(1).rsplit(".", 1)[-1], text).replace("``", "")


def cpp_type(node: type, port: str, kind: Any) -> str:
    """The C++ type name of ``node.port`` as BT.CPP would declare it."""
    special: Mapping[str, str] = getattr(node, "CPP_TYPES", {})
    if port in special:
        return special[port]
    if isinstance(kind, type) and issubclass(kind, Enum):
        return kind.__name__
    return _CPP.get(kind, getattr(kind, "__name__", str(kind)))


def _arg_docs(node: type) -> dict[str, str]:
    """The ``Args:`` entries of ``node``'s docstring, joined onto one line each."""
    docs: dict[str, str] = {}
    current = ""
    in_args = False
    for line in (inspect.getdoc(node) or "").splitlines():
        if line.strip() == "Args:":
            in_args = True
            continue
        if not in_args:
            continue
        match = _ARG.match(line)
        if match:
            current = match.group(1)
            docs[current] = match.group(2).strip()
        elif line.startswith("        ") and current:
            docs[current] += " " + line.strip()
        elif line.strip():
            break
    return docs


def _summary(node: type) -> str:
    doc = inspect.getdoc(node) or ""
    return doc.split("\n\n", 1)[0].replace("\n", " ").strip()


def _default(info: PortInformation) -> str:
    value = info.default_value
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _model(tag: str, node: type, parent: ET.Element) -> None:
    kind = "Control" if node is Guarded else getattr(node, "MODEL_KIND", "Action")
    elem = ET.SubElement(parent, kind, {"ID": tag})
    docs = _arg_docs(node)
    for port_tag, table in (
        ("input_port", node.INPUT_PORTS),  # type: ignore[attr-defined]
        ("output_port", node.OUTPUT_PORTS),  # type: ignore[attr-defined]
    ):
        for port, info in table.items():
            attrs = {"name": port, "type": cpp_type(node, port, info.data_type)}
            if info.has_default:
                attrs["default"] = _default(info)
            text = _plain(info.description or docs.get(port, ""))
            ET.SubElement(elem, port_tag, attrs).text = text
    fields = ET.SubElement(elem, "MetadataFields")
    ET.SubElement(fields, "Metadata", {"description": _plain(_summary(node))})


def node_models(*, builtin: bool = False) -> dict[str, type]:
    """The palette's nodes by tag, sorted.

    The library's leaves, Guarded, the users' registered leaves
    (:mod:`cavs_tasks.trees.user_leaves`) and, with ``builtin``, BT.CPP's own.
    """
    library: list[type] = [*LEAVES, Guarded]
    nodes: dict[str, type] = {cls.__name__: cls for cls in library}
    nodes.update(user_leaves())
    if builtin:
        nodes.update(STANDARD_NODES)
    return dict(sorted(nodes.items()))


def tree_nodes_model(*, builtin: bool = False) -> str:
    """The palette as a BT.CPP v4 XML document (``<root><TreeNodesModel>...``).

    Args:
        builtin: Also list BT.CPP's standard nodes, which Groot2 already knows
            (BT.CPP leaves them out by default too).
    """
    root = ET.Element("root", {"BTCPP_format": "4"})
    models = ET.SubElement(root, "TreeNodesModel")
    for tag, node in node_models(builtin=builtin).items():
        _model(tag, node, models)
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{body}\n'
