"""``laughsynth plot``: a laugh's audio, phonemes and main animation tracks over time (PNG).

Panels, sharing one time axis (seconds, frame k at k / fps):

1. the audio's intensity (dB, Praat's, as the render measures it) and pitch (Hz, voiced frames)
   from :func:`laughsynth.prosody.extract_prosody` on ``BASE.wav``;
2. the phoneme strip: the transcript's pseudo-phonemes (inhaled ones hatched);
3. the jaw (FAP 3, MNS) 4. the lip corners (FAPs 12/13, MNS) 5. the cheeks (FAPs 41/42, ENS);
6. head pitch (FAP 48, or BAP 50 when the file has no FAP 48; degrees, + = down);
7. the left shoulder (BAP 24, degrees, + = up);
8. the spine's tilt summed over every vertebra (degrees, + = forward).

The bursts are marked on every panel (a line at each onset, alternate shades over each burst):
those of the transcript (:func:`laughsynth.bursts.find_bursts`), else the audio's intensity
peaks at least :data:`PEAK_PROMINENCE_DB` prominent (a line at each peak).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..bursts import find_bursts
from ..transcript import Transcript
from .body import spine_tilt
from .motion import Motion
from .video import write_png

#: An intensity peak counts as a burst when it stands this far above its surroundings (dB).
PEAK_PROMINENCE_DB = 6.0
_DEG_PER_UNIT = np.degrees(1e-5)
_PHONEME_COLOURS = {
    "sil": "#ffffff", "fricative": "#cfd8dc", "plosive": "#b0bec5", "glotstop": "#90a4ae",
    "click": "#b0bec5", "ne": "#d7ccc8", "nasal": "#ffe0b2", "grunt": "#ffcc80",
    "a": "#ef9a9a", "e": "#f48fb1", "ic": "#ce93d8", "o": "#9fa8da", "cackle": "#ffab91",
    "vowel": "#e6ee9c",
}


@dataclass(frozen=True)
class PlotInfo:
    """What :func:`plot_tracks` wrote and where the bursts came from."""

    path: Path
    n_bursts: int
    bursts_from: str
    transcript: Path | None

    def summary(self) -> str:
        phonemes = f"phonemes from {self.transcript}" if self.transcript else "no transcript"
        bursts = (f"{self.n_bursts} bursts from the {self.bursts_from}" if self.bursts_from
                  else "no bursts marked: no transcript and no audio")
        return f"wrote {self.path} ({phonemes}; {bursts})"


def _intensity_peaks(times, intensity_db) -> list[float]:
    from scipy.signal import find_peaks

    peaks, _ = find_peaks(intensity_db, prominence=PEAK_PROMINENCE_DB)
    return [float(times[k]) for k in peaks]


def _head_pitch(motion: Motion) -> tuple[np.ndarray, list[str], str]:
    """FAP 48, or BAP 50 (skull base tilt) when the .fap lacks it: values (degrees), legend."""
    if 48 in motion.fap_masked or 50 not in motion.bap_masked:
        return motion.faps[:, 47:48] * _DEG_PER_UNIT, ["FAP 48"], "head pitch\n(°, + down)"
    return motion.baps[:, 49:50] * _DEG_PER_UNIT, ["BAP 50"], "head pitch\n(°, + down)"


def _phoneme_strip(ax, transcript: Transcript | None) -> None:
    ax.set_yticks([])
    ax.set_ylabel("phonemes", rotation=0, ha="right", va="center", fontsize=8)
    if transcript is None:
        ax.text(0.5, 0.5, "no transcript (give --transcript, or put BASE.TextGrid/.json/.lab "
                "beside BASE)", transform=ax.transAxes, ha="center", va="center", fontsize=8,
                color="#777777")
        return
    for seg in transcript.segments:
        # fc/ec, not color=: with color= matplotlib draws the hatch in the face colour
        ax.axvspan(seg.start, seg.end, fc=_PHONEME_COLOURS.get(seg.phoneme, "#eeeeee"),
                   hatch="///" if seg.inhaled else None, ec="#777777", lw=0.3)
        if seg.phoneme != "sil" and seg.duration > 0.03:
            ax.text(0.5 * (seg.start + seg.end), 0.5, seg.phoneme, ha="center", va="center",
                    fontsize=6, rotation=90 if seg.duration < 0.12 else 0, clip_on=True)


def plot_tracks(motion: Motion, path, transcript: Transcript | None = None,
                transcript_path: Path | None = None) -> PlotInfo:
    """Draw the tracks of ``motion`` (and its audio and transcript) into a PNG at ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    times = motion.times
    figure = Figure(figsize=(11.0, 12.0), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.subplots(8, 1, sharex=True,
                           gridspec_kw={"height_ratios": [1.6, 0.5, 1, 1, 1, 1, 1, 1]})
    figure.subplots_adjust(left=0.14, right=0.93, top=0.96, bottom=0.05, hspace=0.12)
    figure.suptitle(f"{motion.base.name}: {motion.n_frames} frames at {motion.fps:g} fps",
                    fontsize=11)
    intensity = None
    ax = axes[0]
    if motion.audio is not None:
        from ..prosody import extract_prosody

        prosody = extract_prosody(motion.audio, motion.sample_rate, fps=motion.fps,
                                  n_frames=motion.n_frames)
        intensity = prosody.intensity_db
        ax.plot(times, intensity, color="#444444", lw=1.2)
        ax.set_ylabel("intensity\n(dB)", rotation=0, ha="right", va="center", fontsize=8)
        pitch_ax = ax.twinx()
        voiced = prosody.voiced
        pitch_ax.plot(times[voiced], prosody.f0_hz[voiced], ".", color="#1f77b4", ms=3)
        pitch_ax.set_ylabel("pitch (Hz)", color="#1f77b4", fontsize=8)
        pitch_ax.tick_params(labelsize=7, colors="#1f77b4")
    else:
        ax.text(0.5, 0.5, "no BASE.wav: no audio", transform=ax.transAxes, ha="center",
                va="center", color="#777777")
        ax.set_yticks([])
    _phoneme_strip(axes[1], transcript)
    tracks = [
        (motion.faps[:, 2:3], ["FAP 3"], "jaw\n(MNS)"),
        (motion.faps[:, [11, 12]], ["12 left", "13 right"], "lip corners\n(MNS, + up)"),
        (motion.faps[:, [40, 41]], ["41 left", "42 right"], "cheek lift\n(ENS)"),
        _head_pitch(motion),
        (motion.baps[:, 23:24] * _DEG_PER_UNIT, ["BAP 24"], "left shoulder\n(°, + up)"),
        (spine_tilt(motion.baps)[:, None] * _DEG_PER_UNIT, ["sum of tilts"],
         "spine tilt\n(°, + forward)"),
    ]
    for ax, (values, labels, ylabel) in zip(axes[2:], tracks):
        for column, label in enumerate(labels):
            ax.plot(times, values[:, column], lw=1.2, label=label)
        ax.set_ylabel(ylabel, rotation=0, ha="right", va="center", fontsize=8)
        ax.legend(loc="upper right", fontsize=6, frameon=False)
    if transcript is not None:
        bursts = [(b.start_s, b.end_s) for b in find_bursts(transcript)]
        source = "transcript"
    elif intensity is not None:
        bursts = [(t, t) for t in _intensity_peaks(times, intensity)]
        source = f"audio's intensity peaks (>= {PEAK_PROMINENCE_DB:g} dB prominent)"
    else:
        bursts, source = [], ""
    for ax in axes:
        ax.tick_params(labelsize=7)
        for k, (start, end) in enumerate(bursts):
            # bursts follow each other without a gap: alternate the shade, line at each onset
            if end > start:
                ax.axvspan(start, end, color="#ffb74d", alpha=0.28 if k % 2 else 0.14, lw=0,
                           zorder=0)
            ax.axvline(start, color="#ef6c00", alpha=0.6, lw=0.7, zorder=0)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(0.0, max(motion.duration_s, 1e-3))
    path = Path(path)
    figure.canvas.draw()
    write_png(path, np.asarray(figure.canvas.buffer_rgba()))
    return PlotInfo(path, len(bursts), source, transcript_path)
