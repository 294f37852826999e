"""Every RPC of slithers.v1 through the Python package, against a real slithers-server."""

from __future__ import annotations

import json
from pathlib import Path

import grpc
import numpy as np
import pytest

import slithers
from conftest import wait_until

TOY_URDF = """<robot name="toy">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="3" effort="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tip"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="3" effort="1"/></joint>
</robot>
"""


def test_robots_lists_the_builtins(client: slithers.Client) -> None:
    robots = {r.name: r for r in client.robots()}
    assert {"husky_ur5e", "holonomic_ur5e"} <= set(robots)
    husky = robots["husky_ur5e"]
    assert husky.builtin and husky.base_kind == "differential_drive"
    assert (husky.num_variables, husky.num_joints) == (8, 6)
    assert [r.name for r in client.robots()] == sorted(robots)
    assert client.last_replica  # x-slithers-replica


def test_get_robot_is_the_model_file_form(client: slithers.Client) -> None:
    m = client.get_robot("husky_ur5e")
    assert m["name"] == "husky_ur5e"
    assert m["base_kind"] == "BASE_KIND_DIFFERENTIAL_DRIVE"
    assert len(m["variables"]) == 8 and len(m["joints"]) == 6
    assert set(m["home"]) == {"position", "orientation"}


def test_put_get_delete_round_trip(client: slithers.Client, tmp_path: Path) -> None:
    model = client.get_robot("husky_ur5e")
    model["name"] = "py_copy"
    model["description"] = "a copy made by test_client.py"
    r = client.put_robot(model)
    assert r.created and r.model["name"] == "py_copy"
    assert client.get_robot("py_copy") == r.model
    # JSON text replaces it ...
    model["description"] = "as JSON text"
    r = client.put_robot(json.dumps(model))
    assert not r.created and client.get_robot("py_copy")["description"] == "as JSON text"
    # ... and so does a file, by str and by Path.
    model["description"] = "from a file"
    f = tmp_path / "py_copy.json"
    f.write_text(json.dumps(model, indent=2))
    assert not client.put_robot(str(f)).created
    assert not client.put_robot(f).created
    assert client.get_robot("py_copy")["description"] == "from a file"
    assert "py_copy" in [x.name for x in client.robots()]
    client.delete_robot("py_copy")
    assert "py_copy" not in [x.name for x in client.robots()]
    with pytest.raises(slithers.NotFound):
        client.get_robot("py_copy")


def test_import_urdf_text_and_file(client: slithers.Client, tmp_path: Path) -> None:
    r = client.import_urdf(TOY_URDF, name="py_toy", base_kind="holonomic",
                           base_velocity=[(-1.0, 1.0), (-0.5, 0.5), (-0.5, 0.5)], base_max_acceleration=[2.0, 1.0, 1.0],
                           description="toy arm on a holonomic base")
    assert r.created
    m = r.model
    assert m["name"] == "py_toy" and m["base_kind"] == "BASE_KIND_HOLONOMIC"
    assert len(m["variables"]) == 6 and [v["name"] for v in m["variables"]][3:] == ["j1", "j2", "j3"]
    f = tmp_path / "toy.urdf"
    f.write_text(TOY_URDF)
    r = client.import_urdf(f, name="py_toy", tip_link="l2")
    assert not r.created and len(r.model["joints"]) == 2
    client.delete_robot("py_toy")


def test_health(client: slithers.Client) -> None:
    assert client.health() == "SERVING"
    assert client.health("slithers.v1.PlannerService") == "SERVING"
    with pytest.raises(slithers.NotFound):
        client.health("no.such.Service")


def check_result(r: slithers.PlanResult, n: int, nv: int) -> None:
    assert len(r) == n
    assert r.t.shape == (n,) and r.u.shape == (n, nv)
    for a in (r.base_poses, r.ee_poses, r.goal_poses):
        assert a.shape == (n, 7)
        assert np.allclose(np.linalg.norm(a[:, 3:], axis=1), 1.0)
    assert r.position_error.shape == r.rotation_error.shape == r.status.shape == (n,)
    assert set(r.status) <= {"converged", "best_effort", "max_iterations", "failed"}
    assert r.summary.steps_solved == n and r.summary.whole.steps == n
    assert len(r.summary.whole.variables) == nv
    assert r.replica and r.summary.replica_id == r.replica


# Plans of the same goals through another route (a path through arrays or a CSV, a quaternion for
# a matrix) differ by round-off in their input. A best-effort step (its goal out of reach this
# step) ends at the penalty iteration's stationarity test (Newton decrease <= 1e-8 of phi,
# newton_solver.cpp), so round-off moves it by up to ~1e-6, and the steps after it start from that
# history: the plans agree to 1e-6 (measured: <= 5e-7), not to the 1e-9 of a converged step alone.
def assert_same_plan(a, ref) -> None:
    assert a.u.shape == ref.u.shape
    diff = np.abs(a.u - ref.u).max()
    assert diff <= 1e-6, diff
    assert np.allclose(a.ee_poses, ref.ee_poses, rtol=0, atol=1e-6)


def test_plan_generator(client: slithers.Client) -> None:
    r = client.plan("husky_ur5e", "sine", duration=5.0)
    check_result(r, 50, 8)
    assert r.variable_names == [v["name"] for v in client.get_robot("husky_ur5e")["variables"]]
    assert np.array_equal(r.t, np.arange(50) * 0.1)
    assert r.summary.max_forward_velocity is not None and r.summary.max_translation_velocity is None
    assert r.summary.steady_start == 2.0 and r.summary.steady.steps == 30
    assert r.summary.whole.position_rmse == np.sqrt(np.mean(r.position_error ** 2)) or np.isclose(
        r.summary.whole.position_rmse, np.sqrt(np.mean(r.position_error ** 2)), rtol=1e-12)
    assert np.array_equal(r.goal_poses, np.array([s.goal_pose for s in r.steps]))


def test_plan_arrays_and_csv_file(client: slithers.Client, tmp_path: Path) -> None:
    ref = client.plan("husky_ur5e", "vertical_helix", duration=3.0, dt=0.1)
    # The generated goals as an explicit path give the same plan.
    r = client.plan("husky_ur5e", (ref.t, ref.goal_poses), dt=0.1)
    check_result(r, 30, 8)
    # (step durations come from differences of the times here: equal to the generator's dt to ~1e-16)
    assert_same_plan(r, ref)
    # A path CSV file, read like the CLI reads it.
    f = tmp_path / "path.csv"
    rows = ["# a comment", slithers.PATH_CSV_HEADER]
    rows += [",".join("%.17g" % x for x in [t, *p]) for t, p in zip(ref.t, ref.goal_poses)]
    f.write_text("\n".join(rows) + "\n")
    t, poses = slithers.read_path_csv(f)
    assert t.shape == (30,) and poses.shape == (30, 7)
    r2 = client.plan("husky_ur5e", str(f))
    check_result(r2, 30, 8)
    assert_same_plan(r2, ref)


def test_path_csv_reader_accepts_and_rejects_as_the_cli_does(tmp_path: Path) -> None:
    f = tmp_path / "path.csv"
    # A quaternion within the CLI's 1e-3 of unit norm is normalised (1e-6 was stricter than the CLI).
    f.write_text(slithers.PATH_CSV_HEADER + "\n0,1,0,0,1.0005,0,0,0\n0.1,1,0,0,1,0,0,0\n")
    t, poses = slithers.read_path_csv(f)
    assert np.array_equal(poses[0], poses[1])
    # At most 60 s between poses (path::kMaxStepDuration); a difference that overflows too.
    for text, why in [("1,0,0,0,1,0,0,0\n61.5,0,0,0,1,0,0,0\n",
                       ":3: t = 61.5 is 60.5 s after the previous t = 1.0 (line 2): a step lasts at most 60 s"),
                      ("-1e308,0,0,0,1,0,0,0\n1e308,0,0,0,1,0,0,0\n", ":3: t = 1e+308 is inf s after")]:
        f.write_text(slithers.PATH_CSV_HEADER + "\n" + text)
        with pytest.raises(slithers.InvalidArgument) as e:
            slithers.read_path_csv(f)
        assert why in str(e.value), str(e.value)


def test_plan_inline_model_start_and_options(client: slithers.Client) -> None:
    model = client.get_robot("husky_ur5e")
    model["name"] = "inline_husky"
    start = slithers.State(u=[0.0, 0.0, 0.1, -1.0, 1.0, 0.0, 0.5, 0.0])
    r = client.plan(model, "horizontal_helix", duration=2.0, start=start, lambda_e=25.0,
                    lambda_j=0.002, algorithm="newton", error_model="geodesic", tolerance=1e-8,
                    max_iterations=100, steady_start=1.0, steps_per_message=1)
    check_result(r, 20, 8)
    assert r.summary.steady_start == 1.0
    # The same with the start as a mapping and as bare u.
    r2 = client.plan(model, "horizontal_helix", duration=2.0, start={"u": start.u}, lambda_e=25.0,
                     lambda_j=0.002, tolerance=1e-8, max_iterations=100, steady_start=1.0)
    assert np.array_equal(r.u, r2.u)
    r3 = client.plan(model, "horizontal_helix", duration=2.0, start=list(start.u),
                     lambda_e=[25.0] * 6, lambda_j=0.002, tolerance=1e-8, max_iterations=100,
                     steady_start=1.0)
    assert np.array_equal(r.u, r3.u)
    # The hosted built-in plans the same to rounding (its home rotation is a matrix in core, a
    # quaternion in the model message: not the same bits). On the horizontal helix: the sine takes
    # the Husky UR5e onto its wrist singularity (wrist_2 = 0), where the 6x6 system of a step's
    # SQP direction is singular to rounding and whether a step converges or ends best-effort,
    # and on which wrist branch, turns on the last bits (there the two plans came 1.3e-6 rad,
    # then 1.04 rad and 2 pi apart with round-off changes in the solver). Off the singularity
    # both plans are the same optimum to ~1e-9 (core/src/sqp_common.hpp, the base's curvature).
    r4 = client.plan("husky_ur5e", "horizontal_helix", duration=2.0, start=start, lambda_e=25.0,
                     lambda_j=0.002, tolerance=1e-8, max_iterations=100, steady_start=1.0)
    assert_same_plan(r4, r)


def test_plan_stream_yields_steps_then_summary(client: slithers.Client) -> None:
    stream = client.plan_stream("holonomic_ur5e", "horizontal_helix", duration=2.0)
    assert len(stream.variable_names) == 9
    steps = []
    for s in stream:
        assert stream.summary is None
        steps.append(s)
    assert [s.step for s in steps] == list(range(20))
    assert stream.summary is not None and stream.summary.steps_solved == 20
    assert steps[0].u.shape == (9,) and isinstance(steps[0].message.solve_time_us, float)


def test_plan_stream_cancelled_by_break(start_server) -> None:
    # One plan slot: the next plan is admitted only once the cancelled call has been released.
    srv = start_server("--max-concurrent-plans", "1")
    with slithers.Client(srv.target) as c:
        n = 0
        for step in c.plan_stream("husky_ur5e", "sine", duration=3000.0, steps_per_message=1):
            n += 1
            if n == 3:
                break  # the stream object is released here, which cancels the call
        assert n == 3

        def admitted():
            try:
                return c.plan("husky_ur5e", "sine", duration=1.0)
            except slithers.ResourceExhausted:
                return None

        r = wait_until(admitted, "a plan admitted after the cancelled one")
        assert len(r) == 10
        # Explicit cancel and the context manager do the same.
        stream = c.plan_stream("husky_ur5e", "sine", duration=3000.0, steps_per_message=1)
        next(stream)
        stream.cancel()
        assert list(stream) == []
        assert len(wait_until(admitted, "a plan admitted after cancel()")) == 10
        with c.plan_stream("husky_ur5e", "sine", duration=3000.0) as s:
            next(s)
        assert len(wait_until(admitted, "a plan admitted after the with block")) == 10


def test_steps_short_of_their_goal_carry_the_singular_value_ratio(client: slithers.Client) -> None:
    # The sine's start transient: best-effort steps, each with the ratio of its Jacobian's
    # singular values; every converged step without one (and its CSV cell empty).
    r = client.plan("husky_ur5e", "sine", duration=2.0)
    short = [s for s in r.steps if s.status != "converged"]
    assert short, "the start transient has steps that do not converge"
    for s in r.steps:
        if s.status == "converged":
            assert s.singular_value_ratio is None
        else:
            assert s.singular_value_ratio is not None and 0.0 <= s.singular_value_ratio <= 1.0
    rows = r.csv().splitlines()
    assert rows[0].endswith(",singular_value_ratio")
    assert all(row.endswith(",") == (s.status == "converged") for row, s in zip(rows[1:], r.steps))


def test_track_session(client: slithers.Client) -> None:
    ref = client.plan("husky_ur5e", "sine", duration=2.0)
    with client.track("husky_ur5e", dt=0.1) as session:
        steps = [session.step(t, pose) for t, pose in zip(ref.t, ref.goal_poses)]
        assert session.replica
    # Open loop, the Track steps are the Plan's.
    assert [s.step for s in steps] == list(range(20))
    assert np.allclose(np.array([s.u for s in steps]), ref.u, rtol=0, atol=1e-9)
    # Closed loop: a measured state moves the next step's start.
    with client.track("husky_ur5e", start=ref.u[0]) as session:
        a = session.step(0.1, ref.goal_poses[1], dt=0.1)
        moved = a.base_pose + np.array([0.01, -0.01, 0, 0, 0, 0, 0])  # the base drifted 1 cm
        measured = slithers.State(u=a.u, base_pose=moved)
        b = session.step(0.2, ref.goal_poses[2], measured=measured)
        assert b.step == 1 and not np.array_equal(b.u, ref.u[2])
        assert not b.start_outside_bounds
        # A measured state outside the bounds is accepted and reported.
        fast = slithers.State(u=np.concatenate([[50.0], b.u[1:]]), base_pose=b.base_pose)
        c = session.step(0.3, ref.goal_poses[3], measured=fast)
        assert [(x.variable, x.kind) for x in c.start_outside_bounds] == [(0, "velocity")]
        assert c.start_outside_bounds[0].amount > 0
    session.close()  # closing twice is fine
    with pytest.raises(slithers.Error):
        session.step(0.3, ref.goal_poses[3])


def test_lookahead_plan_and_track_with_previews(client: slithers.Client) -> None:
    n = 5
    greedy = client.plan("holonomic_ur5e", "vertical_helix", duration=2.0)
    assert list(greedy.horizon) == [1] * 20
    # An explicit path, so that Plan and Track read the same quaternions.
    ref = client.plan("holonomic_ur5e", (greedy.t, greedy.goal_poses), dt=0.1, lookahead=n)
    # The horizon shrinks over the last goals of the path.
    assert list(ref.horizon) == [min(n, 20 - i) for i in range(20)]
    assert (ref.summary.min_horizon, ref.summary.max_horizon) == (1, n)
    assert (greedy.summary.min_horizon, greedy.summary.max_horizon) == (1, 1)
    assert np.abs(ref.u - greedy.u).max() > 1e-3
    # Track with the next n - 1 goals of that path as each goal's preview plans what Plan plans,
    # bit for bit (the path as sent: a step's goal_pose is the server's re-encoding of it).
    t, goals = greedy.t, greedy.goal_poses
    with client.track("holonomic_ur5e", dt=0.1, lookahead=n) as session:
        steps = [session.step(t[i], goals[i], preview=[(t[j], goals[j]) for j in range(i + 1, min(20, i + n))])
                 for i in range(20)]
    assert [s.horizon for s in steps] == list(ref.horizon)
    assert np.array_equal(np.array([s.u for s in steps]), ref.u)
    # Bad values name the field.
    for bad in (0, 101):
        with pytest.raises(slithers.InvalidArgument) as e:
            client.plan("holonomic_ur5e", "sine", duration=1.0, lookahead=bad)
        assert "options.lookahead" in e.value.message
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("holonomic_ur5e", "sine", duration=1.0, lookahead=3, algorithm="slsqp")
    assert "options.lookahead: lookahead 3 needs algorithm newton" in e.value.message
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("holonomic_ur5e", "sine", duration=1.0, lookahead=2.5)
    assert "lookahead" in e.value.message
    session = client.track("holonomic_ur5e", lookahead=n)
    with pytest.raises(slithers.InvalidArgument) as e:
        session.step(1.0, ref.goal_poses[0], preview=[(0.5, ref.goal_poses[1])])  # before the goal
    assert "goal[0].preview[0].t: must be after goal[0].t" in e.value.message
    session.close()


def test_singularity_margin_keeps_the_wrist_off_its_singularity(client: slithers.Client) -> None:
    # The holonomic sine's default plan sits on the UR5e's wrist singularity (wrist_2 = 0).
    def lowest_wrist_2(**options) -> float:
        r = client.plan("holonomic_ur5e", "sine", duration=5.0, **options)
        wrist_2 = r.variable_names.index("wrist_2")
        return float(np.abs(r.u[r.t >= 2.0, wrist_2]).min())

    assert lowest_wrist_2() < 0.05
    assert lowest_wrist_2(singularity_weight=1000.0, singularity_margin=0.1) >= 0.05
    with client.track("holonomic_ur5e", singularity_weight=1000.0) as session:
        assert session.step(0.0, [1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0]).u.shape == (9,)
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("holonomic_ur5e", "sine", duration=1.0, singularity_weight=-1.0)
    assert "options.singularity_weight: must be finite and >= 0, got -1" in e.value.message
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("holonomic_ur5e", "sine", duration=1.0, singularity_margin=float("inf"))
    assert "options.singularity_margin" in e.value.message


# ----- errors: each status the service uses maps onto its class -----

def test_errors_not_found(client: slithers.Client) -> None:
    with pytest.raises(slithers.NotFound) as e:
        client.get_robot("nobody")
    assert "nobody" in str(e.value) and e.value.code == grpc.StatusCode.NOT_FOUND
    with pytest.raises(slithers.NotFound):
        client.plan("nobody", "sine")
    with pytest.raises(slithers.NotFound):
        client.delete_robot("nobody")
    with pytest.raises(slithers.NotFound):
        client.plan("husky_ur5e", "/no/such/path.csv")


def test_errors_invalid_argument_names_the_field(client: slithers.Client) -> None:
    t = np.array([0.0, 0.1])
    poses = np.array([[1, 0, 0.5, 1, 0, 0, 0], [1, 0, 0.5, 0.5, 0, 0, 0]], dtype=float)
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("husky_ur5e", (t, poses))
    assert "path.poses.poses[1].pose.orientation" in e.value.message
    assert isinstance(e.value, slithers.Error) and e.value.replica
    with pytest.raises(slithers.InvalidArgument) as e:
        client.plan("husky_ur5e", "sine", dt=-1.0)
    assert "dt" in e.value.message
    with pytest.raises(slithers.InvalidArgument):
        client.put_robot({"name": "bad/name", "base_kind": "BASE_KIND_FIXED"})
    with pytest.raises(slithers.InvalidArgument):
        client.import_urdf("<robot name='x'><link name='a'/>", name="broken")
    # Local checks raise the same class, before any call.
    with pytest.raises(slithers.InvalidArgument):
        client.plan("husky_ur5e", (t, poses[:, :6]))
    with pytest.raises(slithers.InvalidArgument):
        client.plan("husky_ur5e", "sine", lambda_v=[1.0, 2.0])
    with pytest.raises(slithers.InvalidArgument):
        client.put_robot({"no_such_field": 1})


def test_errors_failed_precondition(client: slithers.Client) -> None:
    with pytest.raises(slithers.FailedPrecondition):
        client.delete_robot("husky_ur5e")
    model = client.get_robot("husky_ur5e")
    with pytest.raises(slithers.FailedPrecondition):
        client.put_robot(model)


def test_errors_track(client: slithers.Client) -> None:
    with pytest.raises(slithers.NotFound):
        client.track("nobody")
    session = client.track("husky_ur5e")
    session.step(0.1, [1, 0, 0.5, 1, 0, 0, 0])
    with pytest.raises(slithers.InvalidArgument) as e:
        session.step(0.05, [1, 0, 0.5, 1, 0, 0, 0])  # time goes back
    assert "t" in e.value.message


def test_errors_resource_exhausted_and_deadline(start_server) -> None:
    srv = start_server("--max-path-length", "100")
    with slithers.Client(srv.target) as c:
        with pytest.raises(slithers.ResourceExhausted):
            c.plan("husky_ur5e", "sine", duration=20.0)
        assert len(c.plan("husky_ur5e", "sine", duration=10.0)) == 100
        with pytest.raises(slithers.DeadlineExceeded):
            c.plan("husky_ur5e", "sine", duration=10.0, timeout=1e-4)


def test_errors_unavailable(start_server) -> None:
    srv = start_server()
    target = srv.target
    srv.stop()
    with slithers.Client(target, timeout=10.0) as c:
        with pytest.raises(slithers.Unavailable):
            c.robots()
        with pytest.raises(slithers.Unavailable):
            c.plan(dict(MINIMAL_FIXED), "sine")


def test_error_classes() -> None:
    for code in grpc.StatusCode:
        if code == grpc.StatusCode.OK:
            continue
        cls = slithers.error_class(code)
        assert issubclass(cls, slithers.Error) and cls.code == code
    assert len({slithers.error_class(c) for c in grpc.StatusCode if c != grpc.StatusCode.OK}) == 16


MINIMAL_FIXED = {
    "name": "one_joint", "base_kind": "BASE_KIND_FIXED",
    "variables": [{"name": "j", "position": {"lower": -3, "upper": 3}, "velocity": {"lower": -2, "upper": 2}}],
    "joints": [{"type": "JOINT_TYPE_REVOLUTE", "screw": {"omega": {"z": 1}, "v": {}}}],
    "home": {"position": {"x": 1}, "orientation": {"w": 1}},
}


def test_help_is_useful() -> None:
    for obj in (slithers.Client, slithers.Client.plan, slithers.Client.plan_stream, slithers.Client.track,
                slithers.TrackSession.step, slithers.PlanResult, slithers.PlanResult.to_csv, slithers.Summary,
                slithers.Error, slithers.read_path_csv):
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert "(N, 7)" in slithers.Client.plan.__doc__


def test_not_found_stays_not_found_with_3000_hosted_models(start_server, tmp_path: Path) -> None:
    """grpcio with default settings refuses metadata over 8 KiB: a NOT_FOUND that listed every
    hosted model reached it as RESOURCE_EXHAUSTED. The message is bounded and lists nothing."""
    models = tmp_path / "many"
    models.mkdir()
    with slithers.Client(start_server().target) as c:
        husky = c.get_robot("husky_ur5e")
    for i in range(3000):
        m = dict(husky, name=f"site_robot_{i:04}")
        (models / f"site_robot_{i:04}.json").write_text(json.dumps(m))
    server = start_server("--model-dir", str(models), "--max-models", "4000", "--max-repository-bytes", "1073741824")
    channel = grpc.insecure_channel(server.target)  # every option at grpcio's default
    try:
        from slithers.v1 import planner_pb2, planner_pb2_grpc

        stub = planner_pb2_grpc.PlannerServiceStub(channel)
        assert len(stub.ListRobots(planner_pb2.ListRobotsRequest(), timeout=60).robots) >= 3000
        with pytest.raises(grpc.RpcError) as e:
            stub.GetRobot(planner_pb2.GetRobotRequest(name="ghost"), timeout=60)
        assert e.value.code() == grpc.StatusCode.NOT_FOUND, e.value.details()
        assert len(e.value.details().encode()) <= 512
        assert "site_robot_" not in e.value.details()
    finally:
        channel.close()
    with slithers.Client(server.target) as c, pytest.raises(slithers.NotFound) as nf:
        c.plan("ghost", "sine")
    assert "site_robot_" not in str(nf.value)
