"""The face grows with the laugh: the Duchenne display scaled by INT, the smile held through it.

The lips/jaw models follow the energy of each frame relative to the laugh's own loudest one, and
unit selection replays captured segments: by themselves they give a soft giggle and a loud guffaw
nearly the same face. Two rules on top (beyond the paper):

* **Scale** (:func:`scale_display`): every FAP of the Duchenne display -- jaw (3), the lips,
  lip corners, cheeks, eyelids (narrowed eyes), and the head's rotation -- is multiplied by the
  display gain of INT, ``0.55 + 0.9 INT`` (:func:`laughsynth.bursts.display_gain`: 1 at
  INT 0.5, the models' own scale; 0.73 at 0.2, 1.36 at 0.9). INT is estimated from the audio in
  a way that does not depend on the recording's gain alone
  (:func:`laughsynth.bursts.estimate_intensity`), or given.
* **Hold** (:func:`hold_smile`): the lip-corner pull and the cheek raise do not drop between
  bursts: a peak hold keeps each at its recent high, decaying with a 1.5 s time constant while
  the laughter is on (its short pauses included) and a 0.35 s one in the long silences between
  laughter episodes, where the face relaxes. A smile rises as fast as the models raise it.
"""

from __future__ import annotations

import numpy as np

from ..timeline import Track

#: FAPs of the smile that are held: raise_l/r_cornerlip (12, 13, 59, 60), lift_l/r_cheek (41, 42).
SMILE_FAPS: tuple[int, ...] = (12, 13, 41, 42, 59, 60)
#: How fast a held smile fades, seconds (time constants): slowly while the laughter is on (its
#: short pauses included), quickly in the long silences between laughter episodes.
HOLD_DECAY_S, RELAX_DECAY_S = 1.5, 0.35


def scale_display(track: Track, gain: float) -> Track:
    """Every value times ``gain`` (the display is the FAPs' departure from the neutral face)."""
    return Track(track.kind, track.ids, track.values * float(gain))


def hold_smile(track: Track, activity, fps: float) -> Track:
    """The smile FAPs of ``track`` held through the laughter: each frame takes at least the
    previous frame's value times a decay (a peak hold), slow while ``activity`` (1 inside
    laughter episodes, per frame) is on and fast where it is off, so the smile stays up between
    bursts and relaxes in long silences. Other FAPs pass unchanged."""
    active = np.asarray(activity, dtype=float)
    active = np.concatenate([active, np.zeros(max(track.n_frames - active.size, 0))])
    decay = np.where(active[: track.n_frames] > 0, np.exp(-1.0 / (HOLD_DECAY_S * fps)),
                     np.exp(-1.0 / (RELAX_DECAY_S * fps))).tolist()
    values = track.values.copy()
    for column, ident in enumerate(track.ids):
        if ident in SMILE_FAPS:
            values[:, column] = np.fromiter(_peak_hold(values[:, column].tolist(), decay),
                                            float, count=track.n_frames)
    return Track(track.kind, track.ids, values)


def _peak_hold(series: list, decay: list):
    """Yield each frame's held value: the frame's own, or the previous held one times the
    frame's decay when that is larger (plain floats, straight into ``np.fromiter``)."""
    held = 0.0
    for value, factor in zip(series, decay):
        held *= factor
        # max(value, held) without the call: value unless held is larger (ties keep value)
        if not held > value:
            held = value
        yield held
