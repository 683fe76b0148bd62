"""The ``cavs-tasks`` command.

Subcommands:

- ``run TASK | --tree FILE``: run a task tree on the simulator (default),
  the MuJoCo engine or the ROS 2 robot, with live progress, a run folder and an exit code
  (0 success, 1 task failure, 2 bad usage or config); ``--band FILE --seed S``
  runs the world that seed draws from a world band;
- ``campaign TASK | --tree FILE --runs N``: N seeded draws of a world band in
  parallel, with a CSV, a summary and a plot (0 done, 1 interrupted);
- ``band``: a world band's quantities and its infeasible share;
- ``tree show TASK`` / ``tree list``: print a task's tree (unicode and dot);
- ``tree models [--out FILE] [--builtin]``: write Groot2's node palette
  (a BehaviorTree.CPP ``TreeNodesModel`` of every leaf and port);
- ``inspect RUN``: print a run's summary and re-draw its plots from its
  ``run.mcap`` alone;
- ``model-plot``: write Fig. 7 (r_img against deformation) as a PNG;
- ``sim-node``: the simulator as ROS 2 nodes (needs the ros2 extra);
- ``camera-node``: the real fingertip cameras as a ROS 2 node (needs the ros2 extra).
"""

from __future__ import annotations

import argparse
import json
import select
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cavs_tasks.arguments import integer, number
from cavs_tasks.errors import CavsError, DriverError

__all__ = ["main"]

EXIT_SUCCESS, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2


class StdinOperator:
    """An operator who confirms a step by pressing Enter in the terminal.

    Args:
        action: What Enter does, said after each prompt.
        stream: The terminal's input (standard input).
    """

    def __init__(
        self, action: str = "move the arm by hand, then press Enter", stream: Any = None
    ) -> None:
        self._action = action
        self._stream = stream if stream is not None else sys.stdin
        self._waiting = False
        self.pending = ""
        """The prompt waiting for Enter, or "" when none is."""

    def request(self, prompt: str) -> None:
        """Print the request (a line starting ">>> "); the next Enter confirms it."""
        self._waiting = True
        self.pending = prompt
        print(f"\n>>> {prompt} -- {self._action}", flush=True)

    def show(self) -> None:
        """Print the pending prompt again (a line starting "... still waiting: ")."""
        if self.pending:
            print(f"... still waiting: {self.pending} -- {self._action}", flush=True)

    def confirmed(self) -> bool:
        """Whether Enter was pressed since the request (non-blocking).

        A line with anything but blanks is not a confirmation: the error is
        printed and the prompt waits on.

        Raises:
            DriverError: If the terminal's input has ended (nobody can confirm).
        """
        if not self._waiting:
            return False
        stream = self._stream
        if stream.closed:
            raise DriverError("stdin", "a terminal to confirm the step with Enter", "closed")
        ready, _, _ = select.select([stream], [], [], 0.0)
        if not ready:
            return False
        line = stream.readline()
        if line == "":
            raise DriverError("stdin", "a terminal to confirm the step with Enter", "end of input")
        if line.strip():
            error = CavsError("operator input", "Enter alone (an empty line)", line.strip())
            print(f"cavs-tasks: {error}; still waiting", flush=True)
            self.show()
            return False
        self._waiting = False
        self.pending = ""
        return True


class Progress:
    """Live progress: the active step, each finger's r_img and mode, the tree when it changes."""

    def __init__(self, interval_s: float = 0.5) -> None:
        self._interval = interval_s
        self._last_wall = 0.0
        self._last_step = ""
        self._friction: Any = None
        self._operator: StdinOperator | None = None

    def attach(self, friction: Any, operator: StdinOperator | None = None) -> None:
        """Show the finger states of ``friction`` (the run's friction-mode loop).

        ``operator``: a terminal operator whose pending prompt is shown again
        under each tree drawn, so it is the last thing on the screen.
        """
        self._friction = friction
        self._operator = operator

    def __call__(self, t: float, tick: int, root: Any) -> None:
        import py_trees

        from cavs_tasks.runtime.recorder import active_step

        step = active_step(root)
        if step != self._last_step:
            self._last_step = step
            print(f"\n== t = {t:6.1f} s  step {step}")
            print(py_trees.display.unicode_tree(root, show_status=True), flush=True)
            if self._operator is not None:
                self._operator.show()
        now = time.monotonic()
        if now - self._last_wall < self._interval:
            return
        self._last_wall = now
        friction = self._friction
        if friction is None:
            return
        from cavs_tasks.drivers.base import FINGERS

        parts = []
        for f in FINGERS:
            s = friction.state(f)
            target = s.target.value if s.target else "-"
            parts.append(
                f"{f.value} r_img {s.r_img * 100:5.1f} % {s.mode.value:<10} (target {target})"
            )
        print(f"t = {t:6.1f} s  {step:<12} " + "  ".join(parts), flush=True)


def _cmd_run(args: argparse.Namespace) -> int:
    from cavs_tasks.recording import RecordingOptions
    from cavs_tasks.runtime.runner import RunSettings

    if (args.task is None) == (args.tree is None):
        raise CavsError("run", "a TASK name or --tree FILE (exactly one)", None, show_got=False)
    progress = None if args.json or args.quiet else Progress()
    operator = _operator_for(args, progress is not None)
    # On the robot frames arrive on their own schedule: look for them 8 times a
    # camera period (at 30 Hz a frame then waits at most about 4 ms).
    oversample = 8 if args.backend == "ros2" else 1
    settings = RunSettings(
        max_time_s=args.max_time,
        loop_oversample=oversample,
        operator_timeout_s=args.operator_timeout,
    )
    recording = RecordingOptions(mcap=not args.no_mcap, images=args.mcap_images, video=args.video)
    name = args.task or Path(args.tree).stem
    out = Path(args.out) if args.out else Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{name}"
    world: dict[str, Any] | None = None
    if args.band is not None and args.backend != "sim":
        raise CavsError("--band", "the simulator backend (a robot's world is not drawn)", args.band)
    if args.backend == "sim":
        from cavs_tasks.runtime.session import sim_runner

        draw = None
        if args.band is not None:
            draw, world = _draw(args.band, args.seed, args.scene)

        runner, _ = sim_runner(
            task=args.task or "tube-routine",
            tree_file=args.tree,
            scene_file=args.scene,
            seed=args.seed,
            controller=args.controller,
            manual=args.manual,
            operator=operator,
            record=True,
            settings=settings,
            on_tick=progress,
            recording=recording,
            run_dir=out,
            draw=draw,
            goal=args.goal,
            tasks_dirs=args.tasks_dir or (),
        )
        backend_close = None
    elif args.backend == "mujoco":
        try:
            from cavs_tasks.drivers.mujoco.session import mujoco_runner
        except ImportError as exc:
            raise CavsError(
                "--backend",
                "the mujoco extra installed (pip install 'cavs_tasks[mujoco]')",
                str(exc),
                show_got=False,
            ) from None
        runner, _ = mujoco_runner(
            task=args.task or "tube-routine",
            tree_file=args.tree,
            scene_file=args.scene,
            seed=args.seed,
            controller=args.controller,
            manual=args.manual,
            operator=operator,
            record=True,
            settings=settings,
            on_tick=progress,
            goal=args.goal,
            tasks_dirs=args.tasks_dir or (),
        )
        backend_close = None
    else:
        from cavs_tasks.runtime.session import ros2_runner

        try:
            import rclpy  # noqa: F401  (the ros2 extra; ros2_runner imports it when called)
        except ImportError as exc:
            raise CavsError(
                "--backend",
                "the ros2 extra installed (pip install 'cavs_tasks[ros2]')",
                str(exc),
                show_got=False,
            ) from None
        runner, backend = ros2_runner(
            task=args.task or "tube-routine",
            tree_file=args.tree,
            scene_file=args.scene,
            controller=args.controller,
            config_file=args.ros_config,
            manual=args.manual,
            record=True,
            on_tick=progress,
            settings=settings,
            recording=recording,
            run_dir=out,
            goal=args.goal,
            tasks_dirs=args.tasks_dir or (),
            operator_auto=args.manual and args.operator == "auto",
        )
        backend_close = backend.close
    if progress is not None:
        progress.attach(runner.loop, operator if isinstance(operator, StdinOperator) else None)
    try:
        result = runner.run()
    finally:
        if backend_close is not None:
            backend_close()
    summary = result.summary()
    summary.update(
        {
            "task": name,
            "backend": args.backend,
            "seed": args.seed,
            "controller": args.controller,
            "run_dir": str(out),
        }
    )
    if world is not None:
        summary["world"] = world
    if runner.recorder is not None:
        runner.recorder.write(out, summary)
        if args.plot and runner.recorder.frames:
            from cavs_tasks.plots.run import plot_r_img

            plot_r_img(runner.recorder.frames, out / "r_img.png")
    if args.json:
        print(json.dumps(summary, sort_keys=True))
    else:
        print(
            f"\n{result.outcome.upper()} after {result.sim_time_s:.1f} s "
            f"({result.wall_time_s:.2f} s wall, {result.frames} frames); run folder {out}"
        )
        for reason in result.reasons:
            print(f"  - {reason}")
    return EXIT_SUCCESS if result.outcome == "success" else EXIT_FAILURE


def _operator_for(args: argparse.Namespace, verbose: bool) -> Any:
    """Who confirms the operator steps of ``run``: None, a terminal, or the automatic one.

    Raises:
        CavsError: For an operator option without ``--manual``, ``--manual``
            on the MuJoCo engine, or a terminal operator on the simulator with
            no terminal on standard input. Over ROS 2 the backend's operator
            confirms (``/cavs_tasks/continue``, and with ``--operator auto``
            sim-node's simulated person): None is returned.
    """
    if not args.manual:
        if args.operator is not None or args.operator_timeout is not None:
            flag = "--operator" if args.operator is not None else "--operator-timeout"
            raise CavsError(
                flag, "--manual as well (operator steps exist only there)", None, show_got=False
            )
        return None
    kind = args.operator or "terminal"
    if args.backend == "mujoco":
        # Its simulated person is not built: nothing would move the arm there.
        raise CavsError(
            "--manual", "the sim or ros2 backend (no simulated person on MuJoCo)", args.backend
        )
    if args.backend == "ros2":
        # Confirmed on /cavs_tasks/continue; with auto also by sim-node's person letting go.
        return None
    if kind == "auto":
        from cavs_tasks.drivers.sim.person import AutoOperator

        return AutoOperator(
            (lambda p: print(f"\n>>> {p} -- confirmed (--operator auto)", flush=True))
            if verbose
            else None
        )
    if not sys.stdin.isatty():
        raise CavsError(
            "--manual",
            "a terminal on standard input to confirm each operator step with Enter, "
            "or --operator auto",
            "standard input that is not a terminal",
        )
    # Ctrl-C at a prompt is the person's safe stop. A process started from a shell that
    # ran it in the background inherits an ignored SIGINT, and Python then installs no
    # KeyboardInterrupt handler: install it, since a person at this terminal expects one.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    return StdinOperator("press Enter and the simulated person moves the arm there")


def _band_file(text: str) -> str | None:
    """``--band`` as :func:`~cavs_tasks.band.load_band` takes it: "default" is the shipped band."""
    return None if text == "default" else text


def _draw(band_arg: str, seed: int, scene_file: str | None) -> tuple[Any, dict[str, Any]]:
    """The world ``seed`` draws from the band, and what the run's summary says of it."""
    from cavs_tasks.band import PENDING, load_band
    from cavs_tasks.band.feasibility import band_safe_squeeze, hook_margin
    from cavs_tasks.task.scene import load_scene

    band = load_band(_band_file(band_arg))
    draw = band.draw(seed)
    margin = hook_margin(draw, load_scene(scene_file), squeeze_r_img=band_safe_squeeze(band))
    return draw, {
        "band": band.name,
        "band_source": band.source,
        "seed": seed,
        "values": {k: round(v, 6) for k, v in draw.values.items()},
        "nominal": band.nominal,
        "pending": [p for p in PENDING if p in band.drawn],
        "feasible": margin.feasible,
        "infeasible_reason": margin.reason,
    }


def _cmd_campaign(args: argparse.Namespace) -> int:
    import os
    from contextlib import nullcontext

    from cavs_tasks.band import load_band
    from cavs_tasks.campaign import (
        CampaignSpec,
        Progress,
        dask_executor,
        process_pool,
        run_campaign,
        write_campaign,
    )
    from cavs_tasks.campaign.report import PLOT_NAME
    from cavs_tasks.drivers.sim.person import AutoOperator
    from cavs_tasks.runtime.session import sim_runner

    if (args.task is None) == (args.tree is None):
        raise CavsError(
            "campaign", "a TASK name or --tree FILE (exactly one)", None, show_got=False
        )
    runs: int = args.runs
    band_file = _band_file(args.band)
    band = load_band(band_file)
    spec = CampaignSpec(
        task=args.task or "tube-routine",
        tree_file=args.tree,
        band_file=band_file,
        controller=args.controller,
        scene_file=args.scene,
        max_time_s=args.max_time,
        leaf_modules=tuple(args.leaves or ()),
        manual=args.manual,
    )
    # Everything but the world is the same for every run: check it once, here,
    # so a bad task, tree or scene is a usage error and not N errored runs.
    sim_runner(
        task=spec.task,
        tree_file=spec.tree_file,
        scene_file=spec.scene_file,
        controller=spec.controller,
        manual=spec.manual,
        operator=AutoOperator() if spec.manual else None,
    )
    seeds = range(args.first_seed, args.first_seed + runs)
    name = args.task or Path(args.tree).stem
    out = (
        Path(args.out)
        if args.out
        else Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-campaign-{name}"
    )
    cluster = dask_executor(args.scheduler) if args.scheduler else nullcontext(None)
    with cluster as dask:
        if dask is not None:
            factory, workers = dask
        else:
            factory = process_pool
            cores = os.cpu_count() or 1
            workers = cores if args.workers is None else args.workers
        progress = None if args.json or args.quiet else Progress(runs)
        result = run_campaign(spec, seeds, workers, factory, on_row=progress)
    summary = write_campaign(out, result, spec, band, runs)
    if result.rows:
        from cavs_tasks.plots.campaign import plot_success

        plot_success(result.rows, band, out / PLOT_NAME)
    if args.json:
        print(json.dumps(summary, sort_keys=True))
    else:
        every, feasible = summary["all"], summary["feasible"]
        state = "INTERRUPTED" if result.partial else "DONE"
        print(
            f"\n{state}: {every['successes']}/{every['runs']} succeeded "
            f"(95 % Wilson {every['wilson95'][0]:.3f}-{every['wilson95'][1]:.3f}); "
            f"feasible {feasible['successes']}/{feasible['runs']}; "
            f"{summary['errors']} errored, {summary['unsafe']['runs']} with unsafe events; "
            f"{result.wall_time_s:.1f} s wall on {workers} workers; folder {out}"
        )
        for reason, count in list(summary["failures_by_reason"].items())[:8]:
            print(f"  {count:5d}  {reason}")
    return EXIT_FAILURE if result.partial else EXIT_SUCCESS


def _cmd_band(args: argparse.Namespace) -> int:
    from cavs_tasks.band import PENDING, load_band
    from cavs_tasks.band.feasibility import band_safe_squeeze, feasibility_table
    from cavs_tasks.campaign.stats import binned_share

    band = load_band(_band_file(args.band))
    draws: int = args.draws
    table = feasibility_table(band, range(draws))
    drawn = [band.draw(s).values for s in range(draws)]
    flags = [not m.feasible for m in table.values()]
    sc_flags = [m.needed_n > m.sc_grip_n for m in table.values()]
    force_flags = [m.needed_n > m.best_grip_n for m in table.values()]
    report: dict[str, Any] = {
        "band": band.name,
        "source": band.source,
        "draws": draws,
        "infeasible_share": round(sum(flags) / draws, 4),
        "safe_squeeze_r_img": round(band_safe_squeeze(band), 4),
        "beyond_sc_target_share": round(sum(sc_flags) / draws, 4),
        "beyond_overload_force_share": round(sum(force_flags) / draws, 4),
        "quantities": {},
    }
    for name, q in band.quantities.items():
        entry: dict[str, Any] = {
            "nominal": q.nominal,
            "range": [q.low, q.high],
            "distribution": q.distribution,
            "unit": q.spec.unit,
            "pending": name in PENDING,
        }
        if q.distribution != "fixed":
            values = [d[name] for d in drawn]
            entry["infeasible_by_bin"] = [
                {"range": [round(a, 6), round(b, 6)], "infeasible": k, "draws": n}
                for a, b, k, n in binned_share(values, flags, q.low, q.high)
            ]
        report["quantities"][name] = entry
    if args.json:
        print(json.dumps(report, sort_keys=True))
        return EXIT_SUCCESS
    print(f"band {band.name} ({band.source}): {draws} draws")
    print(
        f"infeasible (hook B needs more pull than the grip at the safe squeeze, r_img "
        f"{report['safe_squeeze_r_img']:.3f}): {report['infeasible_share'] * 100:.1f} %; "
        f"beyond the grip at the overload force: "
        f"{report['beyond_overload_force_share'] * 100:.1f} %; beyond the SC target's grip: "
        f"{report['beyond_sc_target_share'] * 100:.1f} %"
    )
    print(
        f"{'quantity':<26} {'nominal':>9} {'range':>19} {'distribution':<12} infeasible by quarter"
    )
    for name, e in report["quantities"].items():
        shares = " ".join(
            f"{100 * b['infeasible'] / b['draws']:5.1f}%" if b["draws"] else "    -"
            for b in e.get("infeasible_by_bin", [])
        )
        note = " (pending)" if e["pending"] else ""
        print(
            f"{name:<26} {e['nominal']:>9g} [{e['range'][0]:>7g}, {e['range'][1]:>7g}] "
            f"{e['distribution']:<12} {shares}{note}"
        )
    return EXIT_SUCCESS


def _cmd_tree(args: argparse.Namespace) -> int:
    from cavs_tasks.trees import find_tasks  # reads the task files' roots only

    tasks = find_tasks(args.tasks_dir or ())
    if args.action == "list":
        for spec in tasks.values():
            print(f"{spec.name:<18} {spec.summary} [goal: {spec.goal}]")
        return EXIT_SUCCESS
    if args.action == "models":
        from cavs_tasks.trees.groot import tree_nodes_model

        text = tree_nodes_model(builtin=args.builtin)
        if args.out is None:
            print(text, end="")
            return EXIT_SUCCESS
        try:
            Path(args.out).write_text(text, encoding="utf-8")
        except OSError as exc:
            raise CavsError(
                "tree models --out", "a writable file", args.out, detail=exc.strerror or ""
            ) from None
        print(f"wrote {args.out}")
        return EXIT_SUCCESS
    if args.name is None:
        raise CavsError("tree show", f"a task name, one of {list(tasks)}", None, show_got=False)
    from cavs_tasks.trees import show_tree  # the leaves and the model: not for `tree list`

    print(show_tree(args.name, tasks_dirs=args.tasks_dir or ()))
    return EXIT_SUCCESS


def _cmd_inspect(args: argparse.Namespace) -> int:
    from cavs_tasks.recording.inspect import inspect_run

    print(inspect_run(Path(args.run), Path(args.out) if args.out else None))
    return EXIT_SUCCESS


def _cmd_model_plot(args: argparse.Namespace) -> int:
    from cavs_tasks.plots import model_plot

    code: int = model_plot.run(args)
    return code


def _cmd_sim_node(args: argparse.Namespace) -> int:
    from cavs_tasks.nodes.commands import sim_node_main

    code: int = sim_node_main(args)
    return code


def _cmd_camera_node(args: argparse.Namespace) -> int:
    try:
        import rclpy  # noqa: F401  (the ros2 extra; the node imports it when called)
    except ImportError as exc:
        raise CavsError(
            "camera-node",
            "the ros2 extra installed (pip install 'cavs_tasks[ros2]')",
            str(exc),
            show_got=False,
        ) from None
    from cavs_tasks.nodes.commands import camera_node_main

    code: int = camera_node_main(args)
    return code


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cavs-tasks",
        description="Behaviour-tree tasks on a gripper with sensible CAVS fingertips.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a task tree on the simulator or the robot")
    run.add_argument("task", nargs="?", help="a named task (see `cavs-tasks tree list`)")
    run.add_argument("--tree", help="a BT XML file to run instead of a named task")
    run.add_argument(
        "--backend",
        choices=("sim", "mujoco", "ros2"),
        default="sim",
        help="the planar simulator (default), the MuJoCo engine (mujoco extra) or ROS 2",
    )
    run.add_argument("--scene", help="a scene YAML file (default: the packaged Fig. 10 plate)")
    run.add_argument("--seed", type=integer(0), default=0, help="simulator seed (default 0)")
    run.add_argument(
        "--band",
        help="a world band YAML file, or 'default': run the world --seed draws from it",
    )
    run.add_argument("--out", help="run folder (default runs/<time>-<task>)")
    run.add_argument("--json", action="store_true", help="print one JSON summary, no progress")
    run.add_argument(
        "--plot",
        action="store_true",
        help="also draw r_img.png in the run folder (Fig. 11; matplotlib, slower than the run)",
    )
    run.add_argument(
        "--manual",
        action="store_true",
        help="operator mode (Sec. V-C): a person moves the arm, the friction mode stays "
        "automatic; on the simulator a simulated person moves it once you press Enter",
    )
    run.add_argument(
        "--operator",
        choices=("terminal", "auto"),
        help="with --manual: who confirms each step, you (default: Enter at the terminal on "
        "the simulator, /cavs_tasks/continue over ROS 2) or nobody (auto: the simulated person "
        "goes at once; over ROS 2, sim-node --operator-hands moves the arm and each step is "
        "confirmed when it lets go, the distance gate deciding; tests, CI)",
    )
    run.add_argument(
        "--operator-timeout",
        type=number("s", above=0.0),
        help="with --manual: fail a step whose confirmation takes longer than this, s "
        "(default: wait for ever)",
    )
    run.add_argument(
        "--controller",
        choices=("model", "eq12"),
        default="model",
        help="friction-mode controller: model-based (default) or eq. (12)",
    )
    run.add_argument(
        "--goal",
        help="the referee's goal by name, instead of the one the task declares "
        "(packaged: tube-routine, wrapped, placed, held-at-wrap; or the task's sidecar goals)",
    )
    tasks_dir = {
        "action": "append",
        "metavar": "DIR",
        "help": "a folder of BT XML task files, searched after the package's (repeatable)",
    }
    run.add_argument("--tasks-dir", **tasks_dir)  # type: ignore[arg-type]
    leaves = {
        "action": "append",
        "metavar": "MODULE",
        "help": "a Python module or .py file whose LEAVES (your own leaves) the BT XML may "
        "name (repeatable)",
    }
    run.add_argument("--leaves", **leaves)  # type: ignore[arg-type]
    run.add_argument("--ros-config", help="ROS 2 names/QoS YAML (ros2 backend)")
    run.add_argument("--max-time", type=number("s", above=0.0), default=600.0, help="time limit, s")
    run.add_argument("--quiet", action="store_true", help="no live progress")
    run.add_argument("--no-mcap", action="store_true", help="do not write run.mcap")
    run.add_argument(
        "--mcap-images",
        choices=("jpeg", "raw"),
        default="jpeg",
        help="fingertip frames in run.mcap: JPEG CompressedImage (default) or raw Image",
    )
    run.add_argument(
        "--video", action="store_true", help="write top_view.mp4 (and its frames to run.mcap)"
    )
    run.set_defaults(func=_cmd_run)

    insp = sub.add_parser(
        "inspect", help="print a run's summary and re-draw its plots from its run.mcap"
    )
    insp.add_argument("run", help="a run folder or its run.mcap")
    insp.add_argument("--out", help="where to write the re-drawn plots (default: the run folder)")
    insp.set_defaults(func=_cmd_inspect)

    camp = sub.add_parser("campaign", help="run N seeded draws of a world band in parallel")
    camp.add_argument("task", nargs="?", help="a named task (see `cavs-tasks tree list`)")
    camp.add_argument("--tree", help="a BT XML file to run instead of a named task")
    camp.add_argument("--runs", type=integer(1), required=True, help="how many draws (seeds)")
    camp.add_argument("--first-seed", type=integer(0), default=0, help="the first seed (default 0)")
    camp.add_argument("--band", default="default", help="a world band YAML file (default: shipped)")
    camp.add_argument("--workers", type=integer(1), help="worker processes (default: every core)")
    camp.add_argument("--scheduler", help="a Dask scheduler address instead of local workers")
    camp.add_argument("--controller", choices=("model", "eq12"), default="model")
    camp.add_argument("--scene", help="a scene YAML file (default: the packaged Fig. 10 plate)")
    camp.add_argument(
        "--max-time", type=number("s", above=0.0), default=600.0, help="time limit of a run, s"
    )
    camp.add_argument("--leaves", **leaves)  # type: ignore[arg-type]
    camp.add_argument(
        "--manual",
        action="store_true",
        help="operator mode: the simulated person moves the arm, each step confirmed at once "
        "(as run --manual --operator auto)",
    )
    camp.add_argument("--out", help="campaign folder (default runs/<time>-campaign-<task>)")
    camp.add_argument("--json", action="store_true", help="print the summary JSON, no progress")
    camp.add_argument("--quiet", action="store_true", help="no progress bar")
    camp.set_defaults(func=_cmd_campaign)

    band = sub.add_parser("band", help="a world band's quantities and infeasible share")
    band.add_argument("--band", default="default", help="a world band YAML file (default: shipped)")
    band.add_argument(
        "--draws", type=integer(1), default=2000, help="draws to judge (default 2000)"
    )
    band.add_argument("--json", action="store_true", help="print one JSON report")
    band.set_defaults(func=_cmd_band)

    tree = sub.add_parser("tree", help="show or list task trees; write Groot2's node palette")
    tree.add_argument("action", choices=("show", "list", "models"))
    tree.add_argument("name", nargs="?", help="task name (for show)")
    tree.add_argument("--out", help="models: write the palette to this file (default: stdout)")
    tree.add_argument(
        "--builtin", action="store_true", help="models: also list BT.CPP's standard nodes"
    )
    tree.add_argument("--tasks-dir", **tasks_dir)  # type: ignore[arg-type]
    tree.add_argument("--leaves", **leaves)  # type: ignore[arg-type]
    tree.set_defaults(func=_cmd_tree)

    plot = sub.add_parser("model-plot", help="write Fig. 7 (r_img against d) as a PNG")
    from cavs_tasks.plots import model_plot

    model_plot.add_arguments(plot)
    plot.set_defaults(func=_cmd_model_plot)

    node = sub.add_parser("sim-node", help="the simulator as ROS 2 nodes (ros2 extra)")
    try:
        from cavs_tasks.nodes.commands import add_sim_node_arguments

        add_sim_node_arguments(node)
    except ImportError:
        node.description = "needs the ros2 extra: pip install 'cavs_tasks[ros2]'"
    node.set_defaults(func=_cmd_sim_node)

    camera = sub.add_parser(
        "camera-node", help="the fingertip cameras as a ROS 2 node (ros2 extra)"
    )
    from cavs_tasks.nodes.commands import add_camera_node_arguments

    add_camera_node_arguments(camera)
    camera.set_defaults(func=_cmd_camera_node)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``cavs-tasks``; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "leaves", None):
            from cavs_tasks.trees.user_leaves import register_leaves_from

            for module in args.leaves:
                register_leaves_from(module)
        code: int = args.func(args)
    except CavsError as exc:
        print(f"cavs-tasks: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return code


if __name__ == "__main__":
    sys.exit(main())
