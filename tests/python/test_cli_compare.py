"""A plan through Python equals the same plan through the C++ CLI, bit for bit.

`PlanResult.to_csv` is compared with `slithers plan --csv`: the same header and every field the
same text, except the solve_time_us column (wall time of each step's solve, which differs from run
to run). Any column the C++ writer adds shows up here as a difference until to_csv has it too.
"""

from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np
import pytest

import slithers
from conftest import run_cli


def solve_time_column(header: str) -> int:
    cols = header.split(",")
    assert "solve_time_us" in cols, header
    return cols.index("solve_time_us")


def without_solve_times(text: str) -> List[List[str]]:
    lines = text.split("\n")
    assert lines[-1] == "", "the file ends with a newline"
    col = solve_time_column(lines[0])
    rows = [line.split(",") for line in lines[:-1]]
    for r in rows[1:]:
        assert len(r) == len(rows[0])
        float(r[col])
        r[col] = "*"
    return rows


def assert_same_csv(cli_file: Path, py_file: Path) -> None:
    cli = cli_file.read_bytes().decode()
    py = py_file.read_bytes().decode()
    a, b = without_solve_times(cli), without_solve_times(py)
    assert a[0] == b[0], f"headers differ:\n  CLI    {','.join(a[0])}\n  Python {','.join(b[0])}"
    assert len(a) == len(b), f"{len(a) - 1} CLI rows, {len(b) - 1} Python rows"
    for k, (ra, rb) in enumerate(zip(a, b)):
        if ra != rb:
            diffs = [f"{a[0][c]}: CLI {x} Python {y}" for c, (x, y) in enumerate(zip(ra, rb)) if x != y]
            pytest.fail(f"row {k} differs: " + "; ".join(diffs[:8]), pytrace=False)


def cli_plan(server, out: Path, *args: str) -> None:
    r = run_cli("--server", server.target, "plan", "--robot", *args, "--csv", str(out), "-q")
    assert r.returncode == 0, f"slithers plan exited {r.returncode}:\n{r.stdout}\n{r.stderr}"


@pytest.mark.parametrize("robot,path", [("husky_ur5e", "sine"), ("holonomic_ur5e", "vertical_helix")])
def test_generated_path_csv_equals_cli(server, tmp_path: Path, robot: str, path: str) -> None:
    cli_csv, py_csv = tmp_path / "cli.csv", tmp_path / "py.csv"
    cli_plan(server, cli_csv, robot, "--path", path)
    with slithers.Client(server.target) as c:
        r = c.plan(robot, path)
    r.to_csv(py_csv)
    assert len(r) == 200
    assert_same_csv(cli_csv, py_csv)
    assert r.csv() == py_csv.read_text()


def test_start_outside_bounds_csv_equals_cli(server, tmp_path: Path) -> None:
    # A start state outside the bounds (shoulder beyond its limit, base faster than allowed) fills
    # the start_outside column of the first step.
    start = [4.0, 0.0, 7.0, -1.0, 1.0, 0.0, 0.5, 0.0]
    cli_csv, py_csv = tmp_path / "cli.csv", tmp_path / "py.csv"
    cli_plan(server, cli_csv, "husky_ur5e", "--path", "sine", "--duration", "3", "--start-u",
             ",".join(repr(x) for x in start))
    with slithers.Client(server.target) as c:
        r = c.plan("husky_ur5e", "sine", duration=3.0, start=start)
    r.to_csv(py_csv)
    assert r.steps[0].start_outside_bounds
    assert_same_csv(cli_csv, py_csv)


def test_path_file_csv_equals_cli(server, tmp_path: Path) -> None:
    # Quaternions unit only to ~1e-9 and of both signs, then arbitrary orientations (large angles
    # take the other branch of the matrix -> quaternion conversion) and rotations by pi (w = 0:
    # the sign rule of the writer): both sides normalise and send the same poses, and print the
    # same canonical quaternions.
    rng = np.random.default_rng(14)
    rows = [slithers.PATH_CSV_HEADER]
    for k in range(60):
        t = 0.1 * k
        if k < 30:
            q = np.array([1.0, 0.05 * np.sin(t), 0.05 * np.cos(t), 0.02]) * (1 if k % 2 else -1)
        elif k % 10 == 5:
            q = np.array([0.0, *rng.standard_normal(3)])
        else:
            q = rng.standard_normal(4)
        q = q / np.linalg.norm(q) * (1 + 1e-9 * rng.standard_normal())
        rows.append(",".join("%.12g" % x for x in [t, 1.0 + 0.1 * t, 0.2 * np.sin(t), 0.6, *q]))
    path_file = tmp_path / "path.csv"
    path_file.write_text("\n".join(rows) + "\n")
    cli_csv, py_csv = tmp_path / "cli.csv", tmp_path / "py.csv"
    cli_plan(server, cli_csv, "husky_ur5e", "--path-file", str(path_file))
    with slithers.Client(server.target) as c:
        c.plan("husky_ur5e", path_file).to_csv(py_csv)
    assert_same_csv(cli_csv, py_csv)


def test_csv_header_matches_core_schema() -> None:
    cols = slithers.trajectory_columns(["omega", "v", "j1"])
    assert cols[:9] == ["step", "t", "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"]
    assert cols[9:12] == ["omega", "v", "j1"]
    assert cols[12:26] == [f"{p}_{s}" for p in ("ee", "goal") for s in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    assert cols[26:] == ["pos_err_m", "rot_err_rad", "solve_time_us", "iterations", "status", "active_bounds",
                         "start_outside", "singular_value_ratio"]
