"""Streaming a live laugh: Live Link Face packets to a UDP receiver on 127.0.0.1, JSON lines,
the frames played recorded as .fap/.bap."""

import json
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from laughsynth import InputError, LiveLaugh
from laughsynth.cli import main
from laughsynth.export.arkit import ARKIT_NAMES
from laughsynth.io.mpeg4 import read_animation_file
from laughsynth.stream import (
    FrameRecorder,
    JsonLinesSink,
    LiveLinkSink,
    live_link_packet,
    play,
    read_live_link_packet,
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "corpora" / "example"
JAW_OPEN = ARKIT_NAMES.index("JawOpen")
JAW_OPEN_FULL_FAP3 = 800.0  # SPEC §4: AU27, FAP 3 = 800 MNS is a fully open jaw


def decode_by_hand(data: bytes) -> dict:
    """Epic's AppleARKitLiveLinkSource layout, read field by field (network byte order)."""
    version = data[0]
    (n,) = struct.unpack(">i", data[1:5])
    device = data[5:5 + n].decode()
    at = 5 + n
    (m,) = struct.unpack(">i", data[at:at + 4])
    subject = data[at + 4:at + 4 + m].decode()
    at += 4 + m
    frame, sub_frame, numerator, denominator = struct.unpack(">ifii", data[at:at + 16])
    count = data[at + 16]
    values = struct.unpack(f">{count}f", data[at + 17:at + 17 + 4 * count])
    assert len(data) == at + 17 + 4 * count  # nothing after the values
    return dict(version=version, device=device, subject=subject, frame=frame,
                sub_frame=sub_frame, rate=(numerator, denominator), values=values)


def test_packet_layout_is_the_live_link_face_one():
    values = np.linspace(0, 1, 61)
    packet = live_link_packet(values, 17, 25.0, subject="Greta")
    fields = decode_by_hand(packet)
    assert fields["version"] == 6
    assert fields["subject"] == "Greta"
    assert len(fields["device"]) == 36  # a UUID, as the iPhone app sends
    assert fields["frame"] == 17 and fields["sub_frame"] == 0.0
    assert fields["rate"] == (25, 1)
    np.testing.assert_allclose(fields["values"], values, atol=1e-7)
    assert read_live_link_packet(packet)["frame"] == 17


def test_packet_size_is_one_unreal_accepts():
    # AppleARKitLiveLinkSource drops packets outside 264..774 bytes
    for subject in ("a", "laughsynth", "x" * 200):
        assert 264 <= len(live_link_packet(np.zeros(61), 0, 25.0, subject=subject)) <= 774


@pytest.mark.parametrize("subject", ["", "x" * 800])
def test_a_subject_unreal_cannot_take_is_refused(subject):
    with pytest.raises(InputError, match="subject"):
        live_link_packet(np.zeros(61), 0, 25.0, subject=subject)


def test_packet_frame_rate_that_is_not_whole_is_a_fraction():
    fields = decode_by_hand(live_link_packet(np.zeros(61), 0, 29.97))
    assert fields["rate"][0] / fields["rate"][1] == pytest.approx(29.97)


@pytest.mark.parametrize("bad", [np.zeros(52), np.zeros(62)])
def test_packet_needs_61_values(bad):
    with pytest.raises(InputError, match="61"):
        live_link_packet(bad, 0, 25.0)


@pytest.mark.parametrize("data", [b"", b"\x06", b"\x06\x00\x00\x00\x05ab", b"\x06" + b"\xff" * 9])
def test_reading_a_broken_packet_is_an_input_error(data):
    with pytest.raises(InputError):
        read_live_link_packet(data)


class Receiver:
    """A UDP socket on 127.0.0.1 collecting packets in a thread."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.packets = []
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while self.running:
            try:
                self.packets.append(self.sock.recv(65536))
            except TimeoutError:
                continue

    def wait_for(self, n, timeout_s=5.0):
        end = time.monotonic() + timeout_s
        while len(self.packets) < n and time.monotonic() < end:
            time.sleep(0.01)
        self.running = False
        self.thread.join()
        self.sock.close()
        return self.packets


def test_a_live_laugh_reaches_a_udp_receiver_frame_by_frame():
    receiver = Receiver()
    live = LiveLaugh(seed=3)
    live.start(0.9, 0.5)
    recorder = FrameRecorder()
    sink = LiveLinkSink("127.0.0.1", receiver.port, subject="agent")
    played = play(live, [sink, recorder], duration_s=1.2, realtime=False)
    sink.close()
    packets = receiver.wait_for(played)
    assert played == len(recorder.frames) > 30  # 1.2 s and the 0.5 s release at 25 fps
    assert len(packets) == played  # loopback: none lost
    decoded = [decode_by_hand(p) for p in packets]
    assert [d["frame"] for d in decoded] == list(range(played))
    assert {d["subject"] for d in decoded} == {"agent"}
    assert all(len(d["values"]) == 61 for d in decoded)
    # the jaw the receiver sees is the frame's FAP 3 (chin drop) on ARKit's 0-1 scale
    jaw = np.array([d["values"][JAW_OPEN] for d in decoded])
    fap3 = np.array([f.fap.get(3, 0) for f in recorder.frames], dtype=float)
    np.testing.assert_allclose(jaw, np.clip(fap3 / JAW_OPEN_FULL_FAP3, 0, 1), atol=1e-6)
    assert jaw.max() > 0.05  # the mouth opens on the pulses
    assert np.count_nonzero(np.diff(np.sign(np.diff(jaw))) < 0) >= 3  # and closes between


def test_frames_are_paced_on_the_clock():
    live = LiveLaugh(face=False)
    live.start(0.5, 0.5)
    begin = time.monotonic()
    played = play(live, [FrameRecorder()], duration_s=0.4, realtime=True)
    elapsed = time.monotonic() - begin
    # frame k is not sent before k / fps: the last (release included) not before its time
    assert elapsed >= (played - 1) / 25.0 - 1e-3


def test_json_lines_hold_every_frame(tmp_path):
    live = LiveLaugh(face=False, seed=1)
    live.start(0.7, 0.5)
    path = tmp_path / "frames.jsonl"
    with path.open("w") as stream:
        played = play(live, [JsonLinesSink(stream)], duration_s=0.6, realtime=False)
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert len(lines) == played
    assert [line["frame"] for line in lines] == list(range(played))
    assert [line["time_s"] for line in lines] == pytest.approx([k / 25 for k in range(played)])
    shoulder = [line["bap"]["24"] for line in lines]  # left clavicle abduction, 1e-5 rad
    assert max(shoulder) > 1000 and shoulder[-1] == pytest.approx(0, abs=200)


def test_an_agent_changes_the_controls_while_it_plays():
    live = LiveLaugh(face=False, seed=4)
    live.start(0.2, 0.5)
    recorder = FrameRecorder()

    def louder(live, k):
        if k == 50:
            live.set_controls(intensity=1.0)

    play(live, [recorder], duration_s=4.0, realtime=False, on_frame=louder)
    shoulder = np.array([abs(f.bap[24]) for f in recorder.frames])
    assert shoulder[60:100].max() > 1.5 * shoulder[:50].max()  # (no-jump: tests/test_live.py)


def test_what_was_played_saves_as_a_greta_file_pair(tmp_path):
    live = LiveLaugh(seed=2)
    live.start(0.8, 0.5)
    recorder = FrameRecorder()
    play(live, [recorder], duration_s=1.0, realtime=False)
    written = recorder.save(tmp_path / "played")
    assert [p.name for p in written] == ["played.fap", "played.bap"]
    for kind, path in zip(("fap", "bap"), written):
        parsed = read_animation_file(path)
        assert parsed.fps == 25
        assert parsed.n_frames >= len(recorder.frames)
        for k, frame in enumerate(recorder.frames):
            for ident, value in getattr(frame, kind).items():
                assert parsed.values[k, ident - 1] == value
        assert not parsed.values[-1].any()  # Greta keeps the last value: it ends at neutral


def test_saving_nothing_is_refused(tmp_path):
    with pytest.raises(InputError, match="no frame"):
        FrameRecorder().save(tmp_path / "x")
    assert not list(tmp_path.iterdir())


def test_cli_live_records_and_streams(tmp_path, capsys):
    receiver = Receiver()
    status = main(["live", "--intensity", "0.8", "--duration", "1", "--no-realtime",
                   "--udp", f"127.0.0.1:{receiver.port}", "-o", str(tmp_path / "live")])
    assert status == 0
    fap = read_animation_file(tmp_path / "live.fap")
    packets = receiver.wait_for(fap.n_frames - 1)
    assert len(packets) == fap.n_frames - 1  # the file adds one closing neutral frame
    assert "played" in capsys.readouterr().err


def test_cli_live_plays_a_known_laugh_as_json(tmp_path, capsys):
    status = main(["live", str(EXAMPLE / "laugh.wav"), "-t", str(EXAMPLE / "laugh.lab"),
                   "--json", "--no-realtime", "-q"])
    assert status == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) > 25 and json.loads(lines[-1])["frame"] == len(lines) - 1


@pytest.mark.parametrize("argv, message", [
    (["live"], "nothing to play to"),
    (["live", "--json", str(EXAMPLE / "laugh.wav")], "both AUDIO and --transcript"),
    (["live", "--json", "--no-realtime"], "needs --duration"),
    (["live", "--udp", "localhost:99999"], "HOST:PORT"),
    (["live", "--udp", "localhost:x"], "port"),
])
def test_cli_live_bad_input_is_one_line_and_status_2(argv, message, capsys):
    with pytest.raises(SystemExit) if "--udp" in argv else _nothing():
        status = main(argv)
        assert status == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_a_closed_pipe_ends_the_stream_quietly(tmp_path):
    process = subprocess.Popen(
        [sys.executable, "-m", "laughsynth", "live", "--json", "--no-face", "--duration", "3",
         "-o", str(tmp_path / "cut")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    first = process.stdout.readline()
    process.stdout.close()  # the reader goes away (as `| head -n 1` does)
    _, err = process.communicate(timeout=60)
    assert json.loads(first)["frame"] == 0
    assert process.returncode == 0 and b"Traceback" not in err
    assert (tmp_path / "cut.bap").exists()  # what was played is kept


def test_ctrl_c_ends_an_open_ended_live_laugh_and_keeps_what_was_played(tmp_path, monkeypatch):
    real_next = LiveLaugh.next_frame

    def interrupted_at_20(self):
        if self.frame_index == 20:
            raise KeyboardInterrupt  # what Ctrl-C raises in the main thread
        return real_next(self)

    monkeypatch.setattr(LiveLaugh, "next_frame", interrupted_at_20)
    status = main(["live", "--no-face", "-o", str(tmp_path / "cut"), "-q"])
    assert status == 0
    bap = read_animation_file(tmp_path / "cut.bap")
    assert bap.n_frames == 21  # the 20 frames played and the closing neutral one
    assert bap.values[:20].any() and not bap.values[-1].any()
