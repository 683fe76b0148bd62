"""The run's std_srvs/Trigger services: start, stop (safe stop) and continue (operator step).

- ``/cavs_tasks/start``: lets a run that waits for it begin (``services.wait_for_start``).
- ``/cavs_tasks/stop``: asks for a safe stop; the backend turns it into a fault of
  the friction loop at its next step, so the runner stops the arm and holds the
  fingers (it never opens them), within one camera period.
- ``/cavs_tasks/continue``: confirms the pending operator step (:class:`TriggerOperator`).

The callbacks only set flags under a lock; nothing here blocks the tree.
"""

from __future__ import annotations

import threading

from std_srvs.srv import Trigger

from cavs_tasks.drivers.ros2.config import ServiceNames
from cavs_tasks.drivers.ros2.node import RosSession

__all__ = ["RunServices", "TriggerOperator"]


class TriggerOperator:
    """Implements :class:`cavs_tasks.drivers.base.Operator` with a Trigger service.

    :meth:`request` records a prompt; a call of the continue service confirms it
    (success, with the prompt in the answer). A call with nothing pending is
    answered with success false and changes nothing.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._prompt: str | None = None
        self._confirmed = False

    def request(self, prompt: str) -> None:
        """Ask for confirmation of ``prompt``; clears any earlier confirmation."""
        with self._lock:
            self._prompt = prompt
            self._confirmed = False

    def confirmed(self) -> bool:
        """Whether the operator has confirmed the last request."""
        with self._lock:
            return self._confirmed

    @property
    def pending(self) -> str | None:
        """The prompt waiting for confirmation, if any."""
        with self._lock:
            return None if self._confirmed else self._prompt

    def confirm(self) -> tuple[bool, str]:
        """Confirm the pending request: (whether there was one, the answer's message)."""
        with self._lock:
            if self._prompt is None or self._confirmed:
                return False, "no operator step is waiting for confirmation"
            self._confirmed = True
            return True, f"confirmed: {self._prompt}"


class RunServices:
    """Offers the start, stop and continue services on ``session``'s node.

    Args:
        session: The backend's node.
        names: Service names.
        operator: Confirmed by the continue service.
        started: Whether the run may begin before ``start`` is called.
    """

    def __init__(
        self,
        session: RosSession,
        names: ServiceNames,
        operator: TriggerOperator,
        started: bool,
    ) -> None:
        self.operator = operator
        self.start_event = threading.Event()
        if started:
            self.start_event.set()
        self._lock = threading.Lock()
        self._stop_reason: str | None = None
        node = session.node
        node.create_service(Trigger, names.start, self._on_start)
        node.create_service(Trigger, names.stop, self._on_stop)
        node.create_service(Trigger, names.continue_, self._on_continue)
        self._stop_name = names.stop

    @property
    def stop_reason(self) -> str | None:
        """Why a stop was asked for (None if it was not)."""
        with self._lock:
            return self._stop_reason

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.start_event.is_set():
            response.success, response.message = False, "the run has already started"
        elif self.stop_reason is not None:
            response.success, response.message = False, "a stop was requested"
        else:
            self.start_event.set()
            response.success, response.message = True, "started"
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            first = self._stop_reason is None
            if first:
                self._stop_reason = f"safe stop requested on {self._stop_name}"
        response.success = True
        response.message = "stopping: arm stopped, fingers held" if first else "already stopping"
        return response

    def _on_continue(
        self, request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        response.success, response.message = self.operator.confirm()
        return response
