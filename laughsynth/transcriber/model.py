"""The transcriber's model: Gaussian classes with one shared covariance (LDA) and an HMM on top.

States are pseudo-phoneme classes with their airflow: ``"a"`` (exhaled), ``"fricative:in"``
(inhaled), ... only the states the training corpus holds. Each state's feature vectors
(:mod:`laughsynth.transcriber.features`, standardized) are a Gaussian with its own mean and a
covariance shared by all states (linear discriminant analysis: with 15-30k frames and 51
dimensions one pooled covariance is well estimated, per-state ones for rare states are not),
shrunk toward its diagonal by :data:`SHRINKAGE`. The frame-to-frame transition probabilities
are counted on the training transcripts (add-one smoothed), so the Viterbi path
(:mod:`laughsynth.transcriber.decode`) prefers sequences laughter has (h before a, an
inhalation after a bout).

Files (a directory, the model bundle's conventions: a JSON manifest and arrays read with
``allow_pickle=False`` through the bundle's checked reader)::

    MODEL_DIR/
      manifest.json    format "laughsynth-transcriber", format_version, states, feature
                       layout, acoustic weight, provenance (corpus, held-out laughs, scores)
      transcriber.npz  mean, scale (standardization), means, precision, log_priors,
                       log_transitions
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..phonemes import PHONEME_INDEX
from .features import CONTEXT_OFFSETS, N_BASE, N_FEATURES

FORMAT = "laughsynth-transcriber"
FORMAT_VERSION = 1
ARRAYS_FILE = "transcriber.npz"
#: Weight of the pooled covariance's diagonal in the shrunk covariance.
SHRINKAGE = 0.05
#: Stacked context frames are not independent evidence: the frame log-likelihoods are scaled
#: by this before they meet the transition probabilities.
DEFAULT_ACOUSTIC_WEIGHT = 0.3
#: Suffix of an inhaled state's name.
INHALED_SUFFIX = ":in"
#: A model's arrays may hold at most this many bytes (a real one holds about 25 kB).
MAX_MODEL_BYTES = 16 * 2**20
_ARRAY_NAMES = ("mean", "scale", "means", "precision", "log_priors", "log_transitions")


def state_name(phoneme: str, inhaled: bool) -> str:
    """The state of a class and airflow (``"a"``, ``"ne:in"``); silence is never inhaled."""
    return f"{phoneme}{INHALED_SUFFIX}" if inhaled and phoneme != "sil" else phoneme


def split_state(state: str) -> tuple[str, bool]:
    """(class, inhaled) of a state name."""
    if state.endswith(INHALED_SUFFIX):
        return state[: -len(INHALED_SUFFIX)], True
    return state, False


@dataclass(frozen=True, eq=False)
class TranscriberModel:
    """A fitted transcriber (see the module docstring); arrays over K states and D features."""

    states: tuple[str, ...]
    mean: np.ndarray              # (D,) feature means of the training frames
    scale: np.ndarray             # (D,) their standard deviations
    means: np.ndarray             # (K, D) state means, standardized features
    precision: np.ndarray         # (D, D) inverse of the shared covariance
    log_priors: np.ndarray        # (K,) log share of each state's frames
    log_transitions: np.ndarray   # (K, K) log P(state j at t+1 | state i at t)
    acoustic_weight: float = DEFAULT_ACOUSTIC_WEIGHT
    provenance: dict = field(default_factory=dict)
    path: Path | None = None

    def log_likelihoods(self, features: np.ndarray) -> np.ndarray:
        """Log density of every frame under every state up to a per-frame constant, (n, K)."""
        x = (features - self.mean) / self.scale
        weights = self.means @ self.precision          # (K, D)
        bias = -0.5 * np.einsum("kd,kd->k", weights, self.means)
        return x @ weights.T + bias

    def index(self, state: str) -> int | None:
        """Position of a state, None when the model has no such state."""
        return self.states.index(state) if state in self.states else None


def fit_model(features: list, states: list, provenance: dict | None = None,
              acoustic_weight: float = DEFAULT_ACOUSTIC_WEIGHT) -> TranscriberModel:
    """Fit the state Gaussians and transitions on labelled recordings.

    Parameters
    ----------
    features : list of ndarray, shape (n_i, N_FEATURES)
        Feature vectors of each training recording.
    states : list of sequence of str, length n_i
        The state of every frame of each recording (from its transcript).
    provenance : dict, optional
        Stored in the manifest.
    acoustic_weight : float
        See :data:`DEFAULT_ACOUSTIC_WEIGHT`.
    """
    if not features:
        raise InputError("no training recordings for the transcriber")
    names = sorted({s for seq in states for s in seq},
                   key=lambda s: (PHONEME_INDEX[split_state(s)[0]], s))
    if "sil" not in names:
        names.insert(0, "sil")
    lookup = {name: k for k, name in enumerate(names)}
    x = np.vstack(features)
    y = np.concatenate([[lookup[s] for s in seq] for seq in states]).astype(int)
    mean = x.mean(axis=0)
    scale = np.maximum(x.std(axis=0), 1e-6)
    z = (x - mean) / scale
    k = len(names)
    counts = np.bincount(y, minlength=k).astype(float)
    means = np.zeros((k, z.shape[1]))
    for s in range(k):
        if counts[s]:
            means[s] = z[y == s].mean(axis=0)
    residual = z - means[y]
    covariance = residual.T @ residual / max(len(y) - k, 1)
    covariance = (1 - SHRINKAGE) * covariance + SHRINKAGE * np.diag(np.diag(covariance))
    precision = np.linalg.inv(covariance + 1e-6 * np.eye(z.shape[1]))
    transitions = np.ones((k, k))
    for seq in states:
        idx = np.array([lookup[s] for s in seq], dtype=int)
        np.add.at(transitions, (idx[:-1], idx[1:]), 1.0)
    transitions /= transitions.sum(axis=1, keepdims=True)
    priors = (counts + 1.0) / (counts.sum() + k)
    return TranscriberModel(
        states=tuple(names), mean=mean, scale=scale, means=means, precision=precision,
        log_priors=np.log(priors), log_transitions=np.log(transitions),
        acoustic_weight=float(acoustic_weight), provenance=dict(provenance or {}),
    )


# -- files ---------------------------------------------------------------------------------------
def default_transcriber_path() -> Path:
    """The shipped model: inside the installed package, else the repository's models/."""
    here = Path(__file__).resolve().parent.parent
    for candidate in (here / "models" / "transcriber", here.parent / "models" / "transcriber"):
        if (candidate / "manifest.json").is_file():
            return candidate
    raise InputError("the default transcriber model is missing from this installation "
                     "(reinstall laughsynth)")


def save_model(model: TranscriberModel, path) -> Path:
    """Write a model directory atomically; only an empty directory or a transcriber model
    directory is replaced."""
    import shutil
    import tempfile

    from ..bundle import _save_npz_deterministic
    from ..io.atomic import replace_directory
    from ..validation import check_path

    target = check_path(path, "transcriber model directory")
    if target.exists() and not target.is_dir():
        raise InputError("exists and is not a directory; choose another -o", target)
    if target.exists():
        others = sorted(p.name for p in target.iterdir()
                        if p.name not in ("manifest.json", ARRAYS_FILE))
        if others:
            raise InputError(f"exists and holds other files ({others[0]}); choose another -o",
                             target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.laughsynth-", dir=target.parent))
    except OSError as exc:
        raise InputError(f"cannot write here ({exc.strerror or exc})", target) from None
    try:
        tmp.chmod(0o755)
        manifest = {
            "format": FORMAT, "format_version": FORMAT_VERSION, "states": list(model.states),
            "n_features": int(model.mean.size), "n_base_features": N_BASE,
            "context_offsets": list(CONTEXT_OFFSETS),
            "acoustic_weight": model.acoustic_weight, "provenance": model.provenance,
        }
        text = json.dumps(manifest, indent=2, sort_keys=True, ensure_ascii=True)
        (tmp / "manifest.json").write_text(text + "\n", "utf-8")
        _save_npz_deterministic(tmp / ARRAYS_FILE, {
            name: np.asarray(getattr(model, name), dtype=np.float64) for name in _ARRAY_NAMES})
        replace_directory(tmp, target)
    except OSError as exc:
        raise InputError(f"cannot write the transcriber model ({exc.strerror or exc})",
                         target) from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target


def _check_manifest(manifest, directory: Path) -> tuple[tuple[str, ...], float]:
    if manifest is None:
        raise InputError("not a transcriber model (no manifest.json)", directory)
    if manifest.get("format") != FORMAT:
        raise InputError(f"manifest.json is not a {FORMAT} manifest", directory)
    if manifest.get("format_version") != FORMAT_VERSION:
        raise InputError(f"unsupported format_version {manifest.get('format_version')!r} "
                         f"(this laughsynth reads {FORMAT_VERSION})", directory)
    if (manifest.get("n_features") != N_FEATURES or manifest.get("n_base_features") != N_BASE
            or manifest.get("context_offsets") != list(CONTEXT_OFFSETS)):
        raise InputError("manifest.json: the feature layout is not this laughsynth's "
                         f"({N_FEATURES} features)", directory)
    states = manifest.get("states")
    if (not isinstance(states, list) or not states or len(states) > 2 * len(PHONEME_INDEX)
            or not all(isinstance(s, str) and split_state(s)[0] in PHONEME_INDEX
                       for s in states)
            or len(set(states)) != len(states) or "sil" not in states):
        raise InputError("manifest.json: 'states' must be distinct pseudo-phoneme states "
                         "holding 'sil'", directory)
    weight = manifest.get("acoustic_weight")
    if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not 0 < weight <= 10:
        raise InputError("manifest.json: 'acoustic_weight' must be a number in (0, 10]",
                         directory)
    provenance = manifest.get("provenance", {})
    if not isinstance(provenance, dict):
        raise InputError("manifest.json: 'provenance' must be an object", directory)
    return tuple(states), float(weight)


def read_model(path) -> TranscriberModel:
    """Read and check a transcriber model directory (no pickle; every array checked)."""
    from ..bundle import _read_manifest, _read_npz
    from ..validation import check_path

    directory = check_path(path, "transcriber model directory")
    if not directory.is_dir():
        raise InputError("transcriber model directory not found", directory)
    manifest = _read_manifest(directory)
    states, weight = _check_manifest(manifest, directory)
    file = directory / ARRAYS_FILE
    if not file.exists():
        raise InputError(f"{ARRAYS_FILE} is missing", directory)
    arrays = _read_npz(file, directory, [MAX_MODEL_BYTES, MAX_MODEL_BYTES])
    k, d = len(states), N_FEATURES
    shapes = {"mean": (d,), "scale": (d,), "means": (k, d), "precision": (d, d),
              "log_priors": (k,), "log_transitions": (k, k)}
    for name, shape in shapes.items():
        array = arrays.get(name)
        if array is None or array.shape != shape or array.dtype.kind != "f":
            got = "missing" if array is None else f"{array.dtype} {array.shape}"
            raise InputError(f"{ARRAYS_FILE}: {name} must be float {shape}, got {got}",
                             directory)
        if not np.all(np.isfinite(array)):
            raise InputError(f"{ARRAYS_FILE}: {name} holds non-finite values", directory)
    if np.any(arrays["scale"] <= 0) or np.any(arrays["log_priors"] > 0) \
            or np.any(arrays["log_transitions"] > 1e-9):
        raise InputError(f"{ARRAYS_FILE}: scales must be positive and log probabilities <= 0",
                         directory)
    return TranscriberModel(
        states=states, **{name: np.asarray(arrays[name], dtype=np.float64) for name in shapes},
        acoustic_weight=weight, provenance=dict(manifest.get("provenance", {})),
        path=directory,
    )


_CACHE: dict = {}


def load_transcriber(model=None) -> TranscriberModel:
    """A model from a directory (cached while its files are unchanged), a model, or None for
    the shipped default."""
    if isinstance(model, TranscriberModel):
        return model
    directory = default_transcriber_path() if model is None else Path(model)
    try:
        stamp = tuple((p.stat().st_mtime_ns, p.stat().st_size)
                      for p in (directory / "manifest.json", directory / ARRAYS_FILE))
    except (OSError, TypeError, ValueError):
        return read_model(model if model is not None else directory)
    key = str(directory.resolve())
    cached = _CACHE.get(key)
    if cached is not None and cached[0] == stamp:
        return cached[1]
    loaded = read_model(directory)
    _CACHE[key] = (stamp, loaded)
    return loaded
