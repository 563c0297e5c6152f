"""A live laugh streamed to a player as each frame is due: Live Link Face over UDP, JSON lines.

* **Live Link Face** (the ARKit source Unreal's Live Link listens to, UDP port 11111 by default):
  one packet per frame holding the 61 values of the ARKit layout
  (:data:`laughsynth.export.arkit.ARKIT_NAMES`, from the FAP -> blendshape mapping of
  :mod:`laughsynth.export.arkit`). The packet, as Epic's ``AppleARKitLiveLinkSource`` reads it
  (network byte order)::

      uint8   version            6
      int32   length, bytes      device id (here a UUID derived from the subject name)
      int32   length, bytes      subject name (the Live Link subject, default "laughsynth")
      int32   frame number       } the frame time (FQualifiedFrameTime):
      float32 sub-frame          } frame number + sub-frame at
      int32   rate numerator     } numerator / denominator frames per second
      int32   rate denominator   }
      uint8   count              61
      float32 x 61               the values

  No maintained Python encoder exists (``pylivelinkface`` 0.1, 2022, hand-packs the same layout
  and depends on ``timecode``); :func:`live_link_packet` writes it with :mod:`struct`.
* **JSON lines**: ``{"frame", "time_s", "fap": {id: value}, "bap": {id: value}}`` per frame.

:func:`play` paces a :class:`laughsynth.LiveLaugh` in real time (``time.monotonic``), sends each
frame to the sinks and can record what it played (:class:`FrameRecorder`), which saves it as
``.fap``/``.bap`` like a render.
"""

from __future__ import annotations

import json
import socket
import struct
import time
import uuid
from pathlib import Path

import numpy as np

from .errors import InputError
from .validation import check_integer, check_number

PACKET_VERSION = 6
#: The packet sizes Unreal accepts, bytes (AppleARKitLiveLinkSource: version, frame time, count,
#: 61 floats and the two strings, from 1 to 256 characters each); others are dropped unread.
MIN_PACKET_BYTES, MAX_PACKET_BYTES = 264, 774


class SinkClosed(Exception):
    """The receiving end went away (a pipe's reader exited): playing ends there."""

LIVE_LINK_PORT = 11111


def live_link_packet(values, frame_number: int, fps: float, subject: str = "laughsynth",
                     device_id: str | None = None) -> bytes:
    """One Live Link Face packet (see the module docstring) for 61 ARKit values."""
    array = np.asarray(values, dtype=">f4").reshape(-1)
    if array.size != 61:
        raise InputError(f"a Live Link Face frame holds 61 values, not {array.size}")
    device = (device_id or str(uuid.uuid5(uuid.NAMESPACE_URL, f"laughsynth:{subject}")))
    device_bytes, subject_bytes = device.encode("utf-8"), subject.encode("utf-8")
    rate = check_number(fps, "fps", low=0.0, low_inclusive=False)
    numerator, denominator = (int(rate), 1) if float(rate).is_integer() else \
        (int(round(rate * 1000)), 1000)
    packet = b"".join([
        struct.pack(">B", PACKET_VERSION),
        struct.pack(">i", len(device_bytes)), device_bytes,
        struct.pack(">i", len(subject_bytes)), subject_bytes,
        struct.pack(">ifii", int(frame_number), 0.0, numerator, denominator),
        struct.pack(">B", 61), array.tobytes(),
    ])
    if not subject_bytes or len(packet) > MAX_PACKET_BYTES:
        raise InputError(f"Unreal takes a Live Link packet of at most {MAX_PACKET_BYTES} bytes "
                         f"with a subject: subject {subject!r:.40} gives {len(packet)}")
    return packet


def read_live_link_packet(data: bytes) -> dict:
    """The fields of a packet from :func:`live_link_packet` (what a receiver sees)."""
    try:
        version = data[0]
        offset = 1
        fields = {}
        for name in ("device_id", "subject"):
            (length,) = struct.unpack_from(">i", data, offset)
            fields[name] = data[offset + 4: offset + 4 + length].decode("utf-8")
            offset += 4 + length
        frame, sub_frame, numerator, denominator = struct.unpack_from(">ifii", data, offset)
        offset += 16
        count = data[offset]
        values = np.frombuffer(data, dtype=">f4", count=count, offset=offset + 1)
    except (IndexError, struct.error, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"not a Live Link Face packet ({exc})") from None
    return dict(fields, version=version, frame=frame, sub_frame=sub_frame,
                fps=numerator / denominator, values=values.astype(float))


class LiveLinkSink:
    """Send each frame's 61 ARKit values to ``host:port`` over UDP."""

    def __init__(self, host: str = "127.0.0.1", port: int = LIVE_LINK_PORT,
                 subject: str = "laughsynth"):
        port = check_integer(port, "port", low=1, high=65535)
        try:  # a numeric address or a name the system resolves (/etc/hosts for "localhost")
            family, kind, proto, _, address = socket.getaddrinfo(
                str(host), port, type=socket.SOCK_DGRAM)[0]
        except (socket.gaierror, UnicodeError) as exc:
            raise InputError(f"cannot send to {host}:{port} ({exc})") from None
        self.address = address
        self.subject = str(subject)
        live_link_packet(np.zeros(61), 0, 25.0, self.subject)  # a subject Unreal cannot take
        self.socket = socket.socket(family, kind, proto)

    def send(self, frame, fps: float) -> None:
        from .export.arkit import arkit_values

        packet = live_link_packet(arkit_values(frame.fap), frame.index, fps, self.subject)
        try:
            self.socket.sendto(packet, self.address)
        except OSError as exc:  # e.g. no route to the host: the stream cannot go on
            raise InputError(f"cannot send to {self.address[0]}:{self.address[1]} "
                             f"({exc.strerror or exc})") from None

    def close(self) -> None:
        self.socket.close()


class JsonLinesSink:
    """Write one JSON object per frame to a text stream (default: standard output)."""

    def __init__(self, stream=None):
        import sys

        self.stream = stream or sys.stdout

    def send(self, frame, fps: float) -> None:
        try:
            self.stream.write(json.dumps({"frame": frame.index, "time_s": round(frame.time_s, 6),
                                          "fap": frame.fap, "bap": frame.bap}) + "\n")
            self.stream.flush()
        except BrokenPipeError:  # e.g. `laughsynth live --json | head`
            self._silence()
            raise SinkClosed("the reader of the JSON lines closed them") from None

    def _silence(self) -> None:
        """Point a closed standard output at the null device, so that the interpreter's flush
        at exit does not fail again (the remedy of Python's signal documentation)."""
        import os
        import sys

        if self.stream is sys.stdout:
            try:
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, sys.stdout.fileno())
            except (OSError, ValueError):
                pass

    def close(self) -> None:
        pass


class FrameRecorder:
    """Keep the frames played, and save them as ``BASE.fap`` + ``BASE.bap``."""

    def __init__(self):
        self.frames = []

    def send(self, frame, fps: float) -> None:
        self.frames.append(frame)
        self.fps = fps

    def close(self) -> None:
        pass

    def save(self, base) -> list[Path]:
        """Write what was played (every parameter any frame held; 0 where a frame had none)."""
        from .io.atomic import atomic_paths
        from .io.mpeg4 import write_animation_file

        if not self.frames:
            raise InputError("no frame was played: nothing to save")
        base = Path(base)
        targets = [base.with_name(base.name + ".fap"), base.with_name(base.name + ".bap")]
        with atomic_paths(targets) as temps:
            for kind, tmp in zip(("fap", "bap"), temps):
                ids = sorted({i for f in self.frames for i in getattr(f, kind)})
                values = np.zeros((len(self.frames), len(ids)))  # a body alone: no FAP
                for row, frame in zip(values, self.frames):
                    row[:] = [getattr(frame, kind).get(i, 0) for i in ids]
                write_animation_file(tmp, kind, base.name, self.fps, ids, values)
        return targets


def play(live, sinks, *, duration_s: float | None = None, realtime: bool = True,
         on_frame=None) -> int:
    """Play ``live`` frame by frame, each sent to every sink when it is due.

    Parameters
    ----------
    live : LiveLaugh
    sinks : list
        Objects with ``send(frame, fps)`` (:class:`LiveLinkSink`, :class:`JsonLinesSink`,
        :class:`FrameRecorder`).
    duration_s : float or None
        Stop (with the laugh's release) after this many seconds; None: until ``live`` finishes.
    realtime : bool
        Pace the frames on the clock (frame k is due k / fps seconds after the first).
    on_frame : callable or None
        Called with ``(live, frame_index)`` before each frame is computed (an agent's hook: change
        the controls there).

    Returns
    -------
    int
        Frames played (up to the frame a :class:`SinkClosed` sink refused).
    """
    fps = live.fps
    stop_at = None if duration_s is None else int(round(
        check_number(duration_s, "duration_s", low=0.0) * fps))
    begin = time.monotonic()
    played = 0
    stopped = False
    while True:
        if stop_at is not None and played >= stop_at and not stopped:
            live.stop()
            stopped = True
        if (stopped or stop_at is None) and live.finished:
            break
        if on_frame is not None:
            on_frame(live, played)
        frame = live.next_frame()
        if realtime:
            delay = begin + frame.index / fps - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        try:
            for sink in sinks:
                sink.send(frame, fps)
        except SinkClosed:
            return played
        played += 1
    return played
