"""Request building: the ``State`` type and the helpers that turn Python arguments into slithers.v1 messages."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Union

import numpy as np
from google.protobuf import json_format

from .errors import InvalidArgument, NotFound
from .v1 import planner_pb2 as pb

_BASE_KINDS = {"fixed": pb.BASE_KIND_FIXED, "differential_drive": pb.BASE_KIND_DIFFERENTIAL_DRIVE,
               "holonomic": pb.BASE_KIND_HOLONOMIC}
_BASE_KIND_NAMES = {v: k for k, v in _BASE_KINDS.items()}
_ERROR_MODELS = {"geodesic": pb.ERROR_MODEL_GEODESIC, "paper": pb.ERROR_MODEL_PAPER}
_ALGORITHMS = {"newton": pb.ALGORITHM_NEWTON, "slsqp": pb.ALGORITHM_NLOPT_SLSQP, "lbfgs": pb.ALGORITHM_NLOPT_LBFGS,
               "mma": pb.ALGORITHM_NLOPT_MMA, "ccsaq": pb.ALGORITHM_NLOPT_CCSAQ}
_IDENTITY = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class State:
    """The robot's state between steps (``slithers.v1.State``).

    Attributes:
        u: all variables ``[u_base; q]``, one per model variable (rad/s, m/s for the base; rad, m
            for joints).
        base_pose: world_T_base ``[x, y, z, qw, qx, qy, qz]``; default the world origin.
    """

    u: Sequence[float]
    base_pose: Sequence[float] = _IDENTITY


#: A start or measured state: a :class:`State`, a mapping ``{"u": ..., "base_pose": ...}``, or just
#: the variables ``u`` (base at the world origin).
StateInput = Union[State, Mapping[str, Any], Sequence[float], np.ndarray]


def _set_pose(msg: "pb.Pose", pose: Sequence[float], what: str) -> None:
    p = np.asarray(pose, dtype=float).reshape(-1)
    if p.shape != (7,):
        raise InvalidArgument(f"{what}: expected 7 values [x, y, z, qw, qx, qy, qz], got {p.size}")
    msg.position.x, msg.position.y, msg.position.z = float(p[0]), float(p[1]), float(p[2])
    o = msg.orientation
    o.w, o.x, o.y, o.z = float(p[3]), float(p[4]), float(p[5]), float(p[6])


def _state(value: StateInput, what: str) -> "pb.State":
    if isinstance(value, State):
        u, base = value.u, value.base_pose
    elif isinstance(value, Mapping):
        unknown = set(value) - {"u", "base_pose"}
        if unknown:
            raise InvalidArgument(f"{what}: unknown keys {sorted(unknown)}, expected 'u' and 'base_pose'")
        if "u" not in value:
            raise InvalidArgument(f"{what}: 'u' is required")
        u, base = value["u"], value.get("base_pose", _IDENTITY)
    else:
        u, base = value, _IDENTITY
    out = pb.State()
    _set_pose(out.base_pose, base, f"{what}.base_pose")
    out.u.extend(float(x) for x in np.asarray(u, dtype=float).reshape(-1))
    return out


def _enum(table: Mapping[str, int], value: Union[str, int], what: str) -> int:
    if isinstance(value, str):
        if value not in table:
            raise InvalidArgument(f"{what}: unknown '{value}', expected one of {', '.join(table)}")
        return table[value]
    return int(value)


def _per_variable(value: Any, n: int, what: str) -> List[float]:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size == 1:
        return [float(v[0])] * n
    if v.size != n:
        raise InvalidArgument(f"{what}: expected 1 value or {n} (one per variable), got {v.size}")
    return [float(x) for x in v]


def _options(n_variables: int, dt: Optional[float], lambda_e: Any, lambda_v: Any, lambda_p: Any, posture: Any,
             lambda_j: Optional[float], error_model: Optional[Union[str, int]], algorithm: Optional[Union[str, int]],
             tolerance: Optional[float], max_iterations: Optional[int],
             lookahead: Optional[int] = None, singularity_weight: Optional[float] = None,
             singularity_margin: Optional[float] = None) -> "pb.PlannerOptions":
    o = pb.PlannerOptions()
    if dt is not None:
        o.dt = float(dt)
    if lambda_e is not None:
        o.lambda_e.extend(_per_variable(lambda_e, 6, "lambda_e"))
    for name, value in (("lambda_v", lambda_v), ("lambda_p", lambda_p), ("posture", posture)):
        if value is not None:
            getattr(o, name).extend(_per_variable(value, n_variables, name))
    if lambda_j is not None:
        o.lambda_j = float(lambda_j)
    if error_model is not None:
        o.error_model = _enum(_ERROR_MODELS, error_model, "error_model")
    if algorithm is not None:
        o.algorithm = _enum(_ALGORITHMS, algorithm, "algorithm")
    if tolerance is not None:
        o.tolerance = float(tolerance)
    if max_iterations is not None:
        o.max_iterations = int(max_iterations)
    if lookahead is not None:
        if isinstance(lookahead, bool) or int(lookahead) != lookahead:
            raise InvalidArgument(f"lookahead: expected a whole number of steps, got {lookahead!r}")
        o.lookahead = int(lookahead)
    if singularity_weight is not None:
        o.singularity_weight = float(singularity_weight)
    if singularity_margin is not None:
        o.singularity_margin = float(singularity_margin)
    return o


def _explicit_path(t: Any, poses: Any) -> "pb.PathSpec":
    ta = np.asarray(t, dtype=float)
    pa = np.asarray(poses, dtype=float)
    if ta.ndim != 1:
        raise InvalidArgument(f"path: t must have shape (N,), got {ta.shape}")
    if pa.shape != (ta.shape[0], 7):
        raise InvalidArgument(f"path: poses must have shape ({ta.shape[0]}, 7) [x, y, z, qw, qx, qy, qz], "
                              f"got {pa.shape}")
    spec = pb.PathSpec()
    for k in range(ta.shape[0]):
        tp = spec.poses.poses.add()
        tp.t = float(ta[k])
        _set_pose(tp.pose, pa[k], f"path.poses[{k}]")
    return spec


def _model_message(model: Union[Mapping[str, Any], str, "os.PathLike[str]", "pb.RobotModel"]) -> "pb.RobotModel":
    """A RobotModel message from a dict, JSON text, a file name, or a message."""
    if isinstance(model, pb.RobotModel):
        return model
    msg = pb.RobotModel()
    try:
        if isinstance(model, Mapping):
            json_format.ParseDict(model, msg)
        else:
            text = _read_text(model, "model", lambda s: s.lstrip().startswith("{"))
            json_format.Parse(text, msg)
    except json_format.ParseError as e:
        raise InvalidArgument(f"model: not a valid RobotModel JSON: {e}") from None
    return msg


def _read_text(value: Union[str, bytes, "os.PathLike[str]"], what: str, looks_inline) -> str:
    """Inline text, or the contents of the file it names."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, str) and looks_inline(value):
        return value
    try:
        with open(value, "r", encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise NotFound(f"{what}: cannot read '{os.fspath(value)}': {e.strerror}") from None
