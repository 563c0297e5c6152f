"""The contextual features of the face models, and how prosody is normalized into them.

SPEC §3: the features θ fed to the lip/jaw models must not depend on the speaker or the recording
gain, so F0 is taken in semitones re the utterance median and intensity in dB re the utterance
maximum. :class:`FeatureNormalization` names that normalization; a model bundle stores it, so
training and synthesis compute the same features (both go through
:func:`laughsynth.frontend.analyze_laugh`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import median
from .errors import InputError
from .prosody import INTENSITY_FLOOR_DB, Prosody
from .validation import check_number

FEATURE_METHODS = ("semitones_re_median__db_re_max",)
"""Known normalization methods of :func:`contextual_features`."""


@dataclass(frozen=True)
class FeatureNormalization:
    """How prosody becomes the contextual features of the face models (stored in a model bundle).

    Attributes
    ----------
    method : str
        ``"semitones_re_median__db_re_max"``: column 0 = F0 in semitones re the utterance median
        F0 of voiced frames (0 in unvoiced frames); column 1 = intensity in dB re the utterance
        maximum, floored at ``energy_floor_db``.
    energy_floor_db : float
        Lowest value of the energy column in dB re the maximum (negative; default -60 dB).
    """

    method: str = "semitones_re_median__db_re_max"
    energy_floor_db: float = -60.0

    def __post_init__(self):
        if self.method not in FEATURE_METHODS:
            raise InputError(
                f"unknown feature normalization method {self.method!r} "
                f"(known: {', '.join(FEATURE_METHODS)})"
            )
        floor = check_number(self.energy_floor_db, "energy_floor_db", high=0.0,
                             high_inclusive=False)
        object.__setattr__(self, "energy_floor_db", floor)

    def to_dict(self) -> dict:
        """JSON-able form, for a model bundle's manifest."""
        return {"method": self.method, "energy_floor_db": self.energy_floor_db}

    @classmethod
    def from_dict(cls, data) -> FeatureNormalization:
        """Inverse of :meth:`to_dict`; InputError on an unknown method or unknown keys."""
        if not isinstance(data, dict):
            raise InputError(f"feature normalization must be a mapping, not {type(data).__name__}")
        unknown = sorted(set(data) - {"method", "energy_floor_db"})
        if unknown:
            raise InputError(f"unknown feature normalization keys: {', '.join(map(str, unknown))}")
        if "method" not in data:
            raise InputError("feature normalization has no 'method'")
        return cls(**data)


def contextual_features(
    prosody: Prosody, normalization: FeatureNormalization | None = None
) -> np.ndarray:
    """The per-frame contextual features of the face models.

    Parameters
    ----------
    prosody : Prosody
    normalization : FeatureNormalization, optional
        Default ``FeatureNormalization()``.

    Returns
    -------
    ndarray of float, shape (n_frames, 2)
        Column 0: F0 in semitones re the median F0 of the voiced frames,
        ``12 * log2(f0 / median)``; unvoiced frames are 0 (the speaker's median, i.e. neutral),
        and so is every frame when nothing is voiced. Column 1: intensity in dB re the utterance
        maximum (<= 0), floored at ``energy_floor_db``; frames at the intensity floor (no signal)
        get ``energy_floor_db``, so fully silent audio is ``energy_floor_db`` everywhere.
        Never NaN.
    """
    normalization = FeatureNormalization() if normalization is None else normalization
    f0_hz = prosody.f0_hz
    voiced = prosody.voiced
    semitones = np.zeros(prosody.n_frames)
    if np.any(voiced):
        median_hz = median(f0_hz[voiced])
        semitones[voiced] = 12.0 * np.log2(f0_hz[voiced] / median_hz)

    floor_db = normalization.energy_floor_db
    intensity_db = prosody.intensity_db
    has_signal = np.isfinite(intensity_db) & (intensity_db > INTENSITY_FLOOR_DB)
    energy = np.full(prosody.n_frames, floor_db)
    if np.any(has_signal):
        relative = intensity_db[has_signal] - float(np.max(intensity_db[has_signal]))
        energy[has_signal] = np.maximum(relative, floor_db)
    return np.column_stack([semitones, energy])
