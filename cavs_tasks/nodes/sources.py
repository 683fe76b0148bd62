"""What a fingertip camera of ``cavs-tasks camera-node`` reads from: a V4L2 device or a video file.

Standard library only: the CLI parses ``--left`` and ``--right`` with :func:`camera_source`
when it builds its parser, before anything heavy is imported.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

__all__ = ["CameraSource", "SourceKind", "camera_source"]


class SourceKind(StrEnum):
    """Where frames come from."""

    DEVICE = "device"
    """A V4L2 device (an index or a /dev path): it paces itself and may vanish and return."""
    FILE = "file"
    """A video file: paced to the node's rate; it ends, or loops with ``--loop``."""


@dataclass(frozen=True)
class CameraSource:
    """One camera's source.

    Args:
        kind: A device or a video file.
        target: The device index, or the device or file path.
    """

    kind: SourceKind
    target: int | str

    def __str__(self) -> str:
        return f"/dev/video{self.target}" if isinstance(self.target, int) else self.target


def camera_source(text: str) -> CameraSource:
    """A parser type for SOURCE: a device index, a /dev/video path, or a video file that exists.

    Raises:
        argparse.ArgumentTypeError: For anything else (argparse exits 2 naming the option).
    """
    if text.isdigit():
        return CameraSource(SourceKind.DEVICE, int(text))
    if text.startswith("/dev/"):
        return CameraSource(SourceKind.DEVICE, text)
    if Path(text).is_file():
        return CameraSource(SourceKind.FILE, text)
    raise argparse.ArgumentTypeError(
        f"expected a device index >= 0, a /dev/video path or a video file that exists, got {text!r}"
    )
