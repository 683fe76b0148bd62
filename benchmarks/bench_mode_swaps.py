"""Does the friction mode still decide? Swap one step's mode in a tree and campaign each swap.

For each step of a tree (each ``SetFrictionMode``, in document order), this
writes a copy of the tree with that mode swapped (LC <-> SC; an SC squeeze
``r_target`` is dropped with it, since LC takes none) and runs it through the
user's path, ``cavs-tasks campaign --tree``, on the same seeds of the default
band. It prints, per swap, how many of the feasible draws failed: a step
whose swap still succeeds does not depend on its mode.

    python -m benchmarks.bench_mode_swaps --task tube-routine-closed --runs 200 --out runs/swaps

It never fails on a figure; it reports them. The grasp is exempt from the
goal (README, "the grasp is exempt").
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

from cavs_tasks.trees import task_file

MODE = re.compile(r'<SetFrictionMode\b[^>]*?\bmode="(LC|SC)"[^>]*?/>')


def swapped(text: str, index: int) -> str:
    """``text`` with the ``index``-th SetFrictionMode's mode swapped (and any squeeze dropped)."""
    match = list(MODE.finditer(text))[index]
    element = match.group(0)
    other = "SC" if match.group(1) == "LC" else "LC"
    element = element.replace(f'mode="{match.group(1)}"', f'mode="{other}"')
    element = re.sub(r'\s+r_target="[^"]*"', "", element)
    return text[: match.start()] + element + text[match.end() :]


def main(argv: list[str] | None = None) -> int:
    """Write each swap, campaign it, print the failure share over the feasible draws."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="tube-routine-closed")
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("runs/mode-swaps"))
    args = parser.parse_args(argv)
    text = task_file(args.task).read_text(encoding="utf-8")
    steps = [m.group(0) for m in MODE.finditer(text)]
    args.out.mkdir(parents=True, exist_ok=True)
    report = []
    cli = str(Path(sys.executable).with_name("cavs-tasks"))
    starts = [m.start() for m in MODE.finditer(text)]
    for index, element in enumerate(steps):
        owners = re.findall(r'<BehaviorTree ID="([^"]+)"', text[: starts[index]])
        tree = args.out / f"swap{index}.xml"
        tree.write_text(swapped(text, index), encoding="utf-8")
        command = [cli, "campaign", "--tree", str(tree)]
        command += ["--runs", str(args.runs), "--out", str(args.out / f"swap{index}"), "--json"]
        if args.workers:
            command += ["--workers", str(args.workers)]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        summary = json.loads(done.stdout)
        feasible = summary["feasible"]
        failed = feasible["runs"] - feasible["successes"]
        share = failed / feasible["runs"] if feasible["runs"] else float("nan")
        mode = element.split('mode="')[1][:2]
        step = f"step {index + 1} ({owners[-1] if owners else '?'}, {mode} swapped)"
        print(
            f"{step}: {failed} of {feasible['runs']} feasible draws fail ({share * 100:.1f} %), "
            f"unsafe runs {summary['unsafe']['runs']}",
            flush=True,
        )
        report.append(
            {
                "step": step,
                "failed": failed,
                "feasible": feasible["runs"],
                "unsafe": summary["unsafe"]["runs"],
            }
        )
    (args.out / "mode_swaps.json").write_text(json.dumps(report, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
