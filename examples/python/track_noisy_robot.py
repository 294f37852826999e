#!/usr/bin/env python3
"""A closed Track loop fed by a simulated robot whose measured state is noisy.

Each cycle the "robot" executes the planned step, and what it reports back (the measured state
given to the next step) is the plan plus noise: Gaussian joint and base-velocity noise, and a
small drift of the base pose. The planner starts every step from that measurement.

    PYTHONPATH=client/python examples/python/track_noisy_robot.py --server localhost:50051

The goals are the paper's sine path (the goal poses of a quick Plan); any source of goal poses
works the same way.
"""

from __future__ import annotations

import argparse
import math
import os

import numpy as np

import slithers


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


class NoisyRobot:
    """Reports the commanded state with measurement noise. A noisy value may lie outside its
    bounds (a base at its speed limit, a joint at its stop): the server accepts it, plans the
    next step back inside and says so in the step's start_outside_bounds."""

    def __init__(self, seed: int, sigma_u: float, sigma_xy: float, sigma_yaw: float) -> None:
        self.rng = np.random.default_rng(seed)
        self.sigma_u, self.sigma_xy, self.sigma_yaw = sigma_u, sigma_xy, sigma_yaw

    def measure(self, step: slithers.Step) -> slithers.State:
        u = step.u + self.rng.normal(0.0, self.sigma_u, step.u.shape)
        pose = step.base_pose.copy()
        pose[:2] += self.rng.normal(0.0, self.sigma_xy, 2)
        yaw = self.rng.normal(0.0, self.sigma_yaw)
        q = quat_mul(np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]), pose[3:])
        pose[3:] = q / np.linalg.norm(q)
        return slithers.State(u=u, base_pose=pose)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--server", default=os.environ.get("SLITHERS_SERVER", "localhost:50051"))
    ap.add_argument("--robot", default="husky_ur5e")
    ap.add_argument("--duration", type=float, default=10.0, help="length of the path (s)")
    ap.add_argument("--noise", type=float, default=0.002, help="joint/base-velocity noise sigma (rad, rad/s, m/s)")
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--tls-ca", help="PEM CA bundle (turns TLS on)")
    ap.add_argument("--token-file", help="bearer token file")
    args = ap.parse_args()

    with slithers.Client(args.server, ca=args.tls_ca, token_file=args.token_file) as client:
        goals = client.plan(args.robot, "sine", duration=args.duration)
        robot = NoisyRobot(args.seed, args.noise, 0.001, 0.001)
        errors, outside = [], 0
        with client.track(args.robot, dt=0.1) as session:
            measured = None
            for t, goal in zip(goals.t, goals.goal_poses):
                step = session.step(t, goal, measured=measured)
                errors.append(step.position_error)
                outside += bool(step.start_outside_bounds)
                measured = robot.measure(step)  # what the robot reports after executing the step
                if step.step % 10 == 0:
                    print(f"t = {t:5.2f} s  position error {step.position_error * 1e3:7.3f} mm  {step.status}")
            replica = session.replica
    e = np.array(errors)
    print(f"tracked {len(e)} steps on replica {replica}: position RMSE {math.sqrt(np.mean(e ** 2)) * 1e3:.3f} mm, "
          f"max {e.max() * 1e3:.3f} mm (noise sigma {args.noise}); {outside} steps started outside the bounds")


if __name__ == "__main__":
    main()
