"""One run of a campaign: draw the world of a seed, run the tree on it, return its row.

This is what each worker process executes. It takes only picklable inputs
(:class:`CampaignSpec` and a seed), loads the band and builds the run from
them itself, so the same function serves a local process pool and a Dask
cluster. A Python exception inside a run becomes an ``error`` row with its
traceback; it is never counted as a success.
"""

from __future__ import annotations

import shlex
import time
import traceback
from dataclasses import dataclass
from typing import Any

from cavs_tasks.band import load_band
from cavs_tasks.band.feasibility import band_safe_squeeze, hook_margin

__all__ = ["CampaignSpec", "Row", "run_draw"]

Row = dict[str, Any]
"""One run's row: seed, drawn values, feasibility, outcome, reasons, unsafe events, times."""


@dataclass(frozen=True)
class CampaignSpec:
    """What every run of a campaign shares. Plain values only: it travels to the workers.

    Args:
        task: A named task (used unless ``tree_file`` is given).
        tree_file: A BT XML file instead.
        band_file: The band file; None for the shipped default band.
        controller: "model" or "eq12".
        scene_file: A scene YAML file; None for the packaged plate.
        max_time_s: Time limit of one run, s of sim time.
        leaf_modules: Modules of users' leaves (``--leaves``), registered in
            each worker before its tree loads.
        manual: Operator mode (Sec. V-C): the simulated person moves the arm
            for every motion, each step confirmed at once (``--operator auto``).
    """

    task: str = "tube-routine"
    tree_file: str | None = None
    band_file: str | None = None
    controller: str = "model"
    scene_file: str | None = None
    max_time_s: float = 600.0
    leaf_modules: tuple[str, ...] = ()
    manual: bool = False

    def reproduce(self, seed: int) -> str:
        """The command that reruns the world of ``seed`` on its own, with its run folder."""
        words = ["cavs-tasks", "run"]
        words += ["--tree", self.tree_file] if self.tree_file else [self.task]
        words += ["--band", self.band_file or "default", "--seed", str(seed)]
        if self.controller != "model":
            words += ["--controller", self.controller]
        if self.scene_file:
            words += ["--scene", self.scene_file]
        if self.max_time_s != 600.0:
            words += ["--max-time", f"{self.max_time_s:g}"]
        for module in self.leaf_modules:
            words += ["--leaves", module]
        if self.manual:
            words += ["--manual", "--operator", "auto"]
        return shlex.join(words)


def run_draw(spec: CampaignSpec, seed: int) -> Row:
    """Run the world of ``seed``; any exception becomes an ``error`` row with its traceback."""
    wall0 = time.perf_counter()
    try:
        return _run(spec, seed, wall0)
    except Exception:  # a crashing run is recorded, never raised to the campaign
        return {
            "seed": seed,
            "outcome": "error",
            "reasons": ["the run raised an exception (traceback saved)"],
            "traceback": traceback.format_exc(),
            "wall_time_s": round(time.perf_counter() - wall0, 4),
        }


def _run(spec: CampaignSpec, seed: int, wall0: float) -> Row:
    from cavs_tasks.drivers.sim.person import AutoOperator
    from cavs_tasks.runtime.runner import RunSettings
    from cavs_tasks.runtime.session import sim_runner
    from cavs_tasks.task.scene import load_scene
    from cavs_tasks.trees.user_leaves import register_leaves_from

    for module in spec.leaf_modules:
        register_leaves_from(module)
    band = load_band(spec.band_file)
    draw = band.draw(seed)
    scene = load_scene(spec.scene_file)
    margin = hook_margin(draw, scene, squeeze_r_img=band_safe_squeeze(band))
    runner, world = sim_runner(
        task=spec.task,
        tree_file=spec.tree_file,
        scene=scene,
        seed=seed,
        controller=spec.controller,
        settings=RunSettings(max_time_s=spec.max_time_s),
        draw=draw,
        manual=spec.manual,
        operator=AutoOperator() if spec.manual else None,
    )
    result = runner.run()
    verdict = result.verdict
    unsafe = list(world.overloads)
    if verdict is not None and verdict.refused_commands:
        unsafe.append(f"{verdict.refused_commands} command(s) refused as outside the limits")
    dropped = verdict is not None and any(e.kind == "drop" for e in verdict.events)
    if dropped and not (result.stopped or result.tree_status == "FAILURE"):
        unsafe.append("the tube was dropped and the run did not end in a safe stop")
    return {
        "seed": seed,
        "values": dict(draw.values),
        "feasible": margin.feasible,
        "hook_pull_needed_n": round(margin.needed_n, 4),
        "best_grip_n": round(margin.best_grip_n, 4),
        "outcome": result.outcome,
        "reasons": list(result.reasons),
        "unsafe": unsafe,
        "sim_time_s": round(result.sim_time_s, 4),
        "wall_time_s": round(time.perf_counter() - wall0, 4),
    }
