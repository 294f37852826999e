#!/usr/bin/env python3
"""Generates the Python gRPC/Protobuf stubs of the `slithers` package from proto/.

Uses the system `protoc` (Debian protobuf-compiler) and `grpc_python_plugin` (Debian
protobuf-compiler-grpc); Debian's python3-grpc-tools bundles a protoc too old for proto3
`optional` fields. The stubs are checked in so that the package works from the source tree and
installs offline without a compiler; tests/python/test_package.py runs this script with --check and
fails when they differ from what the proto generates.

    client/python/tools/generate_stubs.py            # regenerate in place
    client/python/tools/generate_stubs.py --check    # exit 1 if a checked-in stub is stale

Outputs (relative to client/python/slithers/):
    v1/planner_pb2.py, v1/planner_pb2.pyi, v1/planner_pb2_grpc.py   from slithers/v1/planner.proto
    _health_pb2.py, _health_pb2.pyi                                 from grpc/health/v1/health.proto
The planner stubs keep protoc's own layout (module slithers.v1.planner_pb2), so the generated
`from slithers.v1 import planner_pb2` import works unchanged. The health messages are moved out
of `grpc.health.v1` (which would shadow the grpc package); their service stub is written by hand
in slithers/client.py.
"""

from __future__ import annotations

import argparse
import difflib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parent / "slithers"
REPO = HERE.parent.parent.parent
PROTO_ROOT = REPO / "proto"

# (generated file relative to the protoc output dir, destination relative to PACKAGE)
OUTPUTS = [
    ("slithers/v1/planner_pb2.py", "v1/planner_pb2.py"),
    ("slithers/v1/planner_pb2.pyi", "v1/planner_pb2.pyi"),
    ("slithers/v1/planner_pb2_grpc.py", "v1/planner_pb2_grpc.py"),
    ("grpc/health/v1/health_pb2.py", "_health_pb2.py"),
    ("grpc/health/v1/health_pb2.pyi", "_health_pb2.pyi"),
]


def find_tool(name: str, env: str) -> str:
    path = os.environ.get(env) or shutil.which(name)
    if not path:
        sys.exit(f"generate_stubs: {name} not found (Debian package "
                 f"{'protobuf-compiler' if name == 'protoc' else 'protobuf-compiler-grpc'}; "
                 f"or set {env})")
    return path


def generate(out_dir: Path, proto_root: Path) -> None:
    """Runs protoc on the protos into out_dir (protoc's layout)."""
    protoc = find_tool("protoc", "SLITHERS_PROTOC")
    plugin = find_tool("grpc_python_plugin", "SLITHERS_GRPC_PYTHON_PLUGIN")
    base = [protoc, f"--proto_path={proto_root}", f"--python_out={out_dir}", f"--pyi_out={out_dir}"]
    subprocess.run(base + [f"--grpc_python_out={out_dir}", f"--plugin=protoc-gen-grpc_python={plugin}",
                           str(proto_root / "slithers/v1/planner.proto")], check=True)
    subprocess.run(base + [str(proto_root / "grpc/health/v1/health.proto")], check=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="compare with the checked-in stubs instead of writing them; exit 1 when stale")
    ap.add_argument("--proto-root", type=Path, default=PROTO_ROOT, help="directory holding slithers/ and grpc/")
    ap.add_argument("--package", type=Path, default=PACKAGE, help="the slithers package directory to write or check")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="slithers-stubs-") as tmp:
        generate(Path(tmp), args.proto_root)
        stale = []
        for src, dst in OUTPUTS:
            new = (Path(tmp) / src).read_text()
            target = args.package / dst
            old = target.read_text() if target.exists() else None
            if old == new:
                continue
            if args.check:
                stale.append(dst)
                diff = difflib.unified_diff((old or "").splitlines(True), new.splitlines(True),
                                            f"checked-in {dst}", f"generated {dst}", n=1)
                sys.stdout.writelines(list(diff)[:60])
            else:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(new)
                print(f"generate_stubs: wrote {target}")
        if stale:
            print(f"\ngenerate_stubs: stale stubs: {', '.join(stale)}; run client/python/tools/generate_stubs.py",
                  file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
