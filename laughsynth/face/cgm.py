"""Contextual Gaussian model (CGM) of the lips and jaw (Ding et al., AAMAS 2014; paper §4.1, Eq. 5).

For each pseudo-phoneme class c, the lip and jaw FAPs y of a frame (23 values in FAPU counts, see
:data:`laughsynth.parameters.LIP_JAW_FAPS`) are Gaussian with a mean that depends linearly on the
frame's contextual features θ (normalized pitch and energy, SPEC §3)::

    y | θ, c  ~  N( W_c θ + μ̄_c ,  Σ_c )

Fitting is maximum likelihood (:func:`fit_cgm`). Because every output shares the same regressors
θ, the maximum-likelihood estimate of (W, μ̄) is ordinary least squares for any Σ (a seemingly
unrelated regression with identical regressors reduces to per-output OLS), and Σ is then the
residual scatter divided by the number of frames.

Classes with too few frames get no model of their own and use a pooled model fitted on every frame
(key 0, :func:`fit_cgm_per_class`). :func:`smooth_joins` removes the jumps that switching models
causes where the class changes from one frame to the next.

This module is on the render path: numpy only.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..arrays import sorted_unique
from ..errors import InputError

#: Class key of the pooled model (pseudo-phoneme indices are 1..14).
POOLED_KEY = 0

#: Names of the arrays written by :meth:`CGMArrays.to_arrays`.
ARRAY_NAMES: tuple[str, ...] = ("classes", "weights", "offsets", "covariances", "counts")


def default_min_frames(d_theta: int, d_out: int) -> int:
    """Fewest frames a class needs for a model of its own.

    ``max(50, 10 * (d_theta + 1), 2 * (d_out + d_theta + 1))``: about ten frames per mean
    parameter of each output, twice the frames that make the residual covariance full rank, and
    never fewer than 50 frames (2 s at 25 fps). For the 23 lip/jaw FAPs and θ = (pitch, energy)
    this is 52 frames.
    """
    return max(50, 10 * (d_theta + 1), 2 * (d_out + d_theta + 1))


def _as_2d(name: str, values, n_rows: int | None = None) -> np.ndarray:
    """Float array of shape (n, d); a 1-D input is one column."""
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numeric") from None
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2:
        raise InputError(f"{name} must be 1-D or 2-D, got shape {array.shape}")
    if n_rows is not None and array.shape[0] != n_rows:
        raise InputError(f"{name} has {array.shape[0]} rows, expected {n_rows}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name} holds NaN or infinite values")
    return array


def _as_keys(class_keys, n_rows: int | None = None) -> np.ndarray:
    """Integer class keys of shape (n,); a scalar is repeated over ``n_rows`` frames."""
    keys = np.asarray(class_keys)
    if keys.ndim == 0 and n_rows is not None:
        keys = np.full(n_rows, keys)
    if keys.ndim != 1:
        raise InputError(f"class keys must be 1-D, got shape {keys.shape}")
    if n_rows is not None and keys.shape[0] != n_rows:
        raise InputError(f"{keys.shape[0]} class keys for {n_rows} frames")
    if keys.dtype.kind in "iu":
        return keys.astype(np.int64)
    if keys.dtype.kind == "f" and np.all(np.isfinite(keys)) and np.all(keys == np.round(keys)):
        return keys.astype(np.int64)
    if keys.dtype.kind == "b" or keys.size == 0:
        return keys.astype(np.int64)
    raise InputError("class keys must be integers (pseudo-phoneme indices 1..14)")


def fit_cgm(theta, y, ridge: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Maximum-likelihood fit of one class's model y ~ N(W θ + μ̄, Σ).

    The mean parameters are least squares (the MLE of a Gaussian with a linear mean, since every
    output has the same regressors). θ is centred before solving so that a feature that is
    constant within the class (e.g. pitch over unvoiced frames) gets weight 0 instead of trading
    off against the offset. Σ is the ML residual covariance (divided by n, not n - 1) plus a
    diagonal loading that keeps it positive definite when there are few frames or an output
    never moves.

    Parameters
    ----------
    theta : array_like, shape (n, d_theta) or (n,)
        Contextual features per frame (normalized pitch in semitones, energy in dB; d_theta may
        be 0, giving a plain Gaussian).
    y : array_like, shape (n, d_out) or (n,)
        Outputs per frame (FAP values, FAPU counts).
    ridge : float, default 1e-6
        Diagonal loading relative to the mean residual variance: Σ = S + ridge·(tr S / d_out)·I
        (ridge·I in output units² when S is zero). Dimensionless, >= 0.

    Returns
    -------
    W : ndarray, shape (d_out, d_theta)
        Output units per feature unit.
    mu_bar : ndarray, shape (d_out,)
        Output units; the mean at θ = 0.
    cov : ndarray, shape (d_out, d_out)
        Output units².
    """
    y = _as_2d("y", y)
    theta = _as_2d("theta", theta, y.shape[0])
    if y.shape[0] < 1:
        raise InputError("cannot fit a contextual Gaussian model to 0 frames")
    if not (np.isfinite(ridge) and ridge >= 0):
        raise InputError(f"ridge must be a finite number >= 0, not {ridge!r}")
    n_frames, d_out = y.shape
    theta_mean = theta.mean(axis=0)
    y_mean = y.mean(axis=0)
    theta_centred = theta - theta_mean
    y_centred = y - y_mean
    if theta.shape[1]:
        solution, *_ = np.linalg.lstsq(theta_centred, y_centred, rcond=None)
        weights = solution.T
    else:
        weights = np.zeros((d_out, 0))
    offset = y_mean - weights @ theta_mean
    residuals = y_centred - theta_centred @ weights.T
    cov = residuals.T @ residuals / n_frames
    cov = 0.5 * (cov + cov.T)
    scale = np.trace(cov) / d_out
    cov[np.diag_indices(d_out)] += ridge * (scale if scale > 0 else 1.0)
    return weights, offset, cov


@dataclass(eq=False)
class CGMArrays:
    """A fitted set of per-class contextual Gaussian models, as plain arrays.

    Attributes
    ----------
    classes : ndarray of int, shape (K,)
        Class keys: pseudo-phoneme indices 1..14, and :data:`POOLED_KEY` (0) for the pooled model,
        which must be present. Keys are unique.
    weights : ndarray, shape (K, d_out, d_theta)
        W per class (output units per feature unit).
    offsets : ndarray, shape (K, d_out)
        μ̄ per class (output units).
    covariances : ndarray, shape (K, d_out, d_out)
        Σ per class (output units², symmetric positive definite).
    counts : ndarray of int, shape (K,)
        Training frames per model (the pooled model counts every frame).

    Frames whose class has no row (unseen in training, or too few frames) use the pooled model.
    """

    classes: np.ndarray
    weights: np.ndarray
    offsets: np.ndarray
    covariances: np.ndarray
    counts: np.ndarray
    _cholesky: np.ndarray = field(init=False, repr=False)
    _sorted_classes: np.ndarray = field(init=False, repr=False)
    _sorted_rows: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        arrays = {}
        for name in ARRAY_NAMES:
            array = np.asarray(getattr(self, name))
            if array.dtype.kind not in "iuf":
                raise InputError(f"CGM array {name!r} must be numeric, not {array.dtype}")
            if not np.all(np.isfinite(array)):
                raise InputError(f"CGM array {name!r} holds NaN or infinite values")
            arrays[name] = array
        expected_ndim = {"classes": 1, "weights": 3, "offsets": 2, "covariances": 3, "counts": 1}
        for name, ndim in expected_ndim.items():
            if arrays[name].ndim != ndim:
                raise InputError(
                    f"CGM array {name!r} must be {ndim}-D, got shape {arrays[name].shape}"
                )
        n_models = arrays["classes"].shape[0]
        d_out, d_theta = arrays["weights"].shape[1:]
        expected_shape = {
            "weights": (n_models, d_out, d_theta),
            "offsets": (n_models, d_out),
            "covariances": (n_models, d_out, d_out),
            "counts": (n_models,),
        }
        for name, shape in expected_shape.items():
            if arrays[name].shape != shape:
                raise InputError(
                    f"CGM array {name!r} has shape {arrays[name].shape}, expected {shape} "
                    f"({n_models} classes, {d_out} outputs, {d_theta} features)"
                )
        if d_out < 1:
            raise InputError("CGM arrays describe 0 outputs")
        for name in ("classes", "counts"):
            if np.any(arrays[name] != np.round(arrays[name])) or np.any(arrays[name] < 0):
                raise InputError(f"CGM array {name!r} must hold integers >= 0")
        classes = arrays["classes"].astype(np.int64)
        if sorted_unique(classes).size != classes.size:
            raise InputError(f"CGM class keys are not unique: {classes.tolist()}")
        if POOLED_KEY not in classes:
            raise InputError(f"CGM arrays lack the pooled model (class key {POOLED_KEY})")
        covariances = arrays["covariances"].astype(np.float64)
        asymmetry = np.abs(covariances - np.swapaxes(covariances, 1, 2)).max()
        if asymmetry > 1e-9 * max(np.abs(covariances).max(), 1e-300):
            raise InputError("CGM covariances are not symmetric")
        try:
            cholesky = np.linalg.cholesky(covariances)
        except np.linalg.LinAlgError:
            raise InputError("CGM covariances are not positive definite") from None
        self.classes = classes
        self.weights = arrays["weights"].astype(np.float64)
        self.offsets = arrays["offsets"].astype(np.float64)
        self.covariances = covariances
        self.counts = arrays["counts"].astype(np.int64)
        self._cholesky = cholesky
        order = np.argsort(classes)
        self._sorted_classes = classes[order]
        self._sorted_rows = order

    @property
    def d_out(self) -> int:
        """Number of outputs (23 for the lip/jaw FAPs)."""
        return self.offsets.shape[1]

    @property
    def d_theta(self) -> int:
        """Number of contextual features (2: pitch, energy)."""
        return self.weights.shape[2]

    def model_rows(self, class_keys) -> np.ndarray:
        """Row of the model used for each class key: its own, else the pooled model's."""
        keys = _as_keys(class_keys)
        positions = np.searchsorted(self._sorted_classes, keys).clip(0, self.classes.size - 1)
        found = self._sorted_classes[positions] == keys
        pooled_row = int(np.flatnonzero(self.classes == POOLED_KEY)[0])
        return np.where(found, self._sorted_rows[positions], pooled_row)

    def _inputs(self, class_keys, theta) -> tuple[np.ndarray, np.ndarray]:
        theta = np.asarray(theta, dtype=np.float64)
        if theta.ndim == 1 and self.d_theta == 1:
            theta = theta[:, None]
        if theta.ndim != 2 or theta.shape[1] != self.d_theta:
            raise InputError(
                f"theta must have shape (n_frames, {self.d_theta}), got {theta.shape}"
            )
        theta = _as_2d("theta", theta)
        rows = self.model_rows(_as_keys(class_keys, theta.shape[0]))
        return rows, theta

    def predict_mean(self, class_keys, theta) -> np.ndarray:
        """Conditional mean W_c θ + μ̄_c of every frame.

        Parameters
        ----------
        class_keys : array_like of int, shape (n,) or scalar
            Pseudo-phoneme index of each frame (1..14); unknown keys use the pooled model.
        theta : array_like, shape (n, d_theta)
            Contextual features per frame (normalized pitch in semitones, energy in dB).

        Returns
        -------
        ndarray, shape (n, d_out)
            Output units (FAPU counts for the lip/jaw FAPs).
        """
        rows, theta = self._inputs(class_keys, theta)
        return np.einsum("nij,nj->ni", self.weights[rows], theta) + self.offsets[rows]

    def log_likelihood(self, class_keys, theta, y) -> np.ndarray:
        """Log-density (natural log) of each frame's outputs under its class's model.

        Returns
        -------
        ndarray, shape (n,)
            log N(y_t; W_c θ_t + μ̄_c, Σ_c), for outputs in the units of training.
        """
        rows, theta = self._inputs(class_keys, theta)
        y = _as_2d("y", y, theta.shape[0])
        if y.shape[1] != self.d_out:
            raise InputError(f"y has {y.shape[1]} outputs, the model {self.d_out}")
        residuals = y - self.predict_mean(class_keys, theta)
        result = np.empty(theta.shape[0])
        for row in sorted_unique(rows):
            frames = rows == row
            cholesky = self._cholesky[row]
            whitened = np.linalg.solve(cholesky, residuals[frames].T)
            log_det = 2.0 * np.log(np.diag(cholesky)).sum()
            result[frames] = -0.5 * (
                self.d_out * np.log(2.0 * np.pi) + log_det + (whitened**2).sum(axis=0)
            )
        return result

    def sample(self, class_keys, theta, rng=None) -> np.ndarray:
        """Draw outputs from each frame's Gaussian, independently frame by frame.

        Parameters
        ----------
        rng : numpy.random.Generator or int or None
            The random source, or a seed for ``numpy.random.default_rng``.

        Returns
        -------
        ndarray, shape (n, d_out)
            Output units. Frame-independent draws jitter; the renderer uses :meth:`predict_mean`.
        """
        rng = np.random.default_rng(rng)
        rows, theta = self._inputs(class_keys, theta)
        noise = rng.standard_normal((theta.shape[0], self.d_out))
        mean = self.predict_mean(class_keys, theta)
        return mean + np.einsum("nij,nj->ni", self._cholesky[rows], noise)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The model as named arrays for ``numpy.savez`` (names in :data:`ARRAY_NAMES`)."""
        return {name: np.array(getattr(self, name)) for name in ARRAY_NAMES}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], path: object | None = None) -> CGMArrays:
        """Rebuild a model from :meth:`to_arrays` output, e.g. ``np.load(f, allow_pickle=False)``.

        Parameters
        ----------
        arrays : mapping of str to ndarray
            Must hold every name of :data:`ARRAY_NAMES` (other keys are ignored).
        path : path-like, optional
            The file the arrays come from, named in error messages.

        Raises
        ------
        InputError
            A missing array, inconsistent shapes, duplicate keys, no pooled model, non-finite
            values, or a covariance that is not symmetric positive definite.
        """
        missing = [name for name in ARRAY_NAMES if name not in arrays]
        if missing:
            raise InputError(f"CGM arrays missing: {', '.join(missing)}", path)
        try:
            return cls(**{name: np.asarray(arrays[name]) for name in ARRAY_NAMES})
        except InputError as error:
            if path is None:
                raise
            raise InputError(str(error), path) from None
        except ValueError as error:  # e.g. an object array refused by allow_pickle=False
            raise InputError(f"unreadable CGM arrays: {error}", path) from None


def fit_cgm_per_class(
    class_keys, theta, y, min_frames: int | None = None, ridge: float = 1e-6
) -> CGMArrays:
    """Fit one contextual Gaussian model per class, plus the pooled fallback.

    Parameters
    ----------
    class_keys : array_like of int, shape (n,)
        Pseudo-phoneme index of each frame (1..14; any integer >= 1 works, 0 is reserved).
    theta : array_like, shape (n, d_theta)
        Contextual features per frame (normalized pitch in semitones, energy in dB).
    y : array_like, shape (n, d_out)
        Outputs per frame (lip/jaw FAPs in FAPU counts).
    min_frames : int, optional
        Classes with fewer frames get no model of their own and use the pooled model (key 0),
        fitted on every frame of every class. Default :func:`default_min_frames` (52 frames for
        23 outputs and 2 features). Covariances are not partially pooled: a class with enough
        frames uses its own W, μ̄ and Σ; a class without uses the pooled W, μ̄ and Σ.
    ridge : float, default 1e-6
        Relative diagonal loading of each Σ, see :func:`fit_cgm`.

    Returns
    -------
    CGMArrays
    """
    y = _as_2d("y", y)
    n_frames = y.shape[0]
    if n_frames == 0:
        raise InputError("cannot fit a contextual Gaussian model to 0 frames")
    theta = _as_2d("theta", theta, n_frames)
    keys = _as_keys(class_keys, n_frames)
    if np.any(keys <= POOLED_KEY):
        raise InputError(f"class keys must be >= 1 (key {POOLED_KEY} is the pooled model)")
    if min_frames is None:
        min_frames = default_min_frames(theta.shape[1], y.shape[1])
    if not (isinstance(min_frames, (int, np.integer)) and min_frames >= 1):
        raise InputError(f"min_frames must be an integer >= 1, not {min_frames!r}")
    classes = [POOLED_KEY]
    fits = [fit_cgm(theta, y, ridge)]
    counts = [n_frames]
    distinct, frames_per_class = np.unique(keys, return_counts=True)
    for key, count in zip(distinct, frames_per_class):
        if count < min_frames:
            continue
        frames = keys == key
        classes.append(int(key))
        fits.append(fit_cgm(theta[frames], y[frames], ridge))
        counts.append(int(count))
    return CGMArrays(
        classes=np.array(classes, dtype=np.int64),
        weights=np.stack([fit[0] for fit in fits]),
        offsets=np.stack([fit[1] for fit in fits]),
        covariances=np.stack([fit[2] for fit in fits]),
        counts=np.array(counts, dtype=np.int64),
    )


def smooth_joins(y, class_keys, fps: float, transition_s: float = 0.06) -> np.ndarray:
    """Smooth a trajectory where the class changes, leaving the rest untouched.

    Switching from one class's model to the next can make the predicted FAPs jump between two
    frames. Around every join (between frames j-1 and j where the class key changes) the
    trajectory is replaced by a zero-phase smoothed copy, faded in and out with a raised-cosine
    weight::

        w(d) = 0.5 (1 + cos(π d / H))  for d < H, else 0;   y' = (1 - w) y + w (h * y)

    where d is a frame's distance to the nearest join (in frames, the join lying half-way between
    frames j-1 and j), H = ``transition_s * fps`` frames, and h is a normalized symmetric Hann
    kernel reaching 2H frames to each side (the frames just outside the fade zone anchor the
    smoothed values), applied with edge padding. Properties: frames at least ``transition_s``
    from every join are unchanged; a constant stays constant and a straight line stays straight
    (the kernel is symmetric and sums to 1); a unit step at 25 fps with the default 0.06 s
    becomes 0, 0.25, 0.75, 1 (largest frame-to-frame step 0.5 instead of 1).

    Parameters
    ----------
    y : array_like, shape (n,) or (n, d)
        Trajectory on the frame grid (any units; FAPU counts for the lip/jaw FAPs).
    class_keys : array_like, shape (n,)
        Class of each frame; a join is where consecutive frames differ.
    fps : float
        Frame rate (frames per second).
    transition_s : float, default 0.06
        Half-width of the fade zone around each join (seconds); 0 disables smoothing.

    Returns
    -------
    ndarray, same shape as ``y``
    """
    values = np.asarray(y, dtype=np.float64)
    if values.ndim not in (1, 2):
        raise InputError(f"trajectory must be 1-D or 2-D, got shape {values.shape}")
    n_frames = values.shape[0]
    keys = np.asarray(class_keys)
    if keys.shape != (n_frames,):
        raise InputError(f"{keys.shape} class keys for a trajectory of {n_frames} frames")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be a positive number, not {fps!r}")
    if not (np.isfinite(transition_s) and transition_s >= 0):
        raise InputError(f"transition_s must be a number >= 0 seconds, not {transition_s!r}")
    half_width = transition_s * fps
    # join j sits between frames j-1 and j, at position j - 0.5
    joins = np.flatnonzero(keys[1:] != keys[:-1]) + 0.5
    if joins.size == 0 or half_width <= 0.5 or n_frames < 2:
        # with H <= 0.5 frames no frame lies strictly inside a fade zone
        return values.copy()
    frame_positions = np.arange(n_frames)
    nearest = np.searchsorted(joins, frame_positions).clip(1, joins.size) - 1
    distance = np.minimum(
        np.abs(frame_positions - joins[nearest]),
        np.abs(frame_positions - joins[np.minimum(nearest + 1, joins.size - 1)]),
    )
    fade = np.where(distance < half_width, 0.5 * (1.0 + np.cos(np.pi * distance / half_width)), 0.0)
    reach = 2.0 * half_width
    taps = np.arange(-int(np.ceil(reach)) + 1, int(np.ceil(reach)))
    kernel = 0.5 * (1.0 + np.cos(np.pi * taps / reach))
    kernel /= kernel.sum()
    columns = values.reshape(n_frames, -1)
    pad = taps.size // 2
    padded = np.pad(columns, ((pad, pad), (0, 0)), mode="edge")
    smoothed = np.zeros_like(columns)
    for offset, weight in enumerate(kernel):
        smoothed += weight * padded[offset:offset + n_frames]
    blended = columns + fade[:, None] * (smoothed - columns)
    # frames outside every fade zone are copied, not recomputed, so they stay bit-identical
    blended[fade == 0] = columns[fade == 0]
    return blended.reshape(values.shape)
