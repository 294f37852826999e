"""Paths of goal poses: the path CSV file (``t,x,y,z,qw,qx,qy,qz``) and the paper's generators.

A path is ``(t, poses)``: ``t`` of shape (N,) in seconds, strictly increasing, and ``poses`` of
shape (N, 7), each row world_T_goal as ``[x, y, z, qw, qx, qy, qz]`` (m; unit Hamilton quaternion,
w first).
"""

from __future__ import annotations

import math
import os
from typing import List, Tuple, Union

import numpy as np

from . import _eigen
from .errors import InvalidArgument, NotFound

__all__ = ["GENERATORS", "PATH_CSV_HEADER", "read_path_csv"]

#: Names of the server's generated paths (the paper's; PAPER.md "Paths").
GENERATORS = ("vertical_helix", "sine", "horizontal_helix")

#: Header row of a path CSV file.
PATH_CSV_HEADER = "t,x,y,z,qw,qx,qy,qz"
_COLUMNS = PATH_CSV_HEADER.split(",")
_QUAT_NORM_TOLERANCE = 1e-3  # core/src/path_csv.cpp kQuatNormTolerance
#: Longest step (s) between two poses of a path (core path::kMaxStepDuration).
_MAX_STEP_DURATION = 60.0


def _number(field: str) -> Tuple[float, str]:
    """Parses like core's reader (std::from_chars): a float literal, no hex, no inf/nan words
    accepted as finite. Returns (value, "") or (nan, why)."""
    f = field
    if f.startswith("+"):
        return math.nan, f"not a number: '{field}'"
    try:
        v = float(f)
    except ValueError:
        return math.nan, f"not a number: '{field}'"
    if f.lower().lstrip("-").startswith(("inf", "nan")) or not math.isfinite(v):
        return math.nan, f"not a finite number: '{field}'"
    return v, ""


def read_path_csv(file: Union[str, "os.PathLike[str]"]) -> Tuple[np.ndarray, np.ndarray]:
    """Reads a path CSV file as the C++ CLI does (``slithers plan --path-file``).

    Format: a header row ``t,x,y,z,qw,qx,qy,qz``, then one pose per row; blank lines and lines
    starting with ``#`` are skipped; fields may be padded with spaces. Times must strictly
    increase, at most 60 s apart (a step's longest duration); each quaternion must have unit norm
    within 1e-3 and is normalised. The quaternions
    returned are the ones the C++ client sends for the file (read through a rotation matrix), so
    that a plan of the file is the CLI's plan bit for bit.

    Returns:
        ``(t, poses)`` with shapes (N,) and (N, 7).

    Raises:
        NotFound: the file cannot be opened.
        InvalidArgument: a malformed file; the message names the file and line.
    """
    name = os.fspath(file)
    try:
        with open(name, "r", encoding="utf-8", newline="") as f:
            lines = f.read().split("\n")
    except OSError:
        raise NotFound(f"cannot open path file '{name}'") from None
    ts: List[float] = []
    poses: List[List[float]] = []
    have_header = False
    previous_line = 0
    for line_no, raw in enumerate(lines, start=1):
        record = raw
        if line_no == 1 and record.startswith("\ufeff"):
            record = record[1:]
        record = record.strip(" \t\r\n")
        if not record or record.startswith("#"):
            continue
        fields = [x.strip(" \t\r\n") for x in record.split(",")]
        if not have_header:
            if fields != _COLUMNS:
                if not _number(fields[0])[1]:
                    raise InvalidArgument(f"{name}:{line_no}: missing header row: expected '{PATH_CSV_HEADER}' "
                                          "before the data")
                raise InvalidArgument(f"{name}:{line_no}: bad header: expected '{PATH_CSV_HEADER}', got '{record}'")
            have_header = True
            continue
        if len(fields) != len(_COLUMNS):
            raise InvalidArgument(f"{name}:{line_no}: expected {len(_COLUMNS)} columns ({PATH_CSV_HEADER}), "
                                  f"got {len(fields)}")
        v: List[float] = []
        for c, field in enumerate(fields):
            x, why = _number(field)
            if why:
                raise InvalidArgument(f"{name}:{line_no}: column {c + 1} ({_COLUMNS[c]}): {why}")
            v.append(x)
        if ts and not v[0] > ts[-1]:
            raise InvalidArgument(f"{name}:{line_no}: t = {v[0]} is not greater than the previous t = {ts[-1]} "
                                  f"(line {previous_line}): times must strictly increase")
        if ts and not v[0] - ts[-1] <= _MAX_STEP_DURATION:
            raise InvalidArgument(f"{name}:{line_no}: t = {v[0]} is {v[0] - ts[-1]} s after the previous "
                                  f"t = {ts[-1]} (line {previous_line}): a step lasts at most "
                                  f"{_MAX_STEP_DURATION:g} s")
        q = (v[4], v[5], v[6], v[7])
        n = _eigen.norm(q)
        if not abs(n - 1.0) <= _QUAT_NORM_TOLERANCE:
            raise InvalidArgument(f"{name}:{line_no}: quaternion (qw,qx,qy,qz) = ({v[4]}, {v[5]}, {v[6]}, {v[7]}) "
                                  f"has norm {n}, expected 1 within {_QUAT_NORM_TOLERANCE}")
        ts.append(v[0])
        poses.append([v[1], v[2], v[3], *_eigen.path_file_quaternion(q)])
        previous_line = line_no
    if not have_header:
        raise InvalidArgument(f"{name}: empty file: expected the header row '{PATH_CSV_HEADER}' and at least one pose")
    if not ts:
        raise InvalidArgument(f"{name}: no poses after the header row")
    return np.array(ts, dtype=float), np.array(poses, dtype=float).reshape(len(ts), 7)
