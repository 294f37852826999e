from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from typing import ClassVar as _ClassVar, Iterable as _Iterable, Mapping as _Mapping, Optional as _Optional, Union as _Union

ALGORITHM_NEWTON: Algorithm
ALGORITHM_NLOPT_CCSAQ: Algorithm
ALGORITHM_NLOPT_LBFGS: Algorithm
ALGORITHM_NLOPT_MMA: Algorithm
ALGORITHM_NLOPT_SLSQP: Algorithm
ALGORITHM_UNSPECIFIED: Algorithm
BASE_KIND_DIFFERENTIAL_DRIVE: BaseKind
BASE_KIND_FIXED: BaseKind
BASE_KIND_HOLONOMIC: BaseKind
BASE_KIND_UNSPECIFIED: BaseKind
DESCRIPTOR: _descriptor.FileDescriptor
ERROR_MODEL_GEODESIC: ErrorModel
ERROR_MODEL_PAPER: ErrorModel
ERROR_MODEL_UNSPECIFIED: ErrorModel
JOINT_TYPE_PRISMATIC: JointType
JOINT_TYPE_REVOLUTE: JointType
JOINT_TYPE_UNSPECIFIED: JointType
LIMIT_KIND_ACCELERATION: LimitKind
LIMIT_KIND_POSITION: LimitKind
LIMIT_KIND_UNSPECIFIED: LimitKind
LIMIT_KIND_VELOCITY: LimitKind
STEP_STATUS_BEST_EFFORT: StepStatus
STEP_STATUS_CONVERGED: StepStatus
STEP_STATUS_FAILED: StepStatus
STEP_STATUS_MAX_ITERATIONS: StepStatus
STEP_STATUS_UNSPECIFIED: StepStatus

class ActiveBound(_message.Message):
    __slots__ = ["kind", "upper", "variable"]
    KIND_FIELD_NUMBER: _ClassVar[int]
    UPPER_FIELD_NUMBER: _ClassVar[int]
    VARIABLE_FIELD_NUMBER: _ClassVar[int]
    kind: LimitKind
    upper: bool
    variable: int
    def __init__(self, variable: _Optional[int] = ..., kind: _Optional[_Union[LimitKind, str]] = ..., upper: bool = ...) -> None: ...

class DeleteRobotRequest(_message.Message):
    __slots__ = ["name"]
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class DeleteRobotResponse(_message.Message):
    __slots__ = []
    def __init__(self) -> None: ...

class ExplicitPath(_message.Message):
    __slots__ = ["poses"]
    POSES_FIELD_NUMBER: _ClassVar[int]
    poses: _containers.RepeatedCompositeFieldContainer[TimedPose]
    def __init__(self, poses: _Optional[_Iterable[_Union[TimedPose, _Mapping]]] = ...) -> None: ...

class GeneratedPath(_message.Message):
    __slots__ = ["a", "b", "dt", "duration", "name"]
    A_FIELD_NUMBER: _ClassVar[int]
    B_FIELD_NUMBER: _ClassVar[int]
    DT_FIELD_NUMBER: _ClassVar[int]
    DURATION_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    a: float
    b: float
    dt: float
    duration: float
    name: str
    def __init__(self, name: _Optional[str] = ..., duration: _Optional[float] = ..., dt: _Optional[float] = ..., a: _Optional[float] = ..., b: _Optional[float] = ...) -> None: ...

class GetRobotRequest(_message.Message):
    __slots__ = ["name"]
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class GetRobotResponse(_message.Message):
    __slots__ = ["builtin", "model"]
    BUILTIN_FIELD_NUMBER: _ClassVar[int]
    MODEL_FIELD_NUMBER: _ClassVar[int]
    builtin: bool
    model: RobotModel
    def __init__(self, model: _Optional[_Union[RobotModel, _Mapping]] = ..., builtin: bool = ...) -> None: ...

class Interval(_message.Message):
    __slots__ = ["lower", "upper"]
    LOWER_FIELD_NUMBER: _ClassVar[int]
    UPPER_FIELD_NUMBER: _ClassVar[int]
    lower: float
    upper: float
    def __init__(self, lower: _Optional[float] = ..., upper: _Optional[float] = ...) -> None: ...

class Joint(_message.Message):
    __slots__ = ["screw", "type"]
    SCREW_FIELD_NUMBER: _ClassVar[int]
    TYPE_FIELD_NUMBER: _ClassVar[int]
    screw: ScrewAxis
    type: JointType
    def __init__(self, type: _Optional[_Union[JointType, str]] = ..., screw: _Optional[_Union[ScrewAxis, _Mapping]] = ...) -> None: ...

class ListRobotsRequest(_message.Message):
    __slots__ = []
    def __init__(self) -> None: ...

class ListRobotsResponse(_message.Message):
    __slots__ = ["robots"]
    ROBOTS_FIELD_NUMBER: _ClassVar[int]
    robots: _containers.RepeatedCompositeFieldContainer[RobotInfo]
    def __init__(self, robots: _Optional[_Iterable[_Union[RobotInfo, _Mapping]]] = ...) -> None: ...

class MetricsWindow(_message.Message):
    __slots__ = ["max_position_error", "max_rotation_error", "position_rmse", "rotation_rmse", "steps", "variables"]
    MAX_POSITION_ERROR_FIELD_NUMBER: _ClassVar[int]
    MAX_ROTATION_ERROR_FIELD_NUMBER: _ClassVar[int]
    POSITION_RMSE_FIELD_NUMBER: _ClassVar[int]
    ROTATION_RMSE_FIELD_NUMBER: _ClassVar[int]
    STEPS_FIELD_NUMBER: _ClassVar[int]
    VARIABLES_FIELD_NUMBER: _ClassVar[int]
    max_position_error: float
    max_rotation_error: float
    position_rmse: float
    rotation_rmse: float
    steps: int
    variables: _containers.RepeatedCompositeFieldContainer[VariableStats]
    def __init__(self, steps: _Optional[int] = ..., position_rmse: _Optional[float] = ..., rotation_rmse: _Optional[float] = ..., max_position_error: _Optional[float] = ..., max_rotation_error: _Optional[float] = ..., variables: _Optional[_Iterable[_Union[VariableStats, _Mapping]]] = ...) -> None: ...

class PathSpec(_message.Message):
    __slots__ = ["generator", "poses"]
    GENERATOR_FIELD_NUMBER: _ClassVar[int]
    POSES_FIELD_NUMBER: _ClassVar[int]
    generator: GeneratedPath
    poses: ExplicitPath
    def __init__(self, poses: _Optional[_Union[ExplicitPath, _Mapping]] = ..., generator: _Optional[_Union[GeneratedPath, _Mapping]] = ...) -> None: ...

class PlanRequest(_message.Message):
    __slots__ = ["max_steps_per_message", "model", "options", "path", "request_id", "robot_name", "start", "steady_start"]
    MAX_STEPS_PER_MESSAGE_FIELD_NUMBER: _ClassVar[int]
    MODEL_FIELD_NUMBER: _ClassVar[int]
    OPTIONS_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    REQUEST_ID_FIELD_NUMBER: _ClassVar[int]
    ROBOT_NAME_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    STEADY_START_FIELD_NUMBER: _ClassVar[int]
    max_steps_per_message: int
    model: RobotModel
    options: PlannerOptions
    path: PathSpec
    request_id: str
    robot_name: str
    start: State
    steady_start: float
    def __init__(self, robot_name: _Optional[str] = ..., model: _Optional[_Union[RobotModel, _Mapping]] = ..., path: _Optional[_Union[PathSpec, _Mapping]] = ..., options: _Optional[_Union[PlannerOptions, _Mapping]] = ..., start: _Optional[_Union[State, _Mapping]] = ..., steady_start: _Optional[float] = ..., max_steps_per_message: _Optional[int] = ..., request_id: _Optional[str] = ...) -> None: ...

class PlanResponse(_message.Message):
    __slots__ = ["batch", "step", "summary"]
    BATCH_FIELD_NUMBER: _ClassVar[int]
    STEP_FIELD_NUMBER: _ClassVar[int]
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    batch: StepBatch
    step: StepResult
    summary: Summary
    def __init__(self, step: _Optional[_Union[StepResult, _Mapping]] = ..., batch: _Optional[_Union[StepBatch, _Mapping]] = ..., summary: _Optional[_Union[Summary, _Mapping]] = ...) -> None: ...

class PlannerOptions(_message.Message):
    __slots__ = ["algorithm", "dt", "error_model", "lambda_e", "lambda_j", "lambda_p", "lambda_v", "lookahead", "max_iterations", "posture", "singularity_margin", "singularity_weight", "tolerance"]
    ALGORITHM_FIELD_NUMBER: _ClassVar[int]
    DT_FIELD_NUMBER: _ClassVar[int]
    ERROR_MODEL_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_E_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_J_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_P_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_V_FIELD_NUMBER: _ClassVar[int]
    LOOKAHEAD_FIELD_NUMBER: _ClassVar[int]
    MAX_ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    POSTURE_FIELD_NUMBER: _ClassVar[int]
    SINGULARITY_MARGIN_FIELD_NUMBER: _ClassVar[int]
    SINGULARITY_WEIGHT_FIELD_NUMBER: _ClassVar[int]
    TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    algorithm: Algorithm
    dt: float
    error_model: ErrorModel
    lambda_e: _containers.RepeatedScalarFieldContainer[float]
    lambda_j: float
    lambda_p: _containers.RepeatedScalarFieldContainer[float]
    lambda_v: _containers.RepeatedScalarFieldContainer[float]
    lookahead: int
    max_iterations: int
    posture: _containers.RepeatedScalarFieldContainer[float]
    singularity_margin: float
    singularity_weight: float
    tolerance: float
    def __init__(self, dt: _Optional[float] = ..., lambda_e: _Optional[_Iterable[float]] = ..., lambda_v: _Optional[_Iterable[float]] = ..., lambda_p: _Optional[_Iterable[float]] = ..., posture: _Optional[_Iterable[float]] = ..., lambda_j: _Optional[float] = ..., error_model: _Optional[_Union[ErrorModel, str]] = ..., algorithm: _Optional[_Union[Algorithm, str]] = ..., tolerance: _Optional[float] = ..., max_iterations: _Optional[int] = ..., lookahead: _Optional[int] = ..., singularity_weight: _Optional[float] = ..., singularity_margin: _Optional[float] = ...) -> None: ...

class Pose(_message.Message):
    __slots__ = ["orientation", "position"]
    ORIENTATION_FIELD_NUMBER: _ClassVar[int]
    POSITION_FIELD_NUMBER: _ClassVar[int]
    orientation: Quaternion
    position: Vector3
    def __init__(self, position: _Optional[_Union[Vector3, _Mapping]] = ..., orientation: _Optional[_Union[Quaternion, _Mapping]] = ...) -> None: ...

class PutRobotRequest(_message.Message):
    __slots__ = ["model", "urdf"]
    MODEL_FIELD_NUMBER: _ClassVar[int]
    URDF_FIELD_NUMBER: _ClassVar[int]
    model: RobotModel
    urdf: UrdfImport
    def __init__(self, model: _Optional[_Union[RobotModel, _Mapping]] = ..., urdf: _Optional[_Union[UrdfImport, _Mapping]] = ...) -> None: ...

class PutRobotResponse(_message.Message):
    __slots__ = ["created", "model"]
    CREATED_FIELD_NUMBER: _ClassVar[int]
    MODEL_FIELD_NUMBER: _ClassVar[int]
    created: bool
    model: RobotModel
    def __init__(self, model: _Optional[_Union[RobotModel, _Mapping]] = ..., created: bool = ...) -> None: ...

class Quaternion(_message.Message):
    __slots__ = ["w", "x", "y", "z"]
    W_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    w: float
    x: float
    y: float
    z: float
    def __init__(self, w: _Optional[float] = ..., x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class RobotInfo(_message.Message):
    __slots__ = ["base_kind", "builtin", "description", "name", "num_joints", "num_variables"]
    BASE_KIND_FIELD_NUMBER: _ClassVar[int]
    BUILTIN_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    NUM_JOINTS_FIELD_NUMBER: _ClassVar[int]
    NUM_VARIABLES_FIELD_NUMBER: _ClassVar[int]
    base_kind: BaseKind
    builtin: bool
    description: str
    name: str
    num_joints: int
    num_variables: int
    def __init__(self, name: _Optional[str] = ..., description: _Optional[str] = ..., base_kind: _Optional[_Union[BaseKind, str]] = ..., num_variables: _Optional[int] = ..., num_joints: _Optional[int] = ..., builtin: bool = ...) -> None: ...

class RobotModel(_message.Message):
    __slots__ = ["base_kind", "description", "home", "home_posture", "joints", "name", "variables"]
    BASE_KIND_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    HOME_FIELD_NUMBER: _ClassVar[int]
    HOME_POSTURE_FIELD_NUMBER: _ClassVar[int]
    JOINTS_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    VARIABLES_FIELD_NUMBER: _ClassVar[int]
    base_kind: BaseKind
    description: str
    home: Pose
    home_posture: _containers.RepeatedScalarFieldContainer[float]
    joints: _containers.RepeatedCompositeFieldContainer[Joint]
    name: str
    variables: _containers.RepeatedCompositeFieldContainer[Variable]
    def __init__(self, name: _Optional[str] = ..., description: _Optional[str] = ..., base_kind: _Optional[_Union[BaseKind, str]] = ..., variables: _Optional[_Iterable[_Union[Variable, _Mapping]]] = ..., joints: _Optional[_Iterable[_Union[Joint, _Mapping]]] = ..., home: _Optional[_Union[Pose, _Mapping]] = ..., home_posture: _Optional[_Iterable[float]] = ...) -> None: ...

class ScrewAxis(_message.Message):
    __slots__ = ["omega", "v"]
    OMEGA_FIELD_NUMBER: _ClassVar[int]
    V_FIELD_NUMBER: _ClassVar[int]
    omega: Vector3
    v: Vector3
    def __init__(self, omega: _Optional[_Union[Vector3, _Mapping]] = ..., v: _Optional[_Union[Vector3, _Mapping]] = ...) -> None: ...

class State(_message.Message):
    __slots__ = ["base_pose", "u"]
    BASE_POSE_FIELD_NUMBER: _ClassVar[int]
    U_FIELD_NUMBER: _ClassVar[int]
    base_pose: Pose
    u: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, base_pose: _Optional[_Union[Pose, _Mapping]] = ..., u: _Optional[_Iterable[float]] = ...) -> None: ...

class StateExcess(_message.Message):
    __slots__ = ["amount", "kind", "variable"]
    AMOUNT_FIELD_NUMBER: _ClassVar[int]
    KIND_FIELD_NUMBER: _ClassVar[int]
    VARIABLE_FIELD_NUMBER: _ClassVar[int]
    amount: float
    kind: LimitKind
    variable: int
    def __init__(self, variable: _Optional[int] = ..., kind: _Optional[_Union[LimitKind, str]] = ..., amount: _Optional[float] = ...) -> None: ...

class StepBatch(_message.Message):
    __slots__ = ["steps"]
    STEPS_FIELD_NUMBER: _ClassVar[int]
    steps: _containers.RepeatedCompositeFieldContainer[StepResult]
    def __init__(self, steps: _Optional[_Iterable[_Union[StepResult, _Mapping]]] = ...) -> None: ...

class StepResult(_message.Message):
    __slots__ = ["active_bounds", "base_pose", "ee_pose", "goal_pose", "horizon", "iterations", "position_error", "rotation_error", "singular_value_ratio", "solve_time_us", "start_outside_bounds", "status", "step", "t", "u"]
    ACTIVE_BOUNDS_FIELD_NUMBER: _ClassVar[int]
    BASE_POSE_FIELD_NUMBER: _ClassVar[int]
    EE_POSE_FIELD_NUMBER: _ClassVar[int]
    GOAL_POSE_FIELD_NUMBER: _ClassVar[int]
    HORIZON_FIELD_NUMBER: _ClassVar[int]
    ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    POSITION_ERROR_FIELD_NUMBER: _ClassVar[int]
    ROTATION_ERROR_FIELD_NUMBER: _ClassVar[int]
    SINGULAR_VALUE_RATIO_FIELD_NUMBER: _ClassVar[int]
    SOLVE_TIME_US_FIELD_NUMBER: _ClassVar[int]
    START_OUTSIDE_BOUNDS_FIELD_NUMBER: _ClassVar[int]
    STATUS_FIELD_NUMBER: _ClassVar[int]
    STEP_FIELD_NUMBER: _ClassVar[int]
    T_FIELD_NUMBER: _ClassVar[int]
    U_FIELD_NUMBER: _ClassVar[int]
    active_bounds: _containers.RepeatedCompositeFieldContainer[ActiveBound]
    base_pose: Pose
    ee_pose: Pose
    goal_pose: Pose
    horizon: int
    iterations: int
    position_error: float
    rotation_error: float
    singular_value_ratio: float
    solve_time_us: float
    start_outside_bounds: _containers.RepeatedCompositeFieldContainer[StateExcess]
    status: StepStatus
    step: int
    t: float
    u: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, step: _Optional[int] = ..., t: _Optional[float] = ..., u: _Optional[_Iterable[float]] = ..., base_pose: _Optional[_Union[Pose, _Mapping]] = ..., ee_pose: _Optional[_Union[Pose, _Mapping]] = ..., goal_pose: _Optional[_Union[Pose, _Mapping]] = ..., position_error: _Optional[float] = ..., rotation_error: _Optional[float] = ..., iterations: _Optional[int] = ..., status: _Optional[_Union[StepStatus, str]] = ..., solve_time_us: _Optional[float] = ..., active_bounds: _Optional[_Iterable[_Union[ActiveBound, _Mapping]]] = ..., start_outside_bounds: _Optional[_Iterable[_Union[StateExcess, _Mapping]]] = ..., horizon: _Optional[int] = ..., singular_value_ratio: _Optional[float] = ...) -> None: ...

class Summary(_message.Message):
    __slots__ = ["bound_violations", "converged_steps", "max_angular_acceleration", "max_angular_jerk", "max_angular_velocity", "max_forward_acceleration", "max_forward_jerk", "max_forward_velocity", "max_horizon", "max_joint_acceleration", "max_joint_jerk", "max_joint_velocity", "max_translation_acceleration", "max_translation_jerk", "max_translation_velocity", "mean_iterations", "mean_solve_us", "median_solve_us", "min_horizon", "p99_solve_us", "replica_id", "steady", "steady_max_base_jerk", "steady_max_joint_jerk", "steady_start", "steady_unconverged_steps", "steps_solved", "wall_time_s", "whole"]
    BOUND_VIOLATIONS_FIELD_NUMBER: _ClassVar[int]
    CONVERGED_STEPS_FIELD_NUMBER: _ClassVar[int]
    MAX_ANGULAR_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    MAX_ANGULAR_JERK_FIELD_NUMBER: _ClassVar[int]
    MAX_ANGULAR_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    MAX_FORWARD_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    MAX_FORWARD_JERK_FIELD_NUMBER: _ClassVar[int]
    MAX_FORWARD_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    MAX_HORIZON_FIELD_NUMBER: _ClassVar[int]
    MAX_JOINT_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    MAX_JOINT_JERK_FIELD_NUMBER: _ClassVar[int]
    MAX_JOINT_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    MAX_TRANSLATION_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    MAX_TRANSLATION_JERK_FIELD_NUMBER: _ClassVar[int]
    MAX_TRANSLATION_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    MEAN_ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    MEAN_SOLVE_US_FIELD_NUMBER: _ClassVar[int]
    MEDIAN_SOLVE_US_FIELD_NUMBER: _ClassVar[int]
    MIN_HORIZON_FIELD_NUMBER: _ClassVar[int]
    P99_SOLVE_US_FIELD_NUMBER: _ClassVar[int]
    REPLICA_ID_FIELD_NUMBER: _ClassVar[int]
    STEADY_FIELD_NUMBER: _ClassVar[int]
    STEADY_MAX_BASE_JERK_FIELD_NUMBER: _ClassVar[int]
    STEADY_MAX_JOINT_JERK_FIELD_NUMBER: _ClassVar[int]
    STEADY_START_FIELD_NUMBER: _ClassVar[int]
    STEADY_UNCONVERGED_STEPS_FIELD_NUMBER: _ClassVar[int]
    STEPS_SOLVED_FIELD_NUMBER: _ClassVar[int]
    WALL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    WHOLE_FIELD_NUMBER: _ClassVar[int]
    bound_violations: int
    converged_steps: int
    max_angular_acceleration: float
    max_angular_jerk: float
    max_angular_velocity: float
    max_forward_acceleration: float
    max_forward_jerk: float
    max_forward_velocity: float
    max_horizon: int
    max_joint_acceleration: float
    max_joint_jerk: float
    max_joint_velocity: float
    max_translation_acceleration: float
    max_translation_jerk: float
    max_translation_velocity: float
    mean_iterations: float
    mean_solve_us: float
    median_solve_us: float
    min_horizon: int
    p99_solve_us: float
    replica_id: str
    steady: MetricsWindow
    steady_max_base_jerk: float
    steady_max_joint_jerk: float
    steady_start: float
    steady_unconverged_steps: int
    steps_solved: int
    wall_time_s: float
    whole: MetricsWindow
    def __init__(self, steps_solved: _Optional[int] = ..., whole: _Optional[_Union[MetricsWindow, _Mapping]] = ..., steady: _Optional[_Union[MetricsWindow, _Mapping]] = ..., steady_start: _Optional[float] = ..., mean_solve_us: _Optional[float] = ..., median_solve_us: _Optional[float] = ..., p99_solve_us: _Optional[float] = ..., mean_iterations: _Optional[float] = ..., converged_steps: _Optional[int] = ..., bound_violations: _Optional[int] = ..., max_forward_velocity: _Optional[float] = ..., max_forward_acceleration: _Optional[float] = ..., max_forward_jerk: _Optional[float] = ..., max_translation_velocity: _Optional[float] = ..., max_translation_acceleration: _Optional[float] = ..., max_translation_jerk: _Optional[float] = ..., max_angular_velocity: _Optional[float] = ..., max_angular_acceleration: _Optional[float] = ..., max_angular_jerk: _Optional[float] = ..., max_joint_velocity: _Optional[float] = ..., max_joint_acceleration: _Optional[float] = ..., max_joint_jerk: _Optional[float] = ..., steady_max_joint_jerk: _Optional[float] = ..., steady_max_base_jerk: _Optional[float] = ..., wall_time_s: _Optional[float] = ..., replica_id: _Optional[str] = ..., steady_unconverged_steps: _Optional[int] = ..., min_horizon: _Optional[int] = ..., max_horizon: _Optional[int] = ...) -> None: ...

class TimedPose(_message.Message):
    __slots__ = ["pose", "t"]
    POSE_FIELD_NUMBER: _ClassVar[int]
    T_FIELD_NUMBER: _ClassVar[int]
    pose: Pose
    t: float
    def __init__(self, t: _Optional[float] = ..., pose: _Optional[_Union[Pose, _Mapping]] = ...) -> None: ...

class TrackGoal(_message.Message):
    __slots__ = ["dt", "goal", "measured", "preview", "t"]
    DT_FIELD_NUMBER: _ClassVar[int]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    MEASURED_FIELD_NUMBER: _ClassVar[int]
    PREVIEW_FIELD_NUMBER: _ClassVar[int]
    T_FIELD_NUMBER: _ClassVar[int]
    dt: float
    goal: Pose
    measured: State
    preview: _containers.RepeatedCompositeFieldContainer[TrackPreview]
    t: float
    def __init__(self, t: _Optional[float] = ..., goal: _Optional[_Union[Pose, _Mapping]] = ..., dt: _Optional[float] = ..., measured: _Optional[_Union[State, _Mapping]] = ..., preview: _Optional[_Iterable[_Union[TrackPreview, _Mapping]]] = ...) -> None: ...

class TrackPreview(_message.Message):
    __slots__ = ["pose", "t"]
    POSE_FIELD_NUMBER: _ClassVar[int]
    T_FIELD_NUMBER: _ClassVar[int]
    pose: Pose
    t: float
    def __init__(self, t: _Optional[float] = ..., pose: _Optional[_Union[Pose, _Mapping]] = ...) -> None: ...

class TrackRequest(_message.Message):
    __slots__ = ["goal", "start"]
    GOAL_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    goal: TrackGoal
    start: TrackStart
    def __init__(self, start: _Optional[_Union[TrackStart, _Mapping]] = ..., goal: _Optional[_Union[TrackGoal, _Mapping]] = ...) -> None: ...

class TrackResponse(_message.Message):
    __slots__ = ["step"]
    STEP_FIELD_NUMBER: _ClassVar[int]
    step: StepResult
    def __init__(self, step: _Optional[_Union[StepResult, _Mapping]] = ...) -> None: ...

class TrackStart(_message.Message):
    __slots__ = ["model", "options", "request_id", "robot_name", "start"]
    MODEL_FIELD_NUMBER: _ClassVar[int]
    OPTIONS_FIELD_NUMBER: _ClassVar[int]
    REQUEST_ID_FIELD_NUMBER: _ClassVar[int]
    ROBOT_NAME_FIELD_NUMBER: _ClassVar[int]
    START_FIELD_NUMBER: _ClassVar[int]
    model: RobotModel
    options: PlannerOptions
    request_id: str
    robot_name: str
    start: State
    def __init__(self, robot_name: _Optional[str] = ..., model: _Optional[_Union[RobotModel, _Mapping]] = ..., options: _Optional[_Union[PlannerOptions, _Mapping]] = ..., start: _Optional[_Union[State, _Mapping]] = ..., request_id: _Optional[str] = ...) -> None: ...

class UrdfImport(_message.Message):
    __slots__ = ["base_kind", "base_link", "base_max_acceleration", "base_velocity", "description", "name", "text", "tip_link"]
    BASE_KIND_FIELD_NUMBER: _ClassVar[int]
    BASE_LINK_FIELD_NUMBER: _ClassVar[int]
    BASE_MAX_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    BASE_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    TEXT_FIELD_NUMBER: _ClassVar[int]
    TIP_LINK_FIELD_NUMBER: _ClassVar[int]
    base_kind: BaseKind
    base_link: str
    base_max_acceleration: _containers.RepeatedScalarFieldContainer[float]
    base_velocity: _containers.RepeatedCompositeFieldContainer[Interval]
    description: str
    name: str
    text: str
    tip_link: str
    def __init__(self, text: _Optional[str] = ..., name: _Optional[str] = ..., base_link: _Optional[str] = ..., tip_link: _Optional[str] = ..., base_kind: _Optional[_Union[BaseKind, str]] = ..., base_velocity: _Optional[_Iterable[_Union[Interval, _Mapping]]] = ..., base_max_acceleration: _Optional[_Iterable[float]] = ..., description: _Optional[str] = ...) -> None: ...

class Variable(_message.Message):
    __slots__ = ["max_acceleration", "name", "position", "velocity"]
    MAX_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    POSITION_FIELD_NUMBER: _ClassVar[int]
    VELOCITY_FIELD_NUMBER: _ClassVar[int]
    max_acceleration: float
    name: str
    position: Interval
    velocity: Interval
    def __init__(self, name: _Optional[str] = ..., position: _Optional[_Union[Interval, _Mapping]] = ..., velocity: _Optional[_Union[Interval, _Mapping]] = ..., max_acceleration: _Optional[float] = ...) -> None: ...

class VariableStats(_message.Message):
    __slots__ = ["max_acceleration", "max_jerk", "max_velocity", "name"]
    MAX_ACCELERATION_FIELD_NUMBER: _ClassVar[int]
    MAX_JERK_FIELD_NUMBER: _ClassVar[int]
    MAX_VELOCITY_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    max_acceleration: float
    max_jerk: float
    max_velocity: float
    name: str
    def __init__(self, name: _Optional[str] = ..., max_velocity: _Optional[float] = ..., max_acceleration: _Optional[float] = ..., max_jerk: _Optional[float] = ...) -> None: ...

class Vector3(_message.Message):
    __slots__ = ["x", "y", "z"]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    z: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class BaseKind(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []

class JointType(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []

class ErrorModel(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []

class Algorithm(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []

class StepStatus(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []

class LimitKind(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = []
