"""The slithers client: one :class:`Client` per server (or gRPC target), reused for every call.

Request building lives in ``_requests``, TLS and token inputs in ``_credentials``, the streaming
calls' objects in ``_streams``; the public names are re-exported here.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import grpc
from google.protobuf import json_format

from . import _health_pb2 as health_pb
from ._credentials import _pem, _token_from_file
from ._requests import (_BASE_KIND_NAMES, _BASE_KINDS, State, StateInput, _enum, _explicit_path, _model_message,
                        _options, _read_text, _state)
from ._streams import PlanStream, TrackSession, _replica
from .errors import InvalidArgument, from_rpc_error
from .paths import GENERATORS, read_path_csv
from .results import PlanResult
from .v1 import planner_pb2 as pb
from .v1 import planner_pb2_grpc as pb_grpc

__all__ = ["Client", "State", "RobotInfo", "PutResult", "PlanStream", "TrackSession", "PathLike", "PathInput",
           "StateInput"]

PathLike = Union[str, "os.PathLike[str]"]
#: A plan's path: a generator name, a path CSV file, or ``(t, poses)`` arrays of shapes (N,), (N, 7).
PathInput = Union[str, "os.PathLike[str]", Tuple[Any, Any]]

_SERVING = {v: k for k, v in health_pb.HealthCheckResponse.ServingStatus.items()}


@dataclass(frozen=True)
class RobotInfo:
    """Summary of a hosted model (``ListRobots``). ``base_kind`` is ``"fixed"``,
    ``"differential_drive"`` or ``"holonomic"``; ``builtin`` models cannot be replaced or deleted."""

    name: str
    description: str
    base_kind: str
    num_variables: int
    num_joints: int
    builtin: bool


@dataclass(frozen=True)
class PutResult:
    """Answer of :meth:`Client.put_robot` / :meth:`Client.import_urdf`: the model as stored (a dict
    in the Protobuf JSON form) and whether the name was new (``False``: replaced a hosted model)."""

    model: Dict[str, Any]
    created: bool


# ----- the client -----

class Client:
    """A connection to a slithers-server (``slithers.v1.PlannerService``).

    Args:
        target: gRPC target: ``"host:port"``, ``"dns:///svc:50051"``, ``"ipv4:10.0.0.1:1,10.0.0.2:1"``.
        tls: use TLS, verifying the server against the system's CA roots (implied by ``ca``).
        ca: PEM CA bundle (file name or PEM bytes) the server's certificate must chain to.
        cert, key: client certificate chain and key (file names or PEM bytes) for mutual TLS; both or
            neither.
        server_name: name checked in the server's certificate instead of the target's host (for IP
            targets).
        token: bearer token, sent as ``authorization: Bearer <token>`` on every call (also over a
            plaintext channel: loopback development only). Never put it on a command line.
        token_file: read the token from this file instead (first line that is neither blank nor a
            ``#`` comment, first field: the server's token-file format works).
        timeout: deadline of each unary call (s); ``None`` = none. Default 30 s.
        plan_timeout: deadline of each Plan call (s); ``None`` (default) = none.
        max_message_bytes: largest message sent or received (default 64 MiB).
        lb_policy: gRPC load-balancing policy across the target's addresses, e.g. ``"round_robin"``.

    No traffic happens until the first call. Use as a context manager (``with Client(...) as c:``)
    or call :meth:`close`.

    Raises:
        InvalidArgument: an unreadable or non-PEM ``ca``/``cert``/``key``, ``cert`` without ``key``,
            or an unreadable ``token_file``.
    """

    def __init__(self, target: str = "localhost:50051", *, tls: bool = False,
                 ca: Optional[Union[PathLike, bytes]] = None, cert: Optional[Union[PathLike, bytes]] = None,
                 key: Optional[Union[PathLike, bytes]] = None, server_name: Optional[str] = None,
                 token: Optional[str] = None, token_file: Optional[PathLike] = None,
                 timeout: Optional[float] = 30.0, plan_timeout: Optional[float] = None,
                 max_message_bytes: int = 64 << 20, lb_policy: Optional[str] = None) -> None:
        if (cert is None) != (key is None):
            raise InvalidArgument("cert and key: give both (mutual TLS) or neither")
        if token is not None and token_file is not None:
            raise InvalidArgument("token and token_file: give one of them")
        if token_file is not None:
            token = _token_from_file(token_file)
        if token is not None and (not token or any(not '!' <= c <= '~' for c in token)):
            raise InvalidArgument("token: printable ASCII without spaces expected")
        self.target = target
        self.timeout = timeout
        self.plan_timeout = plan_timeout
        self._metadata: List[Tuple[str, str]] = [("authorization", f"Bearer {token}")] if token else []
        options: List[Tuple[str, Any]] = [("grpc.max_send_message_length", max_message_bytes),
                                          ("grpc.max_receive_message_length", max_message_bytes)]
        if lb_policy:
            options.append(("grpc.service_config", json.dumps({"loadBalancingConfig": [{lb_policy: {}}]})))
        if server_name:
            options.append(("grpc.ssl_target_name_override", server_name))
        if tls or ca is not None or cert is not None:
            creds = grpc.ssl_channel_credentials(root_certificates=_pem(ca, "ca"),
                                                 private_key=_pem(key, "key"),
                                                 certificate_chain=_pem(cert, "cert"))
            self._channel = grpc.secure_channel(target, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(target, options=options)
        self._stub = pb_grpc.PlannerServiceStub(self._channel)
        self._health = self._channel.unary_unary(
            "/grpc.health.v1.Health/Check",
            request_serializer=health_pb.HealthCheckRequest.SerializeToString,
            response_deserializer=health_pb.HealthCheckResponse.FromString)
        #: The replica (``x-slithers-replica``) that answered the last unary call.
        self.last_replica = ""

    # -- lifetime --

    def close(self) -> None:
        """Closes the channel; calls in progress are cancelled."""
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Client({self.target!r})"

    def _unary(self, method: Any, request: Any) -> Any:
        try:
            response, call = method.with_call(request, timeout=self.timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e) from None
        self.last_replica = _replica(call)
        return response

    # -- models --

    def robots(self) -> List[RobotInfo]:
        """The hosted models, sorted by name."""
        resp = self._unary(self._stub.ListRobots, pb.ListRobotsRequest())
        return [RobotInfo(r.name, r.description, _BASE_KIND_NAMES.get(r.base_kind, "unspecified"),
                          r.num_variables, r.num_joints, r.builtin) for r in resp.robots]

    def _get_model(self, name: str) -> "pb.RobotModel":
        return self._unary(self._stub.GetRobot, pb.GetRobotRequest(name=name)).model

    def get_robot(self, name: str) -> Dict[str, Any]:
        """A hosted model as a dict in the Protobuf JSON form (the model-file format, proto field
        names), e.g. ``{"name": ..., "base_kind": "BASE_KIND_DIFFERENTIAL_DRIVE", "variables": [...]}``.

        Raises:
            NotFound: no model of that name.
        """
        return json_format.MessageToDict(self._get_model(name), preserving_proto_field_name=True)

    def put_robot(self, model: Union[Mapping[str, Any], str, "os.PathLike[str]"]) -> PutResult:
        """Creates or replaces a hosted model (persisted in the server's model repository).

        Args:
            model: the model as a dict (Protobuf JSON form, as :meth:`get_robot` returns), as JSON
                text, or the name of a model file (``<name>.json``).

        Raises:
            InvalidArgument: not a valid model (the message names the field).
            FailedPrecondition: the name is a built-in model.
            Unauthenticated, PermissionDenied: a token is required / a write token is required.
        """
        msg = _model_message(model)
        resp = self._unary(self._stub.PutRobot, pb.PutRobotRequest(model=msg))
        return PutResult(json_format.MessageToDict(resp.model, preserving_proto_field_name=True), resp.created)

    def import_urdf(self, text_or_path: Union[str, bytes, "os.PathLike[str]"], *, name: str = "",
                    base_link: str = "", tip_link: str = "", base_kind: Union[str, int] = "fixed",
                    base_velocity: Optional[Sequence[Tuple[Optional[float], Optional[float]]]] = None,
                    base_max_acceleration: Optional[Sequence[float]] = None,
                    description: str = "") -> PutResult:
        """Imports a URDF on the server and hosts the resulting model.

        Args:
            text_or_path: the URDF XML text (a str containing ``<``, or bytes), or a file name.
            name: model name; ``""`` = the URDF robot's name.
            base_link: frame of the mobile base where the arm chain starts; ``""`` = the root link.
            tip_link: end-effector link; ``""`` = the end of the longest chain below base_link.
            base_kind: ``"fixed"``, ``"differential_drive"`` or ``"holonomic"``.
            base_velocity: ``(lower, upper)`` velocity bounds per base variable (rad/s, m/s; ``None``
                = unbounded side); default omega in [-pi, pi], linear in [-1, 1].
            base_max_acceleration: acceleration bound per base variable (> 0); default none.
            description: stored with the model.
        """
        imp = pb.UrdfImport(text=_read_text(text_or_path, "import_urdf", lambda s: "<" in s), name=name,
                            base_link=base_link, tip_link=tip_link,
                            base_kind=_enum(_BASE_KINDS, base_kind, "base_kind"), description=description)
        for lower, upper in base_velocity or ():
            iv = imp.base_velocity.add()
            if lower is not None:
                iv.lower = float(lower)
            if upper is not None:
                iv.upper = float(upper)
        imp.base_max_acceleration.extend(float(a) for a in base_max_acceleration or ())
        resp = self._unary(self._stub.PutRobot, pb.PutRobotRequest(urdf=imp))
        return PutResult(json_format.MessageToDict(resp.model, preserving_proto_field_name=True), resp.created)

    def delete_robot(self, name: str) -> None:
        """Removes a hosted model from the server and its repository.

        Raises:
            NotFound: no such model. FailedPrecondition: a built-in model.
        """
        self._unary(self._stub.DeleteRobot, pb.DeleteRobotRequest(name=name))

    def health(self, service: str = "") -> str:
        """The server's health (``grpc.health.v1``): ``"SERVING"``, ``"NOT_SERVING"``, ... for the
        whole server (``service=""``) or a service such as ``"slithers.v1.PlannerService"``.

        Raises:
            NotFound: unknown service name. Unavailable: server unreachable.
        """
        resp = self._unary(self._health, health_pb.HealthCheckRequest(service=service))
        return _SERVING.get(resp.status, "UNKNOWN")

    # -- planning --

    def _robot(self, robot: Union[str, Mapping[str, Any], "pb.RobotModel"]) -> Tuple[Optional[str],
                                                                                     "pb.RobotModel"]:
        """(hosted name or None, the model) of a plan's ``robot`` argument."""
        if isinstance(robot, str):
            return robot, self._get_model(robot)
        return None, _model_message(robot)

    def _plan_request(self, robot: Any, path: PathInput, dt: Optional[float], duration: Optional[float],
                      path_a: Optional[float], path_b: Optional[float], start: Optional[StateInput],
                      steady_start: Optional[float], steps_per_message: int, request_id: str,
                      opts: Dict[str, Any]) -> Tuple["pb.PlanRequest", List[str]]:
        name, model = self._robot(robot)
        req = pb.PlanRequest(max_steps_per_message=int(steps_per_message), request_id=request_id)
        if name is not None:
            req.robot_name = name
        else:
            req.model.CopyFrom(model)
        if isinstance(path, tuple):
            if len(path) != 2:
                raise InvalidArgument("path: expected (t, poses)")
            req.path.CopyFrom(_explicit_path(*path))
        elif isinstance(path, str) and path in GENERATORS:
            g = req.path.generator
            g.name = path
            for field, value in (("duration", duration), ("a", path_a), ("b", path_b)):
                if value is not None:
                    setattr(g, field, float(value))
        elif isinstance(path, (str, os.PathLike)):
            req.path.CopyFrom(_explicit_path(*read_path_csv(path)))
        else:
            raise InvalidArgument(f"path: expected a generator name ({', '.join(GENERATORS)}), a path CSV file "
                                  f"or (t, poses), got {type(path).__name__}")
        if not isinstance(path, str) or path not in GENERATORS:
            if duration is not None or path_a is not None or path_b is not None:
                raise InvalidArgument("duration, path_a, path_b: only for a generated path")
        req.options.CopyFrom(_options(len(model.variables), dt, **opts))
        if start is not None:
            req.start.CopyFrom(_state(start, "start"))
        if steady_start is not None:
            req.steady_start = float(steady_start)
        return req, [v.name for v in model.variables]

    def plan_stream(self, robot: Union[str, Mapping[str, Any]], path: PathInput, *, dt: Optional[float] = None,
                    start: Optional[StateInput] = None, duration: Optional[float] = None,
                    path_a: Optional[float] = None, path_b: Optional[float] = None,
                    lambda_e: Any = None, lambda_v: Any = None, lambda_p: Any = None, posture: Any = None,
                    lambda_j: Optional[float] = None, error_model: Optional[str] = None,
                    algorithm: Optional[str] = None, tolerance: Optional[float] = None,
                    max_iterations: Optional[int] = None, lookahead: Optional[int] = None,
                    singularity_weight: Optional[float] = None, singularity_margin: Optional[float] = None,
                    steady_start: Optional[float] = None, steps_per_message: int = 16, request_id: str = "",
                    timeout: Optional[float] = None) -> PlanStream:
        """Starts a plan and returns its steps as they are solved (a :class:`PlanStream`).

        Takes the arguments of :meth:`plan`. Breaking out of the loop cancels the call::

            for step in client.plan_stream("husky_ur5e", "sine"):
                if step.position_error > 0.01:
                    break           # the server stops planning
        """
        req, names = self._plan_request(
            robot, path, dt, duration, path_a, path_b, start, steady_start, steps_per_message, request_id,
            dict(lambda_e=lambda_e, lambda_v=lambda_v, lambda_p=lambda_p, posture=posture, lambda_j=lambda_j,
                 error_model=error_model, algorithm=algorithm, tolerance=tolerance, max_iterations=max_iterations,
                 lookahead=lookahead, singularity_weight=singularity_weight,
                 singularity_margin=singularity_margin))
        call = self._stub.Plan(req, timeout=timeout if timeout is not None else self.plan_timeout,
                               metadata=self._metadata)
        return PlanStream(call, names)

    def plan(self, robot: Union[str, Mapping[str, Any]], path: PathInput, *, dt: Optional[float] = None,
             start: Optional[StateInput] = None, duration: Optional[float] = None, path_a: Optional[float] = None,
             path_b: Optional[float] = None, lambda_e: Any = None, lambda_v: Any = None, lambda_p: Any = None,
             posture: Any = None, lambda_j: Optional[float] = None, error_model: Optional[str] = None,
             algorithm: Optional[str] = None, tolerance: Optional[float] = None,
             max_iterations: Optional[int] = None, lookahead: Optional[int] = None,
             singularity_weight: Optional[float] = None, singularity_margin: Optional[float] = None,
             steady_start: Optional[float] = None, steps_per_message: int = 16, request_id: str = "",
             timeout: Optional[float] = None) -> PlanResult:
        """Plans a whole path and returns every step and the summary.

        Args:
            robot: a hosted model's name, or a model dict (Protobuf JSON form) sent inline.
            path: a generator name (``"vertical_helix"``, ``"sine"``, ``"horizontal_helix"``), a path
                CSV file name (``t,x,y,z,qw,qx,qy,qz``), or ``(t, poses)`` with ``t`` of shape (N,)
                (s, strictly increasing) and ``poses`` of shape (N, 7), rows world_T_goal
                ``[x, y, z, qw, qx, qy, qz]``.
            dt: step duration (s); for a generated path also its sampling (default 0.1 s); for an
                explicit path the first step's (default: the path's own spacing t[1] - t[0]).
            start: state before the first step (:class:`State`, ``{"u": ..., "base_pose": ...}`` or
                just ``u``); default at rest at the world origin. A start outside the bounds is
                planned back inside and reported in ``Step.start_outside_bounds``.
            duration, path_a, path_b: length (s, default 20) and shape parameters (m) of a generated
                path.
            lambda_e: pose-error weights, 1 or 6 values ``[rx, ry, rz, x, y, z]`` (default 25).
            lambda_v, lambda_p, posture: motion weights, posture weights and home posture: 1 value or
                one per variable (defaults: the core planner's; posture: the model's home_posture,
                else the start's joint positions).
            lambda_j: jerk weight (>= 0; default the server's).
            error_model: ``"geodesic"`` (default) or ``"paper"``.
            algorithm: ``"newton"`` (default), ``"slsqp"``, ``"lbfgs"``, ``"mma"``, ``"ccsaq"``.
            tolerance: pose error at which a step has converged (default 1e-9).
            max_iterations: iteration cap per step (default 200).
            lookahead: receding horizon in steps, 1..100 (default 1, the greedy step): each step
                optimises its goal and the next ``lookahead - 1`` goals of the path together and
                applies the first; ``Step.horizon`` says how many it used (fewer near the end).
                Above 1 it needs ``algorithm="newton"``.
            singularity_weight, singularity_margin: the singularity margin (default weight 0 = off,
                margin 0.1): adds 1/2 weight max(0, margin - sigma_k)^2 for each singular value
                sigma_k of the arm's body Jacobian (linear rows divided by the arm's length), which
                keeps the arm about ``margin`` from singular configurations where the path allows.
                Weight 1000, margin 0.1 keeps the UR5e's wrist >= 0.13 rad from its singularity on
                the paper paths, at the price of more jerk and iterations per step.
            steady_start: start (s) of the summary's steady-state window (default 2).
            steps_per_message: solved steps that may share one response message (throughput).
            request_id: id for the server's logs.
            timeout: deadline of the call (s); default the client's ``plan_timeout``.

        Unset options take the server's (the core planner's) defaults, which are also the CLI's.

        Raises:
            NotFound: unknown robot or path file. InvalidArgument: a bad option or path (the message
            names the field). ResourceExhausted: path too long or too many plans in progress.
            DeadlineExceeded: the timeout passed.
        """
        stream = self.plan_stream(robot, path, dt=dt, start=start, duration=duration, path_a=path_a,
                                  path_b=path_b, lambda_e=lambda_e, lambda_v=lambda_v, lambda_p=lambda_p,
                                  posture=posture, lambda_j=lambda_j, error_model=error_model,
                                  algorithm=algorithm, tolerance=tolerance, max_iterations=max_iterations,
                                  lookahead=lookahead, singularity_weight=singularity_weight,
                                  singularity_margin=singularity_margin, steady_start=steady_start,
                                  steps_per_message=steps_per_message,
                                  request_id=request_id, timeout=timeout)
        with stream:
            steps = list(stream)
            assert stream.summary is not None
            return PlanResult(stream.variable_names, steps, stream.summary, stream.replica)

    def track(self, robot: Union[str, Mapping[str, Any]], start: Optional[StateInput] = None, *,
              dt: Optional[float] = None, lambda_e: Any = None, lambda_v: Any = None, lambda_p: Any = None,
              posture: Any = None, lambda_j: Optional[float] = None, error_model: Optional[str] = None,
              algorithm: Optional[str] = None, tolerance: Optional[float] = None,
              max_iterations: Optional[int] = None, lookahead: Optional[int] = None,
              singularity_weight: Optional[float] = None, singularity_margin: Optional[float] = None,
              request_id: str = "", timeout: Optional[float] = None) -> TrackSession:
        """Opens a closed-loop Track session (a :class:`TrackSession`); feed it goals with
        ``session.step(t, pose, measured=...)``.

        Args:
            robot: a hosted model's name or a model dict sent inline.
            start: the state before the first goal (default at rest at the world origin).
            dt: duration of the first step (s) when a goal gives none (default 0.1 s).
            timeout: deadline of the whole session (s); default none.
            The planner options are those of :meth:`plan`. With ``lookahead`` > 1 a step's
            horizon is its goal and the goals given as its ``preview`` (``session.step(t, pose,
            preview=...)``); sending the next ``lookahead - 1`` goals of a path as each goal's
            preview plans what :meth:`plan` plans.

        Raises:
            NotFound: unknown robot (a hosted name is looked up before the session opens).
        """
        name, model = self._robot(robot)
        ts = pb.TrackStart(request_id=request_id)
        if name is not None:
            ts.robot_name = name
        else:
            ts.model.CopyFrom(model)
        ts.options.CopyFrom(_options(len(model.variables), dt, lambda_e, lambda_v, lambda_p, posture, lambda_j,
                                     error_model, algorithm, tolerance, max_iterations, lookahead,
                                     singularity_weight, singularity_margin))
        if start is not None:
            ts.start.CopyFrom(_state(start, "start"))
        return TrackSession(self._stub, ts, [v.name for v in model.variables], self._metadata, timeout)
