"""The preview video (H.264 MP4 with the laugh's audio) and the contact sheet (PNG).

Frames are drawn by one reused :class:`~laughsynth.preview.drawing.PreviewFigure` and piped raw
(RGBA) to the ffmpeg binary that imageio-ffmpeg ships, so nothing reaches the network and no
frame touches the disk. ffmpeg encodes H.264 (libx264, yuv420p, as every player reads) and
muxes ``BASE.wav`` in as AAC: ``-i video -i wav -c:v libx264 -c:a aac``. The audio is cut at
the video's end; when it is shorter (a render's motion lasts the audio plus the 0.5 s return to
neutral), the last frames play in silence. Every output is written under a temporary name and
renamed when complete.
"""

from __future__ import annotations

import subprocess
import tempfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.atomic import atomic_paths
from ..validation import check_fps, check_integer
from .drawing import PreviewFigure
from .motion import Motion

#: Frames whose coordinates are computed together (bounds the memory of a long laugh).
BLOCK_FRAMES = 250
#: Frame rates a preview takes from a file header (frames per second).
PREVIEW_FPS_RANGE = (1.0, 1000.0)
#: libx264 settings: "veryfast" keeps encoding on the second core ahead of the drawing; CRF 23
#: is x264's default quality.
X264_PRESET, X264_CRF = "veryfast", 23
AAC_BITRATE = "128k"
#: Contact sheet: frames shown (rows x columns), gutter in pixels, cell scale of the video.
SHEET_ROWS, SHEET_COLUMNS, SHEET_GUTTER_PX, SHEET_SCALE = 2, 6, 6, 0.5
PREVIEW_EXTRA = "pip install 'laughsynth[preview]'"


#: Colours of the PNGs written: drawings of flat colours lose nothing visible in a palette of
#: this size, and the files are about a third of their size in full colour.
PNG_COLOURS = 256


def require_preview_extra() -> None:
    """Raise :class:`InputError` unless matplotlib (with Pillow) and imageio-ffmpeg import."""
    try:
        import imageio_ffmpeg  # noqa: F401
        import matplotlib  # noqa: F401
        import PIL  # noqa: F401  (a requirement of matplotlib's)
    except ImportError as exc:
        raise InputError(f"previews need {exc.name}: {PREVIEW_EXTRA}") from None


def write_png(path, pixels) -> None:
    """Write RGB(A) pixels (rows x columns x 3 or 4, uint8) as a palette PNG, atomically."""
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(np.asarray(pixels)[..., :3]), "RGB")
    palette = image.quantize(colors=PNG_COLOURS, method=Image.Quantize.MEDIANCUT,
                             dither=Image.Dither.NONE)
    with atomic_paths([Path(path)]) as (tmp,):
        palette.save(tmp, format="PNG", optimize=True)


def strip_envelope(motion: Motion) -> tuple[np.ndarray, str]:
    """The bottom strip's curve: the audio's intensity (dB) per frame, else the jaw (FAP 3)."""
    if motion.audio is not None:
        from ..prosody import extract_prosody

        prosody = extract_prosody(motion.audio, motion.sample_rate, fps=motion.fps,
                                  n_frames=motion.n_frames)
        return prosody.intensity_db, "audio intensity (dB)"
    return motion.faps[:, 2], "jaw opening (FAP 3, no BASE.wav)"


def _fps(motion: Motion) -> float:
    low, high = PREVIEW_FPS_RANGE
    return check_fps(motion.fps, "frame rate of the .fap header", low=low, high=high,
                     source=motion.base.with_name(motion.base.name + ".fap"))


@dataclass(frozen=True)
class VideoInfo:
    """What :func:`write_video` wrote: path, frames, frame rate, picture size, audio or not."""

    path: Path
    n_frames: int
    fps: float
    size: tuple[int, int]
    audio: Path | None

    def summary(self) -> str:
        audio = f"audio from {self.audio}" if self.audio else "no audio (no BASE.wav)"
        return (f"wrote {self.path} ({self.n_frames} frames at {self.fps:g} fps, "
                f"{self.size[0]}x{self.size[1]}, {audio})")


def _ffmpeg_command(tmp: Path, size, fps: float, duration_s: float, wav: Path | None):
    import imageio_ffmpeg

    rate = str(Fraction(fps).limit_denominator(1001))
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
           "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{size[0]}x{size[1]}",
           "-framerate", rate, "-i", "-"]
    if wav is not None:
        cmd += ["-t", f"{duration_s:.6f}", "-i", str(wav)]
    cmd += ["-map", "0:v:0", "-c:v", "libx264", "-preset", X264_PRESET, "-crf", str(X264_CRF),
            "-pix_fmt", "yuv420p"]
    if wav is not None:
        cmd += ["-map", "1:a:0", "-c:a", "aac", "-b:a", AAC_BITRATE]
    return cmd + ["-movflags", "+faststart", "-f", "mp4", str(tmp)]


def _ffmpeg_reason(log) -> str:
    log.seek(0)
    lines = [line.strip() for line in log.read().decode("utf-8", "replace").splitlines()]
    lines = [line for line in lines if line]
    return lines[-1][:200] if lines else "no message"


def write_video(motion: Motion, path, figure: PreviewFigure | None = None) -> VideoInfo:
    """Write the preview of ``motion`` as an H.264 MP4 with ``BASE.wav`` as its sound.

    Parameters
    ----------
    motion : Motion
    path : path-like
        The ``.mp4`` to write (replaced only once the new one is complete).
    figure : PreviewFigure, optional
        A figure built for ``motion`` (one is built otherwise).

    Returns
    -------
    VideoInfo
        One picture per frame of the ``.fap`` at its frame rate.
    """
    fps = _fps(motion)
    path = Path(path)
    if figure is None:
        figure = PreviewFigure(motion, *strip_envelope(motion))
    wav = motion.wav_path
    with atomic_paths([path]) as (tmp,), tempfile.TemporaryFile() as log:
        cmd = _ffmpeg_command(tmp, figure.size, fps, motion.duration_s, wav)
        process = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                   stderr=log)
        try:
            for start in range(0, motion.n_frames, BLOCK_FRAMES):
                stop = min(start + BLOCK_FRAMES, motion.n_frames)
                block = figure.frames(start, stop)
                for frame in range(start, stop):
                    figure.show(block, start, frame)
                    process.stdin.write(figure.render())
            process.stdin.close()
            status = process.wait()
        except BrokenPipeError:
            status = process.wait()
        except BaseException:
            process.kill()
            process.wait()
            raise
        if status != 0:
            raise InputError(f"ffmpeg could not write the video ({_ffmpeg_reason(log)})", path)
    return VideoInfo(path, motion.n_frames, fps, figure.size, wav)


def loudest_frame(motion: Motion, intensity_db=None) -> tuple[int, str]:
    """The frame of the loudest burst: the intensity's maximum, else the jaw's widest opening,
    else (a body alone, e.g. a BML shrug) the left shoulder's highest rise.

    Returns the frame and what it was found on (``"audio intensity"``, ``"jaw (FAP 3)"`` or
    ``"left shoulder (BAP 24)"``).
    """
    if intensity_db is not None:
        return int(np.argmax(intensity_db)), "audio intensity"
    if motion.faps[:, 2].any() or not motion.baps[:, 23].any():
        return int(np.argmax(motion.faps[:, 2])), "jaw (FAP 3)"
    return int(np.argmax(motion.baps[:, 23])), "left shoulder (BAP 24)"


def sheet_frames(n_frames: int, centre: int, count: int, step: int = 1) -> list[int]:
    """``count`` frames ``step`` apart around ``centre`` (it in the middle), inside the file."""
    span = (count - 1) * step
    first = centre - (count // 2 - (1 - count % 2)) * step if count > 1 else centre
    first = max(0, min(first, n_frames - 1 - span))
    frames = [first + k * step for k in range(count)]
    return [k for k in frames if 0 <= k < n_frames]


@dataclass(frozen=True)
class SheetInfo:
    """What :func:`write_sheet` wrote: path, the frames shown, the centre and how it was found."""

    path: Path
    frames: tuple[int, ...]
    centre: int
    found_on: str
    size: tuple[int, int]

    def summary(self) -> str:
        return (f"wrote {self.path} (frames {self.frames[0]}-{self.frames[-1]} around frame "
                f"{self.centre}, the loudest by the {self.found_on}; "
                f"{self.size[0]}x{self.size[1]})")


def write_sheet(motion: Motion, path, *, rows: int = SHEET_ROWS, columns: int = SHEET_COLUMNS,
                step: int = 1, envelope: tuple[np.ndarray, str] | None = None) -> SheetInfo:
    """A contact sheet (PNG): ``rows x columns`` preview frames around the loudest burst.

    Consecutive frames (``step`` 1) show one burst's jaw opening and closing; each cell carries
    its frame number and time. The loudest burst is the maximum of the audio's intensity
    envelope, or of the jaw (FAP 3) without ``BASE.wav``.
    """
    rows = check_integer(rows, "rows", low=1, high=20)
    columns = check_integer(columns, "columns", low=1, high=20)
    step = check_integer(step, "step", low=1)
    _fps(motion)
    curve, label = envelope if envelope is not None else strip_envelope(motion)
    centre, found_on = loudest_frame(motion, curve if motion.audio is not None else None)
    frames = sheet_frames(motion.n_frames, centre, rows * columns, step)
    figure = PreviewFigure(motion, curve, label, scale=SHEET_SCALE, label_points=24.0)
    width, height = figure.size
    gutter = SHEET_GUTTER_PX
    sheet = np.full((rows * height + (rows + 1) * gutter, columns * width + (columns + 1) * gutter,
                     3), 255, dtype=np.uint8)
    block = figure.frames(frames[0], frames[-1] + 1)
    for cell, frame in enumerate(frames):
        figure.show(block, frames[0], frame)
        row, column = divmod(cell, columns)
        top, left = gutter + row * (height + gutter), gutter + column * (width + gutter)
        sheet[top:top + height, left:left + width] = np.asarray(figure.render())[..., :3]
    path = Path(path)
    write_png(path, sheet)
    return SheetInfo(path, tuple(frames), centre, found_on, (sheet.shape[1], sheet.shape[0]))


def write_previews(motion: Motion, video=None, sheet=None, *, sheet_step: int = 1
                   ) -> list[VideoInfo | SheetInfo]:
    """The video and/or the contact sheet of ``motion`` (the audio analysed once for both)."""
    if video is not None:
        _fps(motion)
    envelope = strip_envelope(motion)
    written: list[VideoInfo | SheetInfo] = []
    if video is not None:
        written.append(write_video(motion, video, PreviewFigure(motion, *envelope)))
    if sheet is not None:
        written.append(write_sheet(motion, sheet, step=sheet_step, envelope=envelope))
    return written
