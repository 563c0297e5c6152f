"""The paper's BML shoulder shake, measured: still, shaking, back to neutral; INT and VEL.

    python scripts/bml_shoulder.py

Realizes ``<shoulder id="s1" start="1.0" end="3.0" lexeme="shake" side="both" intensity="I"
velocity="V"/>`` (paper §3.3.2) at 25 fps for (I, V) in (1, 1), (0.2, 1), (1, 0) and prints, for
the left clavicle (BAP 24, 1e-5 rad): the largest |value| before 1.0 s, between 1.0 and 3.0 s,
and from 3.5 s (the 0.5 s release) on; the 5th-95th percentile range between 1.5 and 3.0 s; and
the spectrum's peak there (shoulder F1, Hz; zero-padded FFT of the 1.0-3.0 s stretch). Then a
``<laugh>`` with the example's audio: the files written and the audio's length.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from laughsynth import realize_bml

ROOT = Path(__file__).resolve().parents[1]
SHAKE = ('<bml id="b1" xmlns="http://www.bml-initiative.org/bml/bml-1.0"><shoulder id="s1" '
         'start="1.0" end="3.0" lexeme="shake" side="both" intensity="{i}" velocity="{v}"/>'
         '</bml>')


def measure(intensity: float, velocity: float) -> str:
    animation = realize_bml(SHAKE.format(i=intensity, v=velocity))
    ids, values = animation.parameters("bap")
    shoulder = values[:, ids.index(24)]
    t = np.arange(shoulder.size) / animation.fps
    before = np.abs(shoulder[t < 1.0]).max()
    during = np.abs(shoulder[(t >= 1.0) & (t <= 3.0)]).max()
    after = np.abs(shoulder[t >= 3.5]).max() if np.any(t >= 3.5) else 0.0
    steady = shoulder[(t >= 1.5) & (t <= 3.0)]
    swing = np.subtract(*np.percentile(steady, [95, 5]))
    stretch = shoulder[(t >= 1.0) & (t <= 3.0)]
    stretch = (stretch - stretch.mean()) * np.hanning(stretch.size)
    n = 4096
    spectrum = np.abs(np.fft.rfft(stretch, n))
    frequencies = np.fft.rfftfreq(n, 1 / animation.fps)
    peak = frequencies[np.argmax(spectrum[1:]) + 1]
    return (f"INT {intensity:g} VEL {velocity:g}: |BAP 24| max before 1.0 s {before:.0f}, "
            f"1.0-3.0 s {during:.0f}, from 3.5 s {after:.0f}; swing 1.5-3.0 s {swing:.0f}; "
            f"F1 {peak:.2f} Hz; {animation.n_frames} frames")


def main() -> None:
    for intensity, velocity in ((1, 1), (0.2, 1), (1, 0)):
        print(measure(intensity, velocity))
    example = ROOT / "corpora" / "example"
    document = ('<bml id="b2" xmlns="http://www.bml-initiative.org/bml/bml-1.0">'
                f'<laugh id="l1" start="0.5" audio="{example / "laugh.wav"}" '
                f'transcript="{example / "laugh.lab"}"/>'
                '<shoulder id="s1" start="l1:end" end="l1:end+1" lexeme="UP"/></bml>')
    with tempfile.TemporaryDirectory() as folder:
        animation = realize_bml(document)
        written = animation.save(Path(folder) / "laugh_bml")
        print(f"<laugh> with audio: wrote {', '.join(p.name for p in written)}; audio "
              f"{animation.audio.size / animation.sample_rate:.2f} s, {animation.n_frames} frames")


if __name__ == "__main__":
    main()
