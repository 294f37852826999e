"""Results of Plan and Track: steps, the Table I summary, and the trajectory CSV.

Poses are 7-vectors ``[x, y, z, qw, qx, qy, qz]`` (metres; Hamilton quaternion, w first), in the
world frame: ``base_pose`` is world_T_base after the step, ``ee_pose`` world_T_ee (the reached
end-effector pose), ``goal_pose`` world_T_goal. ``u`` holds the variables ``[u_base; q]`` in the
model's order (``variable_names``): base velocities (rad/s, m/s) then joint positions (rad, m).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _eigen
from .v1 import planner_pb2 as pb

__all__ = ["Step", "ActiveBound", "StateExcess", "VariableStats", "MetricsWindow", "Summary", "PlanResult",
           "trajectory_columns", "trajectory_csv", "STATUS_NAMES", "LIMIT_KIND_NAMES"]

#: Step status names, as in the trajectory CSV and core's ``to_string(StepStatus)``.
STATUS_NAMES = {
    pb.STEP_STATUS_CONVERGED: "converged",
    pb.STEP_STATUS_BEST_EFFORT: "best_effort",
    pb.STEP_STATUS_MAX_ITERATIONS: "max_iterations",
    pb.STEP_STATUS_FAILED: "failed",
}


#: Limit kinds (``slithers.v1.LimitKind``), as core's ``to_string(LimitKind)`` names them.
LIMIT_KIND_NAMES = {
    pb.LIMIT_KIND_POSITION: "position",
    pb.LIMIT_KIND_VELOCITY: "velocity",
    pb.LIMIT_KIND_ACCELERATION: "acceleration",
}


def _pose(p: "pb.Pose") -> np.ndarray:
    return np.array([p.position.x, p.position.y, p.position.z,
                     p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z], dtype=float)


@dataclass(frozen=True)
class ActiveBound:
    """A variable at a side of a step's box (``slithers.v1.ActiveBound``): ``variable`` is its index
    in the model's variables, ``kind`` ``"position"``, ``"velocity"`` or ``"acceleration"`` (the
    limit that made the box side), ``upper`` which side."""

    variable: int
    kind: str
    upper: bool


@dataclass(frozen=True)
class StateExcess:
    """A variable of a step's start (or measured) state outside its bounds
    (``slithers.v1.StateExcess``): ``kind`` ``"position"`` (joints) or ``"velocity"`` (base
    variables); ``amount`` > 0 above the upper bound, < 0 below the lower (variable units)."""

    variable: int
    kind: str
    amount: float


@dataclass(frozen=True, eq=False)
class Step:
    """The solution of one step: the desired state after it (``slithers.v1.StepResult``).

    Attributes:
        step: 0-based index in the path (Track: in the session).
        t: path time of the goal (s).
        u: solved variables ``[u_base; q]``, shape (variables,).
        base_pose, ee_pose, goal_pose: ``[x, y, z, qw, qx, qy, qz]`` as sent by the server.
        position_error: ``||t_goal - t_ee||`` (m).
        rotation_error: ``||Log(R_goal^T R_ee)||`` (rad).
        iterations: solver iterations of the step.
        status: ``"converged"``, ``"best_effort"``, ``"max_iterations"`` or ``"failed"``.
        solve_time_us: server wall time of the step's solve (microseconds).
        active_bounds: the variables at a side of the step's box (:class:`ActiveBound`), in variable
            order: why a step did not converge (speed limits show velocity/acceleration bounds).
        start_outside_bounds: the start/measured state's variables outside their bounds
            (:class:`StateExcess`); empty when inside.
        horizon: goals optimised together for this step (the ``lookahead`` option, fewer where
            fewer goals were known ahead); 1 for a greedy step.
        singular_value_ratio: for a step that did not converge, the smallest over the largest
            singular value of the pose error's Jacobian in the step's variables (near 0: a
            singular configuration, the reason of a step short of its goal with no active bound);
            None for a converged step.
        message: the received ``slithers.v1.StepResult`` itself (every field, including any added
            to the proto after this package was written).
    """

    step: int
    t: float
    u: np.ndarray
    base_pose: np.ndarray
    ee_pose: np.ndarray
    goal_pose: np.ndarray
    position_error: float
    rotation_error: float
    iterations: int
    status: str
    solve_time_us: float
    active_bounds: Tuple[ActiveBound, ...]
    start_outside_bounds: Tuple[StateExcess, ...]
    horizon: int
    singular_value_ratio: Optional[float]
    message: "pb.StepResult" = field(repr=False, compare=False)

    @classmethod
    def from_proto(cls, s: "pb.StepResult") -> "Step":
        return cls(step=s.step, t=s.t, u=np.array(s.u, dtype=float), base_pose=_pose(s.base_pose),
                   ee_pose=_pose(s.ee_pose), goal_pose=_pose(s.goal_pose), position_error=s.position_error,
                   rotation_error=s.rotation_error, iterations=s.iterations,
                   status=STATUS_NAMES.get(s.status, "unknown"), solve_time_us=s.solve_time_us,
                   active_bounds=tuple(ActiveBound(b.variable, LIMIT_KIND_NAMES.get(b.kind, "unknown"), b.upper)
                                       for b in s.active_bounds),
                   start_outside_bounds=tuple(StateExcess(x.variable, LIMIT_KIND_NAMES.get(x.kind, "unknown"),
                                                          x.amount) for x in s.start_outside_bounds),
                   horizon=max(1, s.horizon),
                   singular_value_ratio=s.singular_value_ratio if s.HasField("singular_value_ratio") else None,
                   message=s)


@dataclass(frozen=True)
class VariableStats:
    """Motion statistics of one variable over a window (backward differences).

    ``max_velocity``: max |u| for base variables (m/s, rad/s), max |dq/dt| for joints;
    ``max_acceleration`` (…/s²) and ``max_jerk`` (…/s³)."""

    name: str
    max_velocity: float
    max_acceleration: float
    max_jerk: float


@dataclass(frozen=True)
class MetricsWindow:
    """Error and motion statistics over a window of steps (m, rad)."""

    steps: int
    position_rmse: float
    rotation_rmse: float
    max_position_error: float
    max_rotation_error: float
    variables: Tuple[VariableStats, ...]

    @classmethod
    def from_proto(cls, w: "pb.MetricsWindow") -> "MetricsWindow":
        return cls(w.steps, w.position_rmse, w.rotation_rmse, w.max_position_error, w.max_rotation_error,
                   tuple(VariableStats(v.name, v.max_velocity, v.max_acceleration, v.max_jerk) for v in w.variables))


def _opt(msg, name: str) -> Optional[float]:
    return getattr(msg, name) if msg.HasField(name) else None


@dataclass(frozen=True)
class Summary:
    """Every metric of the paper's Table I plus solver statistics (``slithers.v1.Summary``).

    The ``max_*`` aggregates are ``None`` where the model has no such variable (e.g. translation
    for a differential drive). Units: m/s, m/s², m/s³ for forward/translation, rad/s… for angular
    and joints; solve times in microseconds, ``wall_time_s`` in seconds. ``min_horizon`` and
    ``max_horizon``: the fewest and most goals a step optimised together (``Step.horizon``).
    """

    steps_solved: int
    whole: MetricsWindow
    steady: MetricsWindow
    steady_start: float
    mean_solve_us: float
    median_solve_us: float
    p99_solve_us: float
    mean_iterations: float
    converged_steps: int
    bound_violations: int
    steady_unconverged_steps: int
    min_horizon: int
    max_horizon: int
    max_forward_velocity: Optional[float]
    max_forward_acceleration: Optional[float]
    max_forward_jerk: Optional[float]
    max_translation_velocity: Optional[float]
    max_translation_acceleration: Optional[float]
    max_translation_jerk: Optional[float]
    max_angular_velocity: Optional[float]
    max_angular_acceleration: Optional[float]
    max_angular_jerk: Optional[float]
    max_joint_velocity: Optional[float]
    max_joint_acceleration: Optional[float]
    max_joint_jerk: Optional[float]
    steady_max_joint_jerk: Optional[float]
    steady_max_base_jerk: Optional[float]
    wall_time_s: float
    replica_id: str
    message: "pb.Summary" = field(repr=False, compare=False)

    @classmethod
    def from_proto(cls, s: "pb.Summary") -> "Summary":
        optional = ("max_forward_velocity", "max_forward_acceleration", "max_forward_jerk",
                    "max_translation_velocity", "max_translation_acceleration", "max_translation_jerk",
                    "max_angular_velocity", "max_angular_acceleration", "max_angular_jerk", "max_joint_velocity",
                    "max_joint_acceleration", "max_joint_jerk", "steady_max_joint_jerk", "steady_max_base_jerk")
        return cls(steps_solved=s.steps_solved, whole=MetricsWindow.from_proto(s.whole),
                   steady=MetricsWindow.from_proto(s.steady), steady_start=s.steady_start,
                   mean_solve_us=s.mean_solve_us, median_solve_us=s.median_solve_us, p99_solve_us=s.p99_solve_us,
                   mean_iterations=s.mean_iterations, converged_steps=s.converged_steps,
                   bound_violations=s.bound_violations, steady_unconverged_steps=s.steady_unconverged_steps,
                   min_horizon=s.min_horizon, max_horizon=s.max_horizon, wall_time_s=s.wall_time_s, replica_id=s.replica_id,
                   message=s, **{name: _opt(s, name) for name in optional})


# ----- the trajectory CSV (core/include/slithers/core/io/trajectory_csv.hpp) -----

_POSE_SUFFIXES = ("x", "y", "z", "qw", "qx", "qy", "qz")


def _number(x: float) -> str:
    """``std::to_chars(..., chars_format::general, 17)``, which is printf's ``%.17g``."""
    return "%.17g" % x


def _pose_fields(p: Sequence[float]) -> List[str]:
    """The 7 fields of a pose as the C++ writer prints them (quaternion via core's canonical form)."""
    q = _eigen.csv_quaternion(p[3:7])
    return [_number(float(p[0])), _number(float(p[1])), _number(float(p[2]))] + [_number(c) for c in q]


def _variable_name(names: Sequence[str], i: int) -> str:
    return names[i] if 0 <= i < len(names) else f"u{i}"


def _active_bounds_cell(s: "pb.StepResult", names: Sequence[str]) -> str:
    """core ``format_active_bounds``: ``<variable>:<kind>:<lower|upper>`` joined by ';'."""
    return ";".join(f"{_variable_name(names, b.variable)}:{LIMIT_KIND_NAMES.get(b.kind, 'unknown')}:"
                    f"{'upper' if b.upper else 'lower'}" for b in s.active_bounds)


def _start_outside_cell(s: "pb.StepResult", names: Sequence[str]) -> str:
    """core ``format_state_excess``: ``<variable>:<kind>:<amount>`` joined by ';'."""
    return ";".join(f"{_variable_name(names, x.variable)}:{LIMIT_KIND_NAMES.get(x.kind, 'unknown')}:"
                    f"{_number(x.amount)}" for x in s.start_outside_bounds)


# The columns, in order, after the leading `step,t,base_*,<variables>,ee_*,goal_*` block: each a
# header name and the function that formats that field of a StepResult message (given the model's
# variable names). A column the C++ writer (core/src/trajectory_csv.cpp) appends goes at the end.
_TRAILING: List[Tuple[str, Callable[["pb.StepResult", Sequence[str]], str]]] = [
    ("pos_err_m", lambda s, names: _number(s.position_error)),
    ("rot_err_rad", lambda s, names: _number(s.rotation_error)),
    ("solve_time_us", lambda s, names: _number(s.solve_time_us)),
    ("iterations", lambda s, names: str(s.iterations)),
    ("status", lambda s, names: STATUS_NAMES.get(s.status, "unknown")),
    ("active_bounds", _active_bounds_cell),
    ("start_outside", _start_outside_cell),
    ("singular_value_ratio",
     lambda s, names: _number(s.singular_value_ratio) if s.HasField("singular_value_ratio") else ""),
]


def trajectory_columns(variable_names: Sequence[str]) -> List[str]:
    """Header of the trajectory CSV for a model with these variables (core ``trajectory_columns``)."""
    cols = ["step", "t"] + [f"base_{s}" for s in _POSE_SUFFIXES] + list(variable_names)
    cols += [f"ee_{s}" for s in _POSE_SUFFIXES] + [f"goal_{s}" for s in _POSE_SUFFIXES]
    return cols + [name for name, _ in _TRAILING]


def _row(s: "pb.StepResult", names: Sequence[str]) -> str:
    fields = [str(s.step), _number(s.t)]
    fields += _pose_fields(_pose(s.base_pose))
    fields += [_number(u) for u in s.u]
    fields += _pose_fields(_pose(s.ee_pose))
    fields += _pose_fields(_pose(s.goal_pose))
    fields += [fmt(s, names) for _, fmt in _TRAILING]
    return ",".join(fields) + "\n"


def trajectory_csv(variable_names: Sequence[str], steps: Iterable[Union[Step, "pb.StepResult"]]) -> str:
    """The trajectory CSV text of these steps, byte for byte what ``slithers plan --csv`` writes."""
    out = [",".join(trajectory_columns(variable_names)) + "\n"]
    for s in steps:
        out.append(_row(s.message if isinstance(s, Step) else s, variable_names))
    return "".join(out)


# ----- plan results -----

class PlanResult:
    """A whole plan: per-step arrays (one row per solved step, in order) and the summary.

    Attributes:
        variable_names: the model's variables, the columns of ``u``.
        steps: the :class:`Step` objects.
        t: (N,) path times (s).
        u: (N, variables) solved variables.
        base_poses, ee_poses, goal_poses: (N, 7) poses ``[x, y, z, qw, qx, qy, qz]``.
        position_error: (N,) m. rotation_error: (N,) rad.
        iterations: (N,) int. solve_time_us: (N,) microseconds.
        status: (N,) str array (``"converged"``, ``"best_effort"``, ``"max_iterations"``, ``"failed"``).
        horizon: (N,) int, the goals each step optimised together (``lookahead``; 1 = greedy).
        summary: the Table I metrics (:class:`Summary`).
        replica: the replica that planned (``x-slithers-replica``).
    """

    def __init__(self, variable_names: Sequence[str], steps: Sequence[Step], summary: Summary, replica: str = ""):
        self.variable_names: List[str] = list(variable_names)
        self.steps: List[Step] = list(steps)
        self.summary = summary
        self.replica = replica
        n = len(self.steps)
        nv = len(self.variable_names)
        self.t = np.array([s.t for s in self.steps], dtype=float)
        self.u = np.array([s.u for s in self.steps], dtype=float).reshape(n, nv)
        self.base_poses = np.array([s.base_pose for s in self.steps], dtype=float).reshape(n, 7)
        self.ee_poses = np.array([s.ee_pose for s in self.steps], dtype=float).reshape(n, 7)
        self.goal_poses = np.array([s.goal_pose for s in self.steps], dtype=float).reshape(n, 7)
        self.position_error = np.array([s.position_error for s in self.steps], dtype=float)
        self.rotation_error = np.array([s.rotation_error for s in self.steps], dtype=float)
        self.iterations = np.array([s.iterations for s in self.steps], dtype=int)
        self.solve_time_us = np.array([s.solve_time_us for s in self.steps], dtype=float)
        self.status = np.array([s.status for s in self.steps], dtype=str)
        self.horizon = np.array([s.horizon for s in self.steps], dtype=int)

    def __len__(self) -> int:
        return len(self.steps)

    def __repr__(self) -> str:
        return (f"PlanResult({len(self.steps)} steps, {len(self.variable_names)} variables, "
                f"position_rmse={self.summary.whole.position_rmse:.3g} m, replica={self.replica!r})")

    def csv(self) -> str:
        """The trajectory CSV as text (see :meth:`to_csv`)."""
        return trajectory_csv(self.variable_names, self.steps)

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the trajectory CSV, exactly as ``slithers plan --csv`` does: header
        ``step,t,base_x..base_qz,<one column per variable>,ee_x..ee_qz,goal_x..goal_qz,pos_err_m,
        rot_err_rad,solve_time_us,iterations,status,active_bounds,start_outside,singular_value_ratio``, numbers with
        17 significant digits,
        quaternions with w >= 0."""
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(self.csv())
