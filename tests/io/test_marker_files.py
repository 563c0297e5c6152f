"""Marker trajectory readers: C3D, TRC, CSV/TSV, written by hand (or by the c3d package) with
known positions, units, rates and gaps."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from laughsynth.errors import InputError
from laughsynth.io import markers as mk
from laughsynth.io.markers import MarkerTrajectories, read_markers, write_markers

c3d = pytest.importorskip("c3d")


def test_csv_in_mm_with_time_stamps_reads_metres_and_the_rate(tmp_path):
    path = tmp_path / "take.csv"
    path.write_text("time,CHIN_x,CHIN_y,CHIN_z,L MOUTH:X,L MOUTH:Y,L MOUTH:Z\n"
                    "0.00,10,20,30,1,2,3\n"
                    "0.01,11,21,31,,,\n"
                    "0.02,12,22,32,0,0,0\n"
                    "0.03,13,23,33,nan,5,6\n")
    m = read_markers(path)
    assert m.names == ("CHIN", "L MOUTH")
    assert m.fps == pytest.approx(100.0)
    assert m.units == "mm"
    np.testing.assert_allclose(m.positions[:, 0], [[0.010, 0.020, 0.030], [0.011, 0.021, 0.031],
                                                   [0.012, 0.022, 0.032], [0.013, 0.023, 0.033]])
    np.testing.assert_allclose(m.positions[0, 1], [0.001, 0.002, 0.003])
    # an empty cell, (0, 0, 0) and one NaN coordinate are all gaps of the whole marker
    assert np.isnan(m.positions[1:, 1]).all()
    assert m.visible()[:, 1].tolist() == [True, False, False, False]


def test_csv_units_and_fps_comment_lines_and_semicolons(tmp_path):
    path = tmp_path / "take.txt"
    path.write_text("# exported by hand\n# units: m\n# fps: 50\nframe;A.x;A.y;A.z\n"
                    "7;0.5;0.25;1\n8;0.5;0.25;2\n")
    m = read_markers(path)
    assert m.fps == 50.0 and m.units == "m"
    np.testing.assert_allclose(m.positions[:, 0, 2], [1.0, 2.0])


def test_tsv_with_frame_and_time_columns_and_a_dropped_frame(tmp_path):
    path = tmp_path / "take.tsv"
    rows = ["Frame\tTime\tP_x\tP_y\tP_z"]
    for frame in (1, 2, 4, 5):  # frame 3 was not written: a gap
        rows.append(f"{frame}\t{(frame - 1) / 200:.3f}\t{frame}\t0\t1")
    path.write_text("\n".join(rows) + "\n")
    m = read_markers(path, units="cm")
    assert m.fps == pytest.approx(200.0)
    assert m.n_frames == 5
    assert np.isnan(m.positions[2, 0]).all()
    np.testing.assert_allclose(m.positions[[0, 1, 3, 4], 0, 0], [0.01, 0.02, 0.04, 0.05])


def test_time_stamps_with_a_missing_step_make_a_gap(tmp_path):
    path = tmp_path / "take.csv"
    path.write_text("time,P_x,P_y,P_z\n0.0,1,1,1\n0.1,2,2,2\n0.3,3,3,3\n0.4,4,4,4\n")
    m = read_markers(path)
    assert m.fps == pytest.approx(10.0)
    assert m.n_frames == 5 and np.isnan(m.positions[2]).all()


@pytest.mark.parametrize("text, problem", [
    ("frame,P_x,P_y,P_z\n0,1,1,1\n1,2,2,2\n", "frame rate"),
    ("time,P_x,P_y,P_z\n0.0,1,1,1\n0.1,2,2,2\n0.2,3,3,3\n0.35,3,3,3\n", "off the"),
    ("time,P_x,P_y,P_z\n0.0,1,1,1\n0.0,2,2,2\n", "increase"),
    ("time,P_x,P_y\n0.0,1,1\n0.1,2,2\n", "three per marker"),
    ("time,P_x,Q_y,P_z\n0.0,1,1,1\n0.1,2,2,2\n", "not NAME_x"),
    ("time,P_y,P_x,P_z\n0.0,1,1,1\n0.1,2,2,2\n", "not NAME_x"),
    ("stamp,P_x,P_y,P_z\n0.0,1,1,1\n0.1,2,2,2\n", "'frame' or 'time'"),
    ("time,P_x,P_y,P_z\n0.0,1,one,1\n0.1,2,2,2\n", "'one' is not a number"),
    ("time,P_x,P_y,P_z\n0.0,1,inf,1\n0.1,2,2,2\n", "infinite"),
    ("time,P_x,P_y,P_z\n0.0,1,1,1\n", "at least 2"),
    ("time,P_x,P_y,P_z,P_x,P_y,P_z\n0,1,1,1,2,2,2\n1,1,1,1,2,2,2\n", "appears twice"),
    ("# units: furlong\ntime,P_x,P_y,P_z\n0.0,1,1,1\n0.1,2,2,2\n", "unknown length unit"),
    ("time,P_x,P_y,P_z\n0.0,1,1,1,9\n0.1,2,2,2\n", "cells"),
    ("time,P_x,P_y,P_z\n0,1,1,1\n1,2e10,2,2\n", "10000 m"),
    ("time,P_x,P_y,P_z\n0,1,1,1\n1e300,2,2,2\n", "frame rate"),
    ("time,P_x,P_y,P_z\n0,1,1,1\n0.001,2,2,2\n0.002,2,2,2\n1e300,2,2,2\n", "more than"),
])
def test_bad_tables_are_one_line_errors_naming_the_file(tmp_path, text, problem):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_markers(path)
    message = str(info.value)
    assert problem in message and str(path) in message and "\n" not in message


def _trc_text(unit="mm", rate="60", names=("FOREHEAD", "CHIN"), rows=None, declared=None):
    n = len(names)
    lines = ["PathFileType\t4\t(X/Y/Z)\ttake.trc",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
             "OrigDataStartFrame\tOrigNumFrames",
             f"{rate}\t{rate}\t3\t{declared or n}\t{unit}\t{rate}\t1\t3",
             "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
             "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, n + 1)),
             ""]
    lines += rows or ["1\t0.000\t1.0\t2.0\t3.0\t4.0\t5.0\t6.0",
                      "2\t0.0167\t1.5\t2.5\t3.5\t\t\t",
                      "3\t0.0333\t2.0\t3.0\t4.0"]
    return "\n".join(lines) + "\n"


def test_trc_units_rate_names_and_missing_cells(tmp_path):
    path = tmp_path / "take.trc"
    path.write_text(_trc_text(unit="m"))
    m = read_markers(path)
    assert m.names == ("FOREHEAD", "CHIN") and m.fps == 60.0 and m.units == "m"
    np.testing.assert_allclose(m.positions[0], [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_allclose(m.positions[2, 0], [2, 3, 4])
    # empty cells and a row that stops early are gaps
    assert np.isnan(m.positions[1:, 1]).all()


def test_trc_in_millimetres_and_crlf(tmp_path):
    path = tmp_path / "take.trc"
    path.write_bytes(_trc_text().replace("\n", "\r\n").encode())
    m = read_markers(path)
    np.testing.assert_allclose(m.positions[0, 1], [0.004, 0.005, 0.006])


@pytest.mark.parametrize("kwargs, problem", [
    ({"declared": 3}, "NumMarkers"),
    ({"unit": "inch"}, "unknown length unit"),
    ({"rate": "fast"}, "DataRate"),
    ({"rate": "0"}, "TRC DataRate"),
])
def test_bad_trc_headers(tmp_path, kwargs, problem):
    path = tmp_path / "take.trc"
    path.write_text(_trc_text(**kwargs))
    with pytest.raises(InputError, match=problem):
        read_markers(path)


def test_trc_units_option_is_refused(tmp_path):
    path = tmp_path / "take.trc"
    path.write_text(_trc_text())
    with pytest.raises(InputError, match="CSV/TSV"):
        read_markers(path, units="m")


def _c3d_file(path, labels, frames, rate=200.0, units="mm  ", scale=-1.0):
    writer = c3d.Writer(point_rate=rate, point_scale=scale, point_units=units)
    writer.set_point_labels(labels)
    writer.add_frames([(points.astype(np.float32), np.zeros((0, 0), np.float32))
                       for points in frames])
    with open(path, "wb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer.write(handle)


def test_c3d_points_rate_units_and_invalid_samples(tmp_path):
    frames = []
    for k in range(4):
        points = np.zeros((2, 5))
        points[0, :3] = (100.0 + k, 200.0, 300.0)
        points[1, :3] = (-5.0, 10.0 * k, 1.0)
        if k == 2:
            points[1, 3] = -1.0  # the C3D "invalid" residual
        frames.append(points)
    frames[3][0, :3] = 0.0  # a point at the origin is a gap as well
    path = tmp_path / "take.c3d"
    _c3d_file(path, ["LFHD", "CHIN"], frames)
    m = read_markers(path)
    assert m.names == ("LFHD", "CHIN") and m.fps == pytest.approx(200.0) and m.units == "mm"
    np.testing.assert_allclose(m.positions[1, 0], [0.101, 0.2, 0.3], rtol=1e-6)
    np.testing.assert_allclose(m.positions[3, 1], [-0.005, 0.03, 0.001], rtol=1e-6)
    assert np.isnan(m.positions[2, 1]).all() and np.isnan(m.positions[3, 0]).all()


def test_c3d_in_metres(tmp_path):
    frames = [np.array([[1.0, 2.0, 3.0, 0.0, 0.0]]) for _ in range(3)]
    path = tmp_path / "take.c3d"
    _c3d_file(path, ["P"], frames, units="m   ")
    np.testing.assert_allclose(read_markers(path).positions[0, 0], [1, 2, 3])


def test_c3d_that_is_not_one(tmp_path):
    path = tmp_path / "take.c3d"
    path.write_bytes(b"\x00" * 100)
    with pytest.raises(InputError, match="take.c3d"):
        read_markers(path)


def test_the_size_limits_are_checked_before_reading(tmp_path, monkeypatch):
    monkeypatch.setattr(mk, "MAX_POINT_SAMPLES", 5)
    path = tmp_path / "take.csv"
    path.write_text("time,P_x,P_y,P_z,Q_x,Q_y,Q_z\n" + "".join(
        f"{k / 10},1,1,1,2,2,2\n" for k in range(4)))
    with pytest.raises(InputError, match="marker positions"):
        read_markers(path)
    monkeypatch.setattr(mk, "MAX_TEXT_BYTES", 10)
    with pytest.raises(InputError, match="more than"):
        read_markers(path)


@pytest.mark.parametrize("suffix", [".c3d", ".trc", ".csv", ".tsv"])
def test_written_files_read_back(tmp_path, suffix):
    rng = np.random.default_rng(3)
    positions = 0.5 + rng.random((30, 3, 3))
    positions[4, 2] = np.nan
    trajectories = MarkerTrajectories(("A", "B b", "C"), 120.0, positions)
    back = read_markers(write_markers(tmp_path / f"take{suffix}", trajectories))
    assert back.names == trajectories.names and back.fps == pytest.approx(120.0)
    np.testing.assert_allclose(back.positions, positions, atol=1e-7)


def test_other_suffixes_and_paths(tmp_path):
    with pytest.raises(InputError, match="not a marker file"):
        read_markers(tmp_path / "take.bvh")
    with pytest.raises(InputError, match="not found"):
        read_markers(tmp_path / "missing.trc")
    folder = tmp_path / "folder.csv"
    folder.mkdir()
    with pytest.raises(InputError, match="directory"):
        read_markers(folder)
    with pytest.raises(InputError):
        read_markers(None)


def test_units_option_is_checked(tmp_path):
    path = tmp_path / "take.csv"
    path.write_text("time,P_x,P_y,P_z\n0,1,1,1\n1,1,1,1\n")
    with pytest.raises(InputError, match="units"):
        read_markers(path, units="ft")
