"""Quaternion <-> rotation matrix exactly as the C++ side computes them (Eigen 3.4).

The C++ CLI's trajectory CSV goes through core types: the client turns each received quaternion
into a rotation matrix (``lie::SE3(q, t)``: ``q.normalized().toRotationMatrix()``) and the writer
prints ``canonical_quaternion(R)`` (``Eigen::Quaterniond(R)``, normalised, w >= 0). To write the
same bytes, these functions repeat Eigen's operations in the same order on IEEE doubles:

- ``squaredNorm`` of the coefficients (x, y, z, w) is reduced with SSE2 packets of two:
  ``(x*x + z*z) + (y*y + w*w)``;
- ``normalized()`` divides each coefficient by ``sqrt(squaredNorm)``;
- ``trace()`` of a 3x3 (an unrolled scalar reduction, halves first) is ``m00 + (m11 + m22)``;
- ``toRotationMatrix()`` and the matrix -> quaternion conversion (Shoemake) are
  Eigen/src/Geometry/Quaternion.h's formulas, term by term.

Quaternions here are tuples (w, x, y, z); matrices are row-major 3x3 tuples of tuples.
"""

from __future__ import annotations

import math
from typing import Sequence, Tuple

Quat = Tuple[float, float, float, float]
Mat3 = Tuple[Tuple[float, float, float], Tuple[float, float, float], Tuple[float, float, float]]


def squared_norm(q: Quat) -> float:
    """Eigen's vectorised squaredNorm of the coefficient vector (x, y, z, w)."""
    w, x, y, z = q
    return (x * x + z * z) + (y * y + w * w)


def norm(q: Quat) -> float:
    """Eigen's ``q.norm()``: sqrt of squared_norm."""
    return math.sqrt(squared_norm(q))


def normalized(q: Quat) -> Quat:
    """Eigen's ``q.normalized()`` / ``q.normalize()``: each coefficient divided by the norm."""
    z = squared_norm(q)
    if not z > 0.0:
        return q
    n = math.sqrt(z)
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def to_rotation_matrix(q: Quat) -> Mat3:
    """Eigen's ``QuaternionBase::toRotationMatrix`` (q assumed unit)."""
    w, x, y, z = q
    tx = 2.0 * x
    ty = 2.0 * y
    tz = 2.0 * z
    twx = tx * w
    twy = ty * w
    twz = tz * w
    txx = tx * x
    txy = ty * x
    txz = tz * x
    tyy = ty * y
    tyz = tz * y
    tzz = tz * z
    return ((1.0 - (tyy + tzz), txy - twz, txz + twy),
            (txy + twz, 1.0 - (txx + tzz), tyz - twx),
            (txz - twy, tyz + twx, 1.0 - (txx + tyy)))


def from_rotation_matrix(m: Mat3) -> Quat:
    """Eigen's ``Quaterniond(const Matrix3d&)`` (Shoemake's algorithm), not normalised."""
    t = m[0][0] + (m[1][1] + m[2][2])  # trace(): Eigen's unrolled reduction splits 3 as 1 + 2
    if t > 0.0:
        t = math.sqrt(t + 1.0)
        w = 0.5 * t
        t = 0.5 / t
        return (w, (m[2][1] - m[1][2]) * t, (m[0][2] - m[2][0]) * t, (m[1][0] - m[0][1]) * t)
    i = 0
    if m[1][1] > m[0][0]:
        i = 1
    if m[2][2] > m[i][i]:
        i = 2
    j = (i + 1) % 3
    k = (j + 1) % 3
    t = math.sqrt(m[i][i] - m[j][j] - m[k][k] + 1.0)
    v = [0.0, 0.0, 0.0]
    v[i] = 0.5 * t
    t = 0.5 / t
    w = (m[k][j] - m[j][k]) * t
    v[j] = (m[j][i] + m[i][j]) * t
    v[k] = (m[k][i] + m[i][k]) * t
    return (w, v[0], v[1], v[2])


def canonical_quaternion(m: Mat3) -> Quat:
    """core/src/trajectory_csv.cpp ``canonical_quaternion``: unit, w >= 0; at w = 0 exactly the
    first non-zero of x, y, z is made positive; -0 becomes +0."""
    q = normalized(from_rotation_matrix(m))
    flip = q[0] < 0.0
    if q[0] == 0.0:
        for c in q[1:]:
            if c != 0.0:
                flip = c < 0.0
                break
    if flip:
        q = (-q[0], -q[1], -q[2], -q[3])
    return (q[0] + 0.0, q[1] + 0.0, q[2] + 0.0, q[3] + 0.0)


def csv_quaternion(q: Sequence[float]) -> Quat:
    """The quaternion the C++ CLI prints for a received quaternion q = (w, x, y, z): the trip
    through ``lie::SE3(q, t)`` and ``canonical_quaternion``."""
    return canonical_quaternion(to_rotation_matrix(normalized((float(q[0]), float(q[1]), float(q[2]), float(q[3])))))


def path_file_quaternion(q: Sequence[float]) -> Quat:
    """The quaternion the C++ client sends for a path-file row q = (w, x, y, z): the path reader
    divides by ``q.norm()`` and stores the rotation matrix; ``convert::to_proto`` sends
    ``Quaterniond(R).normalized()``."""
    w, x, y, z = (float(c) for c in q)
    n = norm((w, x, y, z))
    unit = (w / n, x / n, y / n, z / n)
    return normalized(from_rotation_matrix(to_rotation_matrix(unit)))
