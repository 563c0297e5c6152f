"""Per-frame feature vectors for the transcriber's classifier, from the 10 ms measurements.

Each frame gets :data:`N_BASE` numbers that do not depend on the recording's gain:

* 12 **cepstra** c1..c12 (orthonormal DCT-II of the mel log spectrum, c0 dropped): the
  spectral shape, i.e. the vowel quality (formants) and the tilt that tells an h (flat, noisy)
  from a vowel (falling) and a nasal hum (low);
* the **level re the loudest frame** and **re the noise floor** (dB / 10, clipped to [-6, 0]
  and [0, 6]): a burst's nucleus is near the top, an h 8-12 dB below it, silence at the floor;
* the **periodicity** (voicing, [0, 1]) and log10 of the **zero-crossing rate**;
* the **slope** of the intensity (dB per 10 ms over +-20 ms, / 10): rising on an onset.

The vector of a frame stacks the base numbers of the frames :data:`CONTEXT_OFFSETS` away (edges
repeat the first or last frame), so the classifier sees 50 ms either side: an h is the noise
*before* a vowel, an inhalation noise with no vowel after it.
"""

from __future__ import annotations

import numpy as np

from .analysis import N_MEL, Frames
from .segmentation import Landmarks

#: Cepstra kept (c1..c12).
N_CEPSTRA = 12
#: Numbers per frame before stacking the context.
N_BASE = N_CEPSTRA + 5
#: Frames stacked into one vector (10 ms each).
CONTEXT_OFFSETS = (-5, 0, 5)
#: Length of a feature vector.
N_FEATURES = N_BASE * len(CONTEXT_OFFSETS)
#: Range of the two level features, dB.
LEVEL_RANGE_DB = 60.0


def _dct_matrix(n_in: int, n_out: int) -> np.ndarray:
    """Orthonormal DCT-II rows 1..n_out (shape (n_in, n_out))."""
    k = np.arange(1, n_out + 1)
    m = np.arange(n_in)
    return np.sqrt(2.0 / n_in) * np.cos(np.pi * (m[:, None] + 0.5) * k[None, :] / n_in)


_DCT = _dct_matrix(N_MEL, N_CEPSTRA)


def base_features(frames: Frames, landmarks: Landmarks) -> np.ndarray:
    """The :data:`N_BASE` gain-independent numbers of every frame, shape (n, N_BASE)."""
    envelope = frames.envelope_db
    # the mel floor (1e-12) reads as a flat spectrum: digital silence has zero cepstra
    cepstra = (frames.mel_db @ _DCT) / 10.0
    re_top = np.clip(envelope - landmarks.top_db, -LEVEL_RANGE_DB, 0.0) / 10.0
    re_floor = np.clip(envelope - landmarks.floor_db, 0.0, LEVEL_RANGE_DB) / 10.0
    padded = np.pad(envelope, 2, mode="edge")
    slope = np.clip((padded[4:] - padded[:-4]) / 4.0, -10.0, 10.0) / 10.0
    zcr = np.log10(frames.zcr + 1e-3)
    return np.column_stack([cepstra, re_top, re_floor, frames.periodicity, zcr, slope])


def stack_context(base: np.ndarray) -> np.ndarray:
    """Stack the rows :data:`CONTEXT_OFFSETS` away beside each row (edges repeated)."""
    n = base.shape[0]
    index = np.arange(n)
    return np.hstack([base[np.clip(index + offset, 0, n - 1)] for offset in CONTEXT_OFFSETS])


def frame_features(frames: Frames, landmarks: Landmarks) -> np.ndarray:
    """Feature vectors of every frame, shape (n, :data:`N_FEATURES`)."""
    return stack_context(base_features(frames, landmarks))
