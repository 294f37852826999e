"""The streaming calls' objects: :class:`PlanStream` (a Plan call's steps) and :class:`TrackSession`."""

from __future__ import annotations

import queue
import threading
from typing import Any, Iterable, List, Optional, Sequence, Tuple

import grpc

from ._requests import StateInput, _set_pose, _state
from .errors import Error, Internal, from_rpc_error
from .results import Step, Summary
from .v1 import planner_pb2 as pb

__all__ = ["PlanStream", "TrackSession"]

_REPLICA_KEY = "x-slithers-replica"


def _replica(call: Any) -> str:
    try:
        for k, v in call.initial_metadata() or ():
            if k == _REPLICA_KEY:
                return v
    except Exception:  # noqa: BLE001 - a call that failed before its metadata
        pass
    return ""


class PlanStream:
    """The steps of one Plan call as they arrive: iterate it for :class:`Step` objects.

    Breaking out of a ``for`` loop over ``client.plan_stream(...)`` cancels the call (the stream
    object is released); so do :meth:`close` / :meth:`cancel` and leaving a ``with`` block.
    After the last step, :attr:`summary` holds the plan's :class:`Summary`.

    Attributes:
        summary: the Table I metrics, ``None`` until the stream has ended.
        variable_names: the model's variables (the columns of each ``step.u``).
    """

    def __init__(self, call: Any, variable_names: Sequence[str]) -> None:
        self._call = call
        self._pending: List[Step] = []
        self._done = False
        self.summary: Optional[Summary] = None
        self.variable_names: List[str] = list(variable_names)

    @property
    def replica(self) -> str:
        """The replica that answers (``x-slithers-replica``); waits for the call's metadata."""
        return _replica(self._call)

    def __iter__(self) -> "PlanStream":
        return self

    def __next__(self) -> Step:
        while not self._pending:
            if self._done:
                raise StopIteration
            try:
                msg = next(self._call)
            except StopIteration:
                self._done = True
                if self.summary is None:
                    raise Internal("Plan: the stream ended without a summary") from None
                raise
            except grpc.RpcError as e:
                self._done = True
                raise from_rpc_error(e) from None
            kind = msg.WhichOneof("payload")
            if kind == "step":
                self._pending.append(Step.from_proto(msg.step))
            elif kind == "batch":
                self._pending.extend(Step.from_proto(s) for s in msg.batch.steps)
            elif kind == "summary":
                self.summary = Summary.from_proto(msg.summary)
        return self._pending.pop(0)

    def cancel(self) -> None:
        """Cancels the call (the server stops planning); iteration then ends."""
        if not self._done:
            self._done = True
            self._pending.clear()
            self._call.cancel()

    close = cancel

    def __enter__(self) -> "PlanStream":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.cancel()

    def __del__(self) -> None:
        try:
            self.cancel()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass


_END = object()


class TrackSession:
    """A closed-loop Track session: :meth:`step` sends one goal and returns its :class:`Step`.

    Close it with :meth:`close` (or use it as a context manager): the client half-closes the stream
    and the server ends the session.
    """

    def __init__(self, stub: Any, start: "pb.TrackStart", variable_names: Sequence[str],
                 metadata: Sequence[Tuple[str, str]], timeout: Optional[float]) -> None:
        self.variable_names: List[str] = list(variable_names)
        self._requests: "queue.Queue[Any]" = queue.Queue()
        self._requests.put(pb.TrackRequest(start=start))
        self._call = stub.Track(iter(self._requests.get, _END), metadata=metadata, timeout=timeout)
        self._closed = False
        self._lock = threading.Lock()

    @property
    def replica(self) -> str:
        """The replica serving the session (``x-slithers-replica``)."""
        return _replica(self._call)

    def step(self, t: float, pose: Sequence[float], measured: Optional[StateInput] = None,
             dt: Optional[float] = None, preview: Optional[Iterable[Tuple[float, Sequence[float]]]] = None) -> Step:
        """Plans one step towards ``pose`` and returns it.

        Args:
            t: goal time (s), strictly increasing within the session.
            pose: world_T_goal ``[x, y, z, qw, qx, qy, qz]``.
            measured: the robot's measured state (closed loop); the step starts from it instead of
                the previous step's planned state. Values outside the bounds are accepted (noise)
                and reported in the step's ``start_outside_bounds``.
            dt: duration of this step (s); default ``t`` minus the previous goal's ``t`` (first
                goal: the session's ``dt`` option).
            preview: the goals known after this one, ``(t, pose)`` pairs in time order (times
                after ``t``, increasing; at most 100): the horizon of a lookahead session (its
                ``lookahead - 1`` first are used). They are not answered: send each again as a goal.

        Raises:
            slithers.Error: the session failed (e.g. InvalidArgument naming the bad goal field); the
                session is over after an error.
        """
        goal = pb.TrackGoal(t=float(t))
        _set_pose(goal.goal, pose, "goal")
        if dt is not None:
            goal.dt = float(dt)
        if measured is not None:
            goal.measured.CopyFrom(_state(measured, "measured"))
        for i, (pt, ppose) in enumerate(preview if preview is not None else ()):
            p = goal.preview.add(t=float(pt))
            _set_pose(p.pose, ppose, f"preview[{i}].pose")
        with self._lock:
            if self._closed:
                raise Error("Track: the session is closed")
            self._requests.put(pb.TrackRequest(goal=goal))
            try:
                resp = next(self._call)
            except StopIteration:
                self._closed = True
                raise Internal("Track: the server ended the session without answering the goal") from None
            except grpc.RpcError as e:
                self._closed = True
                self._requests.put(_END)
                raise from_rpc_error(e) from None
        return Step.from_proto(resp.step)

    def close(self) -> None:
        """Ends the session (half-closes the stream and waits for the server's status)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._requests.put(_END)
            try:
                for _ in self._call:
                    pass
            except grpc.RpcError as e:
                if e.code() != grpc.StatusCode.CANCELLED:
                    raise from_rpc_error(e) from None

    def cancel(self) -> None:
        """Cancels the session at once."""
        with self._lock:
            self._closed = True
            self._requests.put(_END)
            self._call.cancel()

    def __enter__(self) -> "TrackSession":
        return self

    def __exit__(self, exc_type: Any, *exc: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.cancel()

    def __del__(self) -> None:
        try:
            if not self._closed:
                self.cancel()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass
