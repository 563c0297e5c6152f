"""The preview MP4 and contact sheet, probed with the ffmpeg that imageio-ffmpeg ships."""

import re

import numpy as np
import pytest
from preview_files import header_frames, make_base, png_size, probe

from laughsynth.errors import InputError
from laughsynth.preview.motion import load_motion
from laughsynth.preview.video import (
    SHEET_GUTTER_PX,
    SHEET_SCALE,
    loudest_frame,
    sheet_frames,
    strip_envelope,
    write_sheet,
    write_video,
)

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
pytest.importorskip("matplotlib")


@pytest.mark.slow
def test_one_picture_per_frame_at_the_header_rate_with_the_wav_as_sound(tmp_path):
    base = make_base(tmp_path, fps=30.0, n_frames=40, wav_s=1.0)
    info = write_video(load_motion(base), tmp_path / "take.mp4")
    streams, n_frames, audio_s = probe(info.path)
    fps, count = header_frames(base.with_suffix(".fap"))
    assert n_frames == count
    video = next(line for line in streams if "Video:" in line)
    assert "h264" in video and float(re.search(r"([\d.]+) fps", video).group(1)) == fps
    assert any("Audio: aac" in line for line in streams)
    assert audio_s == pytest.approx(1.0, abs=0.01)  # the wav's duration, shorter than the video


@pytest.mark.slow
def test_audio_longer_than_the_motion_is_cut_at_the_last_frame(tmp_path):
    base = make_base(tmp_path, fps=25.0, n_frames=20, wav_s=2.0)
    _, count = header_frames(base.with_suffix(".fap"))
    streams, n_frames, audio_s = probe(write_video(load_motion(base), tmp_path / "v.mp4").path)
    assert n_frames == count
    assert audio_s == pytest.approx(count / 25.0, abs=0.03)


@pytest.mark.slow
def test_without_a_wav_the_video_has_no_audio_stream(tmp_path):
    base = make_base(tmp_path, wav_s=0)
    target = tmp_path / "v.mp4"
    write_video(load_motion(base), target)
    streams, n_frames, audio_s = probe(target)
    assert audio_s is None and not any("Audio:" in line for line in streams)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.bap", "take.fap", "v.mp4"]


@pytest.mark.slow
def test_a_failing_encoder_leaves_the_old_video_and_no_stray_file(tmp_path, monkeypatch):
    base = make_base(tmp_path, n_frames=10, wav_s=0)
    target = tmp_path / "v.mp4"
    target.write_bytes(b"the old video")
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: "/bin/false")
    with pytest.raises(InputError, match=r"v\.mp4: ffmpeg could not write the video"):
        write_video(load_motion(base), target)
    assert target.read_bytes() == b"the old video"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.bap", "take.fap", "v.mp4"]


@pytest.mark.slow
def test_the_sheet_is_a_png_of_rows_by_columns_cells(tmp_path):
    base = make_base(tmp_path, fps=25.0, n_frames=60, wav_s=2.4, burst_s=1.2)
    info = write_sheet(load_motion(base), tmp_path / "sheet.png", rows=2, columns=3)
    cell_w, cell_h = round(1280 * SHEET_SCALE), round(720 * SHEET_SCALE)
    gutter = SHEET_GUTTER_PX
    assert png_size(info.path) == (3 * cell_w + 4 * gutter, 2 * cell_h + 3 * gutter)
    assert len(info.frames) == 6
    assert info.frames[0] <= 30 <= info.frames[-1]  # the tone at 1.2 s = frame 30


def test_the_loudest_frame_is_the_burst_we_put_in(tmp_path):
    base = make_base(tmp_path, fps=25.0, n_frames=60, wav_s=2.4, burst_s=1.6)
    motion = load_motion(base)
    intensity, label = strip_envelope(motion)
    frame, found_on = loudest_frame(motion, intensity)
    assert 40 <= frame <= 43 and found_on == "audio intensity" and "dB" in label
    silent = load_motion(make_base(tmp_path, name="mute", wav_s=0))
    assert loudest_frame(silent)[0] == int(np.argmax(silent.faps[:, 2]))  # the jaw's widest


def test_sheet_frames_centre_the_burst_and_stay_inside_the_file():
    assert sheet_frames(100, 50, 12) == list(range(45, 57))
    assert sheet_frames(100, 50, 5, step=2) == [46, 48, 50, 52, 54]
    assert sheet_frames(100, 2, 12) == list(range(0, 12))
    assert sheet_frames(100, 99, 12) == list(range(88, 100))
    assert sheet_frames(7, 3, 12) == list(range(0, 7))


def test_a_body_alone_centres_the_sheet_on_the_shoulders_highest_rise(tmp_path):
    from laughsynth import realize_bml

    shake = realize_bml('<bml id="b"><shoulder id="s" start="1" end="3" lexeme="UP"/></bml>')
    shake.save(tmp_path / "shrug")
    motion = load_motion(tmp_path / "shrug")
    frame, found_on = loudest_frame(motion)
    assert found_on == "left shoulder (BAP 24)"
    assert 1.3 <= frame / shake.fps <= 3.0  # the held raise, after its 0.3 s onset
