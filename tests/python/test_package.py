"""The package itself: stubs up to date with proto/, offline install into a venv, the examples."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import SOURCE_DIR

PACKAGE_DIR = SOURCE_DIR / "client" / "python"


def test_stubs_match_the_proto() -> None:
    """The checked-in stubs are what protoc + grpc_python_plugin make of proto/ now."""
    r = subprocess.run([sys.executable, str(PACKAGE_DIR / "tools" / "generate_stubs.py"), "--check"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"stale stubs (run client/python/tools/generate_stubs.py):\n{r.stdout}\n{r.stderr}"


def test_offline_install_into_a_venv(tmp_path: Path) -> None:
    """python3 -m venv --system-site-packages v && v/bin/python -m pip install --no-build-isolation
    ./client/python, with no index at all (offline)."""
    venv = tmp_path / "v"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    # A copy of the source, so that the build's egg-info/build dirs never land in the repository.
    src = tmp_path / "src"
    subprocess.run(["cp", "-r", str(PACKAGE_DIR), str(src)], check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PIP_INDEX_URL")}
    env["PIP_NO_INDEX"] = "1"
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-build-isolation", "--no-index", "--quiet",
                        "--disable-pip-version-check", str(src)], capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, f"pip install failed:\n{r.stdout}\n{r.stderr}"
    probe = ("import slithers, slithers.v1.planner_pb2 as p, pathlib; "
             "print(slithers.__version__, pathlib.Path(slithers.__file__).parent); "
             "assert p.StepResult.DESCRIPTOR.full_name == 'slithers.v1.StepResult'")
    r = subprocess.run([str(py), "-c", probe], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    version, where = r.stdout.split()
    assert version == "0.1.0"
    assert Path(where).is_relative_to(venv), f"imported from {where}, not the venv"
    assert (Path(where) / "py.typed").exists() and (Path(where) / "v1" / "planner_pb2.pyi").exists()


def run_example(name: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(PACKAGE_DIR)
    env["MPLBACKEND"] = "Agg"
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / name), *args], capture_output=True,
                       text=True, env=env, timeout=600)
    assert r.returncode == 0, f"{name} exited {r.returncode}:\n{r.stdout}\n{r.stderr}"
    return r


def test_example_plan_sine_plot(server, tmp_path: Path) -> None:
    png = tmp_path / "sine.png"
    r = run_example("plan_sine_plot.py", "--server", server.target, "--output", str(png))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "position RMSE" in r.stdout


def test_example_track_noisy_robot(server) -> None:
    r = run_example("track_noisy_robot.py", "--server", server.target, "--duration", "3")
    assert "30 steps" in r.stdout
