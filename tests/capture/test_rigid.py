"""Kabsch and the Euler angles: rotations built by hand."""

from __future__ import annotations

import numpy as np
import pytest

from laughsynth.capture.rigid import euler_zyx, kabsch


def rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


REFERENCE = np.array([[0.0, 0.09, 0.1], [0.0, 0.046, 0.10], [0.068, 0.045, 0.05],
                      [-0.068, 0.045, 0.05]])


def test_kabsch_recovers_a_rotation_and_translation_also_with_a_marker_hidden():
    rotations = [rz(0.1) @ ry(-0.3) @ rx(0.2), rx(-0.4), np.eye(3)]
    shift = np.array([0.3, -0.2, 1.2])
    current = np.stack([REFERENCE @ r.T + shift for r in rotations])
    current[1, 2] = np.nan
    rotation, c_ref, c_cur, residual = kabsch(REFERENCE, current)
    for k, r in enumerate(rotations):
        np.testing.assert_allclose(rotation[k], r, atol=1e-12)
    np.testing.assert_allclose(residual, 0.0, atol=1e-12)
    mapped = np.einsum("ij,mj->mi", rotation[0], REFERENCE - c_ref[0]) + c_cur[0]
    np.testing.assert_allclose(mapped, current[0], atol=1e-12)


def test_too_few_or_collinear_markers_give_no_rotation():
    line = np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.1, 0.0, 0.0]])
    rotation, *_ = kabsch(line, line[None])
    assert np.isnan(rotation).all()
    two = REFERENCE[None].copy()
    two[0, :2] = np.nan
    rotation, *_ = kabsch(REFERENCE, two)
    assert np.isnan(rotation).all()


def test_a_mirror_image_is_fitted_by_a_rotation_not_a_reflection():
    mirrored = REFERENCE * np.array([-1.0, 1.0, 1.0])
    rotation, *_ = kabsch(REFERENCE, mirrored[None])
    assert np.linalg.det(rotation[0]) == pytest.approx(1.0)


@pytest.mark.parametrize("pitch, yaw, roll", [(0.2, -0.3, 0.1), (-0.5, 0.4, -0.7), (0, 0, 0)])
def test_euler_angles_of_rz_ry_rx(pitch, yaw, roll):
    np.testing.assert_allclose(euler_zyx(rz(roll) @ ry(yaw) @ rx(pitch)), [pitch, yaw, roll],
                               atol=1e-12)


def test_spec_signs_positive_pitch_looks_down_yaw_turns_left_roll_tilts_right():
    forward, up = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    assert (rx(0.1) @ forward)[1] < 0          # head down: the gaze drops
    assert (ry(0.1) @ forward)[0] > 0          # turn left: the gaze goes to +X, the left
    assert (rz(0.1) @ up)[0] < 0               # positive roll: the top of the head to the right
