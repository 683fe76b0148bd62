"""The fingertip camera image type and its validation."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from cavs_tasks.errors import FrameError

__all__ = ["BgrImage", "check_bgr_image"]

BgrImage = npt.NDArray[np.uint8]
"""An H x W x 3 uint8 image, channels in OpenCV's B, G, R order."""

_UINT8 = np.dtype(np.uint8)


def check_bgr_image(image: Any, field: str = "frame") -> BgrImage:
    """Check that ``image`` is a non-empty H x W x 3 uint8 BGR array.

    Args:
        image: The candidate image.
        field: Name used in the error message.

    Returns:
        The same array, typed.

    Raises:
        FrameError: Naming ``field.type``, ``field.dtype``, ``field.shape``,
            ``field.channels`` or ``field.size`` for the first problem found.
    """
    if (
        type(image) is np.ndarray
        and image.dtype is _UINT8
        and image.ndim == 3
        and image.shape[2] == 3
        and image.size
    ):
        return image  # the common case, without the reasons below
    if not isinstance(image, np.ndarray):
        raise FrameError(f"{field}.type", "a numpy.ndarray", type(image).__name__)
    if image.dtype != np.uint8:
        raise FrameError(f"{field}.dtype", "uint8", str(image.dtype))
    if image.ndim != 3:
        raise FrameError(f"{field}.shape", "H x W x 3 (three dimensions)", image.shape)
    if image.shape[2] != 3:
        raise FrameError(f"{field}.channels", "3 (BGR)", image.shape[2])
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise FrameError(f"{field}.size", "at least 1 x 1 pixels", image.shape)
    return image
