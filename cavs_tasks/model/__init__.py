"""The sensible CAVS as mathematics: camera model, friction modes, mechanics. No I/O, no clock."""

from cavs_tasks.model.geometry import CavsGeometry, Eq9Form, LinkagePose

__all__ = ["CavsGeometry", "Eq9Form", "LinkagePose"]
