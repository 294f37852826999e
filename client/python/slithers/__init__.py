"""slithers: Python client of the SLITHERS planning service (``slithers.v1.PlannerService``).

Unified state planning for mobile manipulators: give a path of end-effector poses, get the whole
robot's state (base velocities and arm joints) at every step.

    import slithers
    with slithers.Client("localhost:50051") as c:
        result = c.plan("husky_ur5e", "sine")
        print(result.summary.whole.position_rmse, result.u.shape)
        result.to_csv("sine.csv")           # the same bytes as `slithers plan --csv`

Conventions (proto/slithers/v1/planner.proto): metres, radians, seconds; poses are 7-vectors
``[x, y, z, qw, qx, qy, qz]`` (Hamilton quaternion, w first) in the world frame; variables
``u = [u_base; q]``. Errors are :class:`slithers.Error` subclasses, one per gRPC status.

Main names: :class:`Client`, :class:`PlanResult`, :class:`PlanStream`, :class:`TrackSession`,
:class:`Step`, :class:`Summary`, :class:`State`, :func:`read_path_csv`, :func:`trajectory_csv`.
"""

from .errors import (Aborted, AlreadyExists, Cancelled, DataLoss, DeadlineExceeded, Error, FailedPrecondition,
                     Internal, InvalidArgument, NotFound, OutOfRange, PermissionDenied, ResourceExhausted,
                     Unauthenticated, Unavailable, Unimplemented, Unknown, error_class)
from .results import (LIMIT_KIND_NAMES, STATUS_NAMES, ActiveBound, MetricsWindow, StateExcess, PlanResult, Step, Summary, VariableStats, trajectory_columns,
                      trajectory_csv)
from .paths import GENERATORS, PATH_CSV_HEADER, read_path_csv
from .client import Client, PlanStream, PutResult, RobotInfo, State, TrackSession

__version__ = "0.1.0"

__all__ = [
    "Client", "PlanStream", "TrackSession", "PutResult", "RobotInfo", "State",
    "PlanResult", "Step", "ActiveBound", "StateExcess", "LIMIT_KIND_NAMES", "Summary", "MetricsWindow", "VariableStats", "STATUS_NAMES",
    "trajectory_columns", "trajectory_csv", "read_path_csv", "GENERATORS", "PATH_CSV_HEADER",
    "Error", "Cancelled", "Unknown", "InvalidArgument", "DeadlineExceeded", "NotFound", "AlreadyExists",
    "PermissionDenied", "ResourceExhausted", "FailedPrecondition", "Aborted", "OutOfRange", "Unimplemented",
    "Internal", "Unavailable", "DataLoss", "Unauthenticated", "error_class",
]
