"""The synthetic capture stands on the preview's documented neutral face and on SPEC §9: its
points are the preview's, its moves agree with the preview's table and the retargeting's."""

from __future__ import annotations

import numpy as np
import pytest

from laughsynth.capture.points import DEFINITION_BY_FAP
from laughsynth.synthetic.face_markers import (
    FACE_DISTANCES_M,
    MOVES,
    NEUTRAL_POINTS,
    face_marker_trajectories,
    make_marker_corpus,
)

preview_face = pytest.importorskip("laughsynth.preview.face")

#: Feature point -> the preview's point at the same place.
PREVIEW_POINT = {
    "2.1": "chin", "2.2": "in_top_mid", "2.3": "in_bot_mid", "2.4": "in_corner_l",
    "2.5": "in_corner_r", "2.6": "in_top_l", "2.7": "in_top_r", "2.8": "in_bot_l",
    "2.9": "in_bot_r", "8.1": "out_top_mid", "8.2": "out_bot_mid", "8.3": "out_corner_l",
    "8.4": "out_corner_r", "8.5": "out_top_l", "8.6": "out_top_r", "8.7": "out_bot_l",
    "8.8": "out_bot_r", "3.1": "l_lid_top", "3.2": "r_lid_top", "3.3": "l_lid_bot",
    "3.4": "r_lid_bot", "3.7": "l_eye_out", "3.8": "r_eye_in", "3.11": "l_eye_in",
    "3.12": "r_eye_out", "4.1": "l_brow_i", "4.2": "r_brow_i", "4.3": "l_brow_m",
    "4.4": "r_brow_m", "4.5": "l_brow_o", "4.6": "r_brow_o", "5.3": "l_cheek",
    "5.4": "r_cheek", "9.3": "nose_tip",
}


def test_the_feature_points_sit_where_the_preview_draws_them():
    model = preview_face.face_model()
    for point, name in PREVIEW_POINT.items():
        np.testing.assert_allclose(NEUTRAL_POINTS[point], model.neutral[model.index(name)],
                                   atol=1e-12, err_msg=point)
    for unit, metres in FACE_DISTANCES_M.items():
        assert model.face.fapu[unit] == pytest.approx(metres / 1024)


def test_every_move_agrees_with_the_preview_and_with_the_retargeting():
    preview = {(fap, point): (np.array(direction), unit)
               for fap, point, direction, unit, weight in preview_face.FAP_MOVES if weight == 1}
    for fap, (point, direction, unit) in MOVES.items():
        definition = DEFINITION_BY_FAP[fap]
        assert definition.point == point and definition.unit == unit, fap
        axis = np.zeros(3)
        axis[definition.axis] = definition.sign
        np.testing.assert_array_equal(axis, direction, err_msg=str(fap))
        if point in PREVIEW_POINT and (fap, PREVIEW_POINT[point]) in preview:
            seen, seen_unit = preview[(fap, PREVIEW_POINT[point])]
            np.testing.assert_array_equal(seen, direction, err_msg=str(fap))
            assert seen_unit == unit
        elif fap not in (16, 17, 39, 40):  # the preview pushes all lip points; puffs 5.1's
            raise AssertionError(f"FAP {fap} not in the preview's table")


def test_head_down_brings_the_nose_down_in_the_lab():
    ids = [48, 49, 50]
    for fap in (48, 49, 50):
        values = np.zeros((2, 3))
        values[1, ids.index(fap)] = 10000.0
        capture = face_marker_trajectories(ids, values, 25.0, noise_m=0.0, sway_m=0.0,
                                           short_gap_rate_hz=0.0, facing_deg=0.0)
        nose, top = capture.markers.index("FP9.3"), capture.markers.index("HEAD1")
        moved = capture.markers.positions[1] - capture.markers.positions[0]
        # facing the lab's +x with +z up, the character's left is the lab's +y
        if fap == 48:
            assert moved[nose, 2] < 0
        elif fap == 49:
            assert moved[nose, 1] > 0
        else:
            assert moved[top, 1] < 0  # positive roll tilts the head to the character's right


def test_noise_and_gaps_as_asked():
    values = np.zeros((250, 1))
    capture = face_marker_trajectories([3], values, 25.0, capture_fps=100.0, noise_m=1e-3,
                                       sway_m=0.0, short_gap_rate_hz=3.0, n_long_gaps=2,
                                       seed=3)
    positions = capture.markers.positions
    assert positions.shape == (1000, len(NEUTRAL_POINTS) + 4, 3)
    still = positions - np.nanmean(positions, axis=0)
    assert np.nanstd(still) == pytest.approx(1e-3, rel=0.05)
    long = [g for g in capture.gaps if g[2] > 10]
    assert len(long) == 2 and all(not g[0].startswith("HEAD") for g in long)
    for marker, start, length in capture.gaps:
        assert np.isnan(positions[start:start + length,
                                  capture.markers.index(marker)]).all()


@pytest.mark.slow
def test_the_marker_corpus_refuses_a_stale_one(tmp_path):
    (tmp_path / "laugh999_x.c3d").write_bytes(b"")
    with pytest.raises(Exception, match="other laugh files"):
        make_marker_corpus(tmp_path, n=1)
