#!/usr/bin/env python3
"""Plans the paper's sine path and plots the tracking error and the joints (PNG, matplotlib).

    PYTHONPATH=client/python examples/python/plan_sine_plot.py --server localhost:50051 --output sine.png

Needs a running slithers-server and Debian's python3-matplotlib.
"""

from __future__ import annotations

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import slithers  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--server", default=os.environ.get("SLITHERS_SERVER", "localhost:50051"))
    ap.add_argument("--robot", default="husky_ur5e")
    ap.add_argument("--duration", type=float, default=20.0, help="length of the path (s)")
    ap.add_argument("--output", default="sine.png", help="PNG file to write")
    ap.add_argument("--tls-ca", help="PEM CA bundle (turns TLS on)")
    ap.add_argument("--token-file", help="bearer token file")
    args = ap.parse_args()

    with slithers.Client(args.server, ca=args.tls_ca, token_file=args.token_file) as client:
        r = client.plan(args.robot, "sine", duration=args.duration)
        n_joints = len(client.get_robot(args.robot).get("joints", []))

    s = r.summary
    print(f"planned {len(r)} steps of the sine path for {args.robot} on replica {r.replica}")
    print(f"position RMSE {s.whole.position_rmse * 1e3:.3f} mm, rotation RMSE {s.whole.rotation_rmse:.2e} rad, "
          f"{s.converged_steps} of {s.steps_solved} steps converged, mean solve {s.mean_solve_us:.0f} us")

    n_base = len(r.variable_names) - n_joints  # base variables come first, then one per joint
    fig, (ax_err, ax_base, ax_q) = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax_err.plot(r.t, r.position_error * 1e3, label="position error (mm)")
    ax_err.set_ylabel("mm")
    ax_err.set_yscale("symlog", linthresh=1e-6)  # the start transient is ~10^8 times the steady error
    ax_rot = ax_err.twinx()
    ax_rot.plot(r.t, r.rotation_error, color="tab:red", label="rotation error (rad)")
    ax_rot.set_ylabel("rad")
    ax_rot.set_yscale("symlog", linthresh=1e-9)
    ax_err.set_title(f"{args.robot}, sine path: tracking error")
    ax_err.legend(loc="upper left")
    ax_rot.legend(loc="upper right")
    for i in range(n_base):
        ax_base.plot(r.t, r.u[:, i], label=r.variable_names[i])
    ax_base.set_ylabel("base (rad/s, m/s)")
    ax_base.legend(loc="upper right", fontsize="small")
    for i in range(n_base, len(r.variable_names)):
        ax_q.plot(r.t, r.u[:, i], label=r.variable_names[i])
    ax_q.set_ylabel("joints (rad)")
    ax_q.set_xlabel("t (s)")
    ax_q.legend(loc="upper right", fontsize="small", ncol=2)
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    print(f"plot: {args.output}")


if __name__ == "__main__":
    main()
