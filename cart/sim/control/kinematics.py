"""Analytic 3-DoF leg kinematics, vectorised over the four legs (and any leading batch).

Foot positions are foot-sphere centres in the trunk frame. A leg is abad (about x) at
``hip``, then a planar thigh/shank chain in a plane ``lateral`` metres to the side.
Arrays are (..., 4, 3): one robot (4, 3) or a batch of robots (N, 4, 3).
"""

from __future__ import annotations

import numpy as np

from cart.sim.robot import LegKinematics

_EPS = 1e-6


def inverse_kinematics(kin: LegKinematics, feet: np.ndarray) -> np.ndarray:
    """Joint angles (..., 4, 3) that put each foot at ``feet`` (..., 4, 3); unreachable ones clamp."""
    rel = feet - kin.hip
    x, y, z = rel[..., 0], rel[..., 1], rel[..., 2]
    d = kin.lateral
    planar = -np.sqrt(np.maximum(y * y + z * z - d * d, _EPS))
    q_abad = np.arctan2(z, y) - np.arctan2(planar, d)
    u, w = -x, -planar  # backward and downward coordinates in the leg plane
    l1, l2 = kin.l1, kin.l2
    # maximum/minimum rather than np.clip: its wrapper dominates on 4-element arrays.
    dist2 = np.minimum(np.maximum(u * u + w * w, (l1 - l2) ** 2 + 1e-4), (l1 + l2) ** 2 * 0.9995)
    cos_knee = np.minimum(np.maximum((dist2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0), 1.0)
    th3 = kin.knee_sign * np.arccos(cos_knee)
    th2 = np.arctan2(u, w) - np.arctan2(l2 * np.sin(th3), l1 + l2 * np.cos(th3))
    out = np.empty(feet.shape)
    out[..., 0] = q_abad
    out[..., 1] = th2 - kin.beta1
    out[..., 2] = th3 - (kin.beta2 - kin.beta1)
    return out


def forward_kinematics(kin: LegKinematics, q: np.ndarray) -> np.ndarray:
    """Foot positions (..., 4, 3) in the trunk frame for joint angles ``q`` (..., 4, 3)."""
    xs, zs, _, _ = _planar(kin, q)
    c, s = np.cos(q[..., 0]), np.sin(q[..., 0])
    d = kin.lateral
    return kin.hip + np.stack([xs, d * c - zs * s, d * s + zs * c], axis=-1)


def _planar(kin: LegKinematics, q: np.ndarray):
    th2 = q[..., 1] + kin.beta1
    th23 = q[..., 1] + q[..., 2] + kin.beta2
    s2, c2, s23, c23 = np.sin(th2), np.cos(th2), np.sin(th23), np.cos(th23)
    xs = -(kin.l1 * s2 + kin.l2 * s23)
    zs = -(kin.l1 * c2 + kin.l2 * c23)
    return xs, zs, s23, c23


def jacobian_transpose_times(kin: LegKinematics, q: np.ndarray, force: np.ndarray) -> np.ndarray:
    """J(q)^T f per leg: joint torques (..., 4, 3) equivalent to foot forces ``force`` (..., 4, 3)."""
    xs, zs, s23, c23 = _planar(kin, q)
    c, s = np.cos(q[..., 0]), np.sin(q[..., 0])
    d = kin.lateral
    fx, fy, fz = force[..., 0], force[..., 1], force[..., 2]
    out = np.empty(force.shape)
    # Columns of J: d/dq_abad = (0, -d s - zs c, d c - zs s); d/dq_hip = Rx (zs, 0, -xs);
    # d/dq_knee = Rx (-l2 c23, 0, l2 s23), where Rx (a, 0, b) = (a, -b s, b c).
    out[..., 0] = fy * (-d * s - zs * c) + fz * (d * c - zs * s)
    out[..., 1] = fx * zs + (-xs) * (-fy * s + fz * c)
    out[..., 2] = fx * (-kin.l2 * c23) + kin.l2 * s23 * (-fy * s + fz * c)
    return out
