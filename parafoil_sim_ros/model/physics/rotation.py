"""Attitude kinematics with unit quaternions (scalar first).

``q_b2n = [w, x, y, z]`` rotates body (FRD) vectors into the earth frame (NED):
``v_ned = C_b2n(q_b2n) @ v_frd``. Quaternions have no gimbal lock, unlike the seed's
Euler angles (Gunasinghe et al. 2017 note the singularity at pitch = +-90 deg); Euler
angles are produced only as outputs.

Formulas: Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed.,
eqs. 1.8-13 (DCM from quaternion) and 1.8-15 (quaternion kinematics).
"""
import math

import numpy as np

from ..compiled import compiled


@compiled
def dcm_rows(q_b2n):
    """Direction-cosine matrix C_b2n of a unit quaternion (4,), as a tuple of its three rows: the
    compiled step's form, which lives on the stack (Stevens & Lewis eq. 1.8-13)."""
    w, x, y, z = q_b2n[0], q_b2n[1], q_b2n[2], q_b2n[3]
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
            (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
            (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)))


@compiled
def dcm_body_to_ned(q_b2n):
    """C_b2n as an array, shape (3, 3) (dcm_rows)."""
    return np.array(dcm_rows(q_b2n))


@compiled
def quaternion_rate(q_b2n, omega_b2n_frd):
    """dq/dt = 0.5 * q (x) [0, omega], a 4-tuple [1/s] (Stevens & Lewis eq. 1.8-15)."""
    w, x, y, z = q_b2n[0], q_b2n[1], q_b2n[2], q_b2n[3]
    p, q, r = omega_b2n_frd[0], omega_b2n_frd[1], omega_b2n_frd[2]
    return (0.5 * (-x * p - y * q - z * r), 0.5 * (w * p + y * r - z * q), 0.5 * (w * q - x * r + z * p),
            0.5 * (w * r + x * q - y * p))


@compiled
def quaternion_from_euler(roll_rad, pitch_rad, yaw_rad):
    """Unit quaternion for the aerospace 3-2-1 sequence (yaw about down, then pitch, then roll)."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])


@compiled
def euler_angles(q_b2n):
    """(roll, pitch, yaw) [rad] of the 3-2-1 sequence of a unit quaternion (4,); pitch is clipped at
    +-pi/2, never NaN."""
    w, x, y, z = q_b2n[0], q_b2n[1], q_b2n[2], q_b2n[3]
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    return roll, pitch, heading_of(q_b2n)


def euler_from_quaternion(q_b2n):
    """(roll, pitch, yaw) [rad] of any sequence of four numbers (euler_angles)."""
    return euler_angles(np.asarray(q_b2n, dtype=float))


@compiled
def heading_of(q_b2n):
    """NED yaw [rad] of a unit quaternion, shape (4,) (the Euler yaw, without forming the other two)."""
    w, x, y, z = q_b2n[0], q_b2n[1], q_b2n[2], q_b2n[3]
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def heading_rad(q_b2n):
    """NED yaw [rad] of a unit quaternion (heading_of, for any sequence of four numbers)."""
    return heading_of(np.asarray(q_b2n, dtype=float))


@compiled
def point_down_m(x, r_from_cg_m):
    """NED down coordinate [m] of the body point r_from_cg_m (FRD) of state x (row 3 of C_b2n)."""
    w, qx, qy, qz = x[3], x[4], x[5], x[6]
    return (x[2] + 2.0 * (qx * qz - w * qy) * r_from_cg_m[0] + 2.0 * (qy * qz + w * qx) * r_from_cg_m[1]
            + (1.0 - 2.0 * (qx * qx + qy * qy)) * r_from_cg_m[2])


@compiled
def quaternion_product(a, b):
    """Hamilton product a (x) b of two quaternions, shape (4,)."""
    aw, ax, ay, az = a[0], a[1], a[2], a[3]
    bw, bx, by, bz = b[0], b[1], b[2], b[3]
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def quaternion_multiply(a, b):
    """quaternion_product of any two sequences of four numbers."""
    return quaternion_product(np.asarray(a, dtype=float), np.asarray(b, dtype=float))


# Three-vectors in the compiled step are tuples, which live on the stack: an array would be a heap
# allocation each (a step made 343 of them, a third or more of its time; docs/benchmarks.md). The
# helpers take tuples or arrays alike and keep numpy's order of operations element by element, so
# results are the same floats as the array arithmetic they replace.


@compiled
def add(a, b):
    """a + b of 3-vectors, a tuple."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@compiled
def sub(a, b):
    """a - b of 3-vectors, a tuple."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@compiled
def scale(s, a):
    """s a of a scalar and a 3-vector, a tuple."""
    return (s * a[0], s * a[1], s * a[2])


@compiled
def cross(a, b):
    """a x b of 3-vectors, a tuple."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@compiled
def matvec(a, v):
    """a @ v of a 3x3 matrix (rows of a tuple or an array) and a 3-vector, a tuple; each row's sum
    is taken in order from 0.0, as a loop accumulating into zeros does."""
    return (0.0 + a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
            0.0 + a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
            0.0 + a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2])


@compiled
def matvec_transposed(a, v):
    """a.T @ v of a 3x3 matrix and a 3-vector, a tuple, e.g. C_b2n' v_ned = v_frd."""
    return (0.0 + a[0][0] * v[0] + a[1][0] * v[1] + a[2][0] * v[2],
            0.0 + a[0][1] * v[0] + a[1][1] * v[1] + a[2][1] * v[2],
            0.0 + a[0][2] * v[0] + a[1][2] * v[1] + a[2][2] * v[2])


@compiled
def dot(a, b):
    """a . b of two vectors of one length (tuples or arrays), summed in order from 0.0. Compiled code
    here calls no BLAS: numba's BLAS is scipy's, whose import was a quarter of every tool's start-up."""
    total = 0.0
    for i in range(len(a)):
        total += a[i] * b[i]
    return total


@compiled
def matvec_into(out, start, a, v):
    """out[start + i] = (a @ v)[i] for a small dense matrix a (n, m) and a vector v (m,), each row
    summed in order from 0.0."""
    for i in range(a.shape[0]):
        total = 0.0
        for j in range(a.shape[1]):
            total += a[i, j] * v[j]
        out[start + i] = total
