"""BehaviorTree.CPP's standard control nodes, each after BT.CPP 4.10's ``src/controls``."""

from __future__ import annotations

from collections.abc import Sequence as Sequence_
from typing import ClassVar

from py_trees import composites
from py_trees.behaviour import Behaviour
from py_trees.common import ParallelPolicy, Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import count_check, inputs, ports
from cavs_tasks.trees.standard.node import (
    FAILURE,
    INT_MAX,
    INT_MIN,
    RUNNING,
    SKIPPED,
    SUCCESS,
    BtNode,
    BtStatus,
    Ticking,
    halt_child,
    halt_children,
)

__all__ = [
    "CONTROLS",
    "Fallback",
    "IfThenElse",
    "Parallel",
    "ReactiveFallback",
    "ReactiveSequence",
    "Sequence",
    "SequenceWithMemory",
    "Thresholds",
    "WhileDoElse",
    "threshold",
]


class _SequenceBase(BtNode, composites.Sequence, register=False):
    """Sequence-like controls; subclass of py_trees' Sequence so tools draw them as one."""

    MODEL_KIND = "Control"
    PORTS = inputs()
    OUTPUT_PORTS = ports()
    MEMORY: ClassVar[bool] = True

    def __init__(
        self,
        name: str = "",
        children: Sequence_[Behaviour] | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(
            name=name or type(self).__name__,
            memory=self.MEMORY,
            children=children,
            behaviour_class_name=behaviour_class_name,
        )
        self.bt_init(values)
        self._index = 0
        self._skipped_count = 0


class Sequence(_SequenceBase, register=False):
    """Tick the children in order; FAILURE at the first failure, SUCCESS when all succeed.

    BT.CPP ``SequenceNode``: a RUNNING child is ticked again on the next tick
    and the children before it are not; on a FAILURE the sequence starts from
    its first child again (``current_child_idx_`` reset).
    """

    def step(self) -> Ticking:
        """BT.CPP ``SequenceNode::tick``."""
        if self.status is not Status.RUNNING:
            self._skipped_count = 0
        n = len(self.children)
        while self._index < n:
            child = yield from self.tick_child(self.children[self._index])
            if child is RUNNING:
                return RUNNING
            if child is FAILURE:
                halt_children(self.children)
                self._index = 0
                return FAILURE
            self._index += 1
            if child is SKIPPED:
                self._skipped_count += 1
        all_skipped = self._skipped_count == n
        self._index = self._skipped_count = 0
        halt_children(self.children)
        return SKIPPED if all_skipped else SUCCESS

    def halt(self) -> None:
        """Start from the first child next time."""
        self._index = self._skipped_count = 0


class SequenceWithMemory(_SequenceBase, register=False):
    """A Sequence that, after a FAILURE, resumes at the failed child (not the first).

    BT.CPP ``SequenceWithMemory``: the index is kept on FAILURE and on a halt;
    after a child that finished on the tick it started, it returns RUNNING
    and goes on at the next tick (BT.CPP's wake-up).
    """

    def step(self) -> Ticking:
        """BT.CPP ``SequenceWithMemory::tick``."""
        if self.status is not Status.RUNNING:
            self._skipped_count = 0
        n = len(self.children)
        while self._index < n:
            current = self.children[self._index]
            was_idle = current.status is not Status.RUNNING
            child = yield from self.tick_child(current)
            if child is RUNNING:
                return RUNNING
            if child is FAILURE:
                halt_children(self.children, self._index)
                return FAILURE
            self._index += 1
            if child is SKIPPED:
                self._skipped_count += 1
            elif was_idle and self._index < n:
                return RUNNING
        all_skipped = self._skipped_count == n
        self._index = self._skipped_count = 0
        halt_children(self.children)
        return SKIPPED if all_skipped else SUCCESS


class ReactiveSequence(_SequenceBase, register=False):
    """Tick every child from the first, every tick; a RUNNING child halts all the others.

    BT.CPP ``ReactiveSequence``: the children before the running one are
    re-checked on each tick (conditions guarding an action); FAILURE at the
    first failure.
    """

    MEMORY = False

    def step(self) -> Ticking:
        """BT.CPP ``ReactiveSequence::tick``."""
        all_skipped = True
        for index, current in enumerate(self.children):
            child = yield from self.tick_child(current)
            all_skipped = all_skipped and child is SKIPPED
            if child is RUNNING:
                for i, other in enumerate(self.children):
                    if i != index:
                        halt_child(other)
                return RUNNING
            if child is FAILURE:
                halt_children(self.children)
                return FAILURE
        halt_children(self.children)
        return SKIPPED if all_skipped else SUCCESS


class _FallbackBase(BtNode, composites.Selector, register=False):
    """Fallback-like controls; subclass of py_trees' Selector so tools draw them as one."""

    MODEL_KIND = "Control"
    PORTS = inputs()
    OUTPUT_PORTS = ports()
    MEMORY: ClassVar[bool] = True

    def __init__(
        self,
        name: str = "",
        children: Sequence_[Behaviour] | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(
            name=name or type(self).__name__,
            memory=self.MEMORY,
            children=children,
            behaviour_class_name=behaviour_class_name,
        )
        self.bt_init(values)
        self._index = 0
        self._skipped_count = 0


class Fallback(_FallbackBase, register=False):
    """Tick the children in order; SUCCESS at the first success, FAILURE when all fail.

    BT.CPP ``FallbackNode``: a RUNNING child is ticked again on the next tick
    and the children before it are not.
    """

    def step(self) -> Ticking:
        """BT.CPP ``FallbackNode::tick``."""
        if self.status is not Status.RUNNING:
            self._skipped_count = 0
        n = len(self.children)
        while self._index < n:
            child = yield from self.tick_child(self.children[self._index])
            if child is RUNNING:
                return RUNNING
            if child is SUCCESS:
                halt_children(self.children)
                self._index = 0
                return SUCCESS
            self._index += 1
            if child is SKIPPED:
                self._skipped_count += 1
        all_skipped = self._skipped_count == n
        self._index = self._skipped_count = 0
        halt_children(self.children)
        return SKIPPED if all_skipped else FAILURE

    def halt(self) -> None:
        """Start from the first child next time."""
        self._index = self._skipped_count = 0


class ReactiveFallback(_FallbackBase, register=False):
    """Tick every child from the first, every tick; a RUNNING child halts all the others.

    BT.CPP ``ReactiveFallback``: SUCCESS at the first success, FAILURE when
    every child fails.
    """

    MEMORY = False

    def step(self) -> Ticking:
        """BT.CPP ``ReactiveFallback::tick``."""
        all_skipped = True
        for index, current in enumerate(self.children):
            child = yield from self.tick_child(current)
            all_skipped = all_skipped and child is SKIPPED
            if child is RUNNING:
                for i, other in enumerate(self.children):
                    if i != index:
                        halt_child(other)
                return RUNNING
            if child is SUCCESS:
                halt_children(self.children)
                return SUCCESS
        halt_children(self.children)
        return SKIPPED if all_skipped else FAILURE


def threshold(value: int, n_children: int) -> int:
    """A Parallel threshold as a number of children: a negative one counts from the end.

    BT.CPP ``ParallelNode::successThreshold``: -1 is all the children, -2 all
    but one, and so on.
    """
    return max(n_children + value + 1, 0) if value < 0 else value


class Thresholds(ParallelPolicy.Base):
    """What py_trees' drawings show for a BT.CPP Parallel: its policy is its thresholds.

    Not read when ticking (:meth:`Parallel.step` applies ``success_count`` and
    ``failure_count``); synchronised, as a finished child is not ticked again.
    """

    def __init__(self) -> None:
        super().__init__(synchronise=True)


class Parallel(BtNode, composites.Parallel, register=False):
    """Tick every unfinished child each tick; SUCCESS or FAILURE once enough have.

    BT.CPP ``ParallelNode``: SUCCESS when ``success_count`` children have
    succeeded; FAILURE when ``failure_count`` have failed or success can no
    longer be reached. Negative counts are counted from the number of
    children (-1: all). A finished child is not ticked again until the
    Parallel finishes; then the running ones are halted.

    Args:
        name: Node name.
        children: The children.
        behaviour_class_name: XML tag (set by the parser).
    """

    MODEL_KIND = "Control"
    PORTS = inputs(
        success_count=(
            PortInformation(
                int,
                required=False,
                default_value=-1,
                description="number of children that need to succeed to trigger a SUCCESS",
            ),
            count_check(INT_MIN, INT_MAX),
        ),
        failure_count=(
            PortInformation(
                int,
                required=False,
                default_value=1,
                description="number of children that need to fail to trigger a FAILURE",
            ),
            count_check(INT_MIN, INT_MAX),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        name: str = "",
        children: Sequence_[Behaviour] | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(
            name=name or "Parallel",
            policy=Thresholds(),
            children=children,
            behaviour_class_name=behaviour_class_name,
        )
        self.bt_init(values)
        self._done: set[int] = set()
        self._successes = 0
        self._failures = 0

    def step(self) -> Ticking:
        """BT.CPP ``ParallelNode::tick``."""
        n = len(self.children)
        success_at = threshold(self._values["success_count"], n)
        failure_at = threshold(self._values["failure_count"], n)
        if n < success_at or n < failure_at:
            self.feedback_message = (
                f"{n} children, fewer than the threshold (success {success_at}, "
                f"failure {failure_at})"
            )
            return FAILURE
        skipped = 0
        for i, current in enumerate(self.children):
            if i not in self._done:
                child = yield from self.tick_child(current)
                if child is SKIPPED:
                    skipped += 1
                elif child is not RUNNING:
                    self._done.add(i)
                    if child is SUCCESS:
                        self._successes += 1
                    else:
                        self._failures += 1
            if self._successes >= success_at or (
                self._values["success_count"] < 0 and self._successes + skipped >= success_at
            ):
                self.halt()
                halt_children(self.children)
                return SUCCESS
            if n - self._failures < success_at or self._failures == failure_at:
                self.halt()
                halt_children(self.children)
                return FAILURE
        return SKIPPED if skipped == n else RUNNING

    def halt(self) -> None:
        """Forget the finished children and the counts."""
        self._done.clear()
        self._successes = self._failures = 0


class _Branching(BtNode, composites.Composite, register=False):
    """A condition (the first child) choosing between a second and an optional third child."""

    MODEL_KIND = "Control"
    PORTS = inputs()
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        name: str = "",
        children: Sequence_[Behaviour] | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(
            name=name or type(self).__name__,
            children=children,
            behaviour_class_name=behaviour_class_name,
        )
        self.bt_init(values)
        self._branch = 0


class IfThenElse(_Branching, register=False):
    """If the first child succeeds tick the second, else the third (or FAILURE without one).

    BT.CPP ``IfThenElseNode``: the condition is ticked once, not again while
    the chosen branch is RUNNING.
    """

    def step(self) -> Ticking:
        """BT.CPP ``IfThenElseNode::tick``."""
        if self._branch == 0:
            condition = yield from self.tick_child(self.children[0])
            if condition is RUNNING:
                return RUNNING
            if condition is SUCCESS:
                self._branch = 1
            elif condition is FAILURE:
                if len(self.children) < 3:
                    return FAILURE
                self._branch = 2
        if self._branch > 0:
            status = yield from self.tick_child(self.children[self._branch])
            if status is RUNNING:
                return RUNNING
            halt_children(self.children)
            self._branch = 0
            return status
        # BT.CPP throws here (a SKIPPED condition): the tree is wrong, not the robot.
        self.feedback_message = "the condition was skipped"
        return FAILURE

    def halt(self) -> None:
        """Tick the condition again next time."""
        self._branch = 0


class WhileDoElse(_Branching, register=False):
    """Tick the condition every tick: while it succeeds tick the second child, else the third.

    BT.CPP ``WhileDoElseNode``: when the condition changes, the branch that
    was running is halted; without a third child a failing condition is FAILURE.
    """

    def step(self) -> Ticking:
        """BT.CPP ``WhileDoElseNode::tick``."""
        n = len(self.children)
        condition = yield from self.tick_child(self.children[0])
        if condition is RUNNING:
            return RUNNING
        status: BtStatus
        if condition is SUCCESS:
            if n == 3:
                halt_child(self.children[2])
            status = yield from self.tick_child(self.children[1])
        elif condition is FAILURE:
            if n == 3:
                halt_child(self.children[1])
                status = yield from self.tick_child(self.children[2])
            else:
                status = FAILURE
        else:
            # BT.CPP returns IDLE here (a SKIPPED condition), which its parents refuse.
            self.feedback_message = "the condition was skipped"
            status = FAILURE
        if status is RUNNING:
            return RUNNING
        halt_children(self.children)
        return status


CONTROLS: tuple[type[BtNode], ...] = (
    Sequence,
    SequenceWithMemory,
    ReactiveSequence,
    Fallback,
    ReactiveFallback,
    Parallel,
    IfThenElse,
    WhileDoElse,
)
"""BT.CPP's standard control nodes."""
