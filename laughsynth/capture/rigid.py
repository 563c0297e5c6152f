"""Rigid head motion: the Kabsch (orthogonal Procrustes) rotation per frame, and its angles.

For each frame, the rotation R and the centroids that best map the neutral positions ``a_i`` of
the head markers seen in that frame onto their positions ``b_i`` (least squares,
``b_i - c_b ~ R (a_i - c_a)``): with ``H = sum (a_i - c_a)(b_i - c_b)^T = U S V^T``,
``R = V diag(1, 1, det(V U^T)) U^T`` (the last sign keeps R a rotation, never a reflection).
Kabsch, *Acta Cryst.* A32 (1976) 922; A34 (1978) 827.
"""

from __future__ import annotations

import numpy as np

#: Three head markers closer than this to one line (the second singular value of their centred
#: positions, metres) give no rotation about that line.
MIN_SPREAD_M = 0.005


def kabsch(reference: np.ndarray, current: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rigid motion of ``reference`` onto ``current``, frame by frame.

    Parameters
    ----------
    reference : ndarray, shape (n_markers, 3)
        Neutral positions (metres); a NaN row is left out of every frame's fit.
    current : ndarray, shape (n_frames, n_markers, 3)
        Positions per frame; NaN where a marker is not seen (left out of that frame's fit).

    Returns
    -------
    rotation : ndarray, shape (n_frames, 3, 3)
        ``current - c_cur ~ rotation @ (reference - c_ref)``; NaN where fewer than 3 markers are
        seen or they lie on a line.
    c_ref, c_cur : ndarray, shape (n_frames, 3)
        The centroids of the seen markers, neutral and current.
    residual : ndarray, shape (n_frames,)
        RMS distance of the seen markers from the fitted motion, metres (rigidity check).
    """
    reference = np.asarray(reference, dtype=float)
    seen = ~np.isnan(current).any(axis=2) & ~np.isnan(reference).any(axis=1)[None, :]
    weight = seen.astype(float)[:, :, None]
    count = weight[:, :, 0].sum(axis=1)
    safe = np.maximum(count, 1.0)[:, None]
    cur = np.where(seen[:, :, None], current, 0.0)
    ref = np.where(seen[:, :, None], reference[None], 0.0)
    c_cur = cur.sum(axis=1) / safe
    c_ref = ref.sum(axis=1) / safe
    a = (ref - c_ref[:, None]) * weight
    b = (cur - c_cur[:, None]) * weight
    cov = np.einsum("fmi,fmj->fij", a, b)
    u, _, vt = np.linalg.svd(cov)
    v = np.transpose(vt, (0, 2, 1))
    det = np.linalg.det(v @ np.transpose(u, (0, 2, 1)))
    fix = np.ones((len(det), 3))
    fix[:, 2] = np.sign(det) + (det == 0)
    rotation = (v * fix[:, None, :]) @ np.transpose(u, (0, 2, 1))
    spread = np.linalg.svd(a, compute_uv=False)[:, 1] if a.shape[1] >= 2 else np.zeros(len(a))
    bad = (count < 3) | (spread < MIN_SPREAD_M)
    fitted = np.einsum("fij,fmj->fmi", rotation, a)
    error = np.where(seen, np.linalg.norm(fitted - b, axis=2), 0.0)
    residual = np.sqrt((error**2).sum(axis=1) / safe[:, 0])
    rotation[bad] = np.nan
    residual[bad] = np.nan
    return rotation, c_ref, c_cur, residual


def euler_zyx(rotation: np.ndarray) -> np.ndarray:
    """Angles (pitch about X, yaw about Y, roll about Z; radians) of ``R = Rz Ry Rx``.

    Parameters
    ----------
    rotation : ndarray, shape (..., 3, 3)
        Rotations in the head frame's axes (+X left, +Y up, +Z forward).

    Returns
    -------
    ndarray, shape (..., 3)
        (pitch, yaw, roll): with SPEC §9's signs, positive pitch turns the face down, positive
        yaw to the character's left, positive roll tilts the head to the right.
    """
    r = np.asarray(rotation, dtype=float)
    pitch = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    yaw = np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([pitch, yaw, roll], axis=-1)
