"""The torso follows the head: three proportional-derivative controllers (paper §4.1, SPEC §4).

Model (one independent controller per axis: pitch, yaw, roll). The torso angle ``x`` (1e-5 rad)
is pulled towards a fraction ``g`` (the follow ratio) of the head angle ``h``::

    x'' = kp (g h - x) - kd x'        kp = omega^2,  kd = 2 zeta omega

a second-order system with natural frequency ``omega`` (rad/s) and damping ratio ``zeta``. At rest
the torso takes ``g h``; it lags the head by about ``2 zeta / omega`` seconds for slow motion and
smooths out the fast head jerks of a laugh (gain ``(omega / (2 pi f))^2`` at ``f`` Hz above the
natural frequency).

Default gains (hand-set, like the paper's): natural frequency 1.2 Hz (omega = 7.54 rad/s), zeta = 1
(critically damped: the step response never overshoots), follow ratios pitch 0.3, yaw 0.2,
roll 0.25. Lag for slow motion ~0.27 s; 10-90 % rise time of a step ~0.45 s.

Discretization (why it is stable at every frame rate): the continuous system is integrated
exactly over each frame interval ``T = 1 / fps``, with the input taken as varying linearly between
frames (first-order hold). With state ``z = (x, x')``, ``z' = A z + b u``, ``u = g h``::

    z[k+1] = Phi z[k] + gamma_prev u[k] + gamma_cur u[k+1]
    Phi = exp(A T),  Psi0 = A^-1 (Phi - I),  Psi1 = A^-1 Phi - A^-1 Psi0 / T
    gamma_prev = Psi1 b,  gamma_cur = (Psi0 - Psi1) b

``exp(A T)`` has a closed form for 2x2 matrices (Cayley-Hamilton), valid for under-, over- and
critically damped gains alike. The eigenvalues of ``Phi`` are ``exp(lambda T)`` with
``Re(lambda) < 0`` whenever ``kp > 0`` and ``kd > 0``, so ``|eig(Phi)| < 1`` for every ``T > 0``:
the recurrence is stable at 10, 25, 30, 60 fps or any other rate, and the frames sample the same
continuous-time response whatever the rate. As the paper says, the output at frame k depends on
the current input ``u[k]`` and the previous outputs (and input). The torso starts at rest (0).

Mapping onto BAPs (SPEC §9: the character faces +Z, its left is +X; forward/down = positive
tilt, turn left = positive torsion, lean/tilt left = negative roll):

* pitch: FAP 48 positive = head down (AU54 head down = +36000); a head going down makes the torso
  lean forward, which is positive tilt. Same sign: torso pitch -> vertebra tilt (base + 2).
* yaw: AU51 turn left = FAP 49 +60000, and turn left = positive torsion. Same sign: torso yaw ->
  vertebra torsion (base + 1).
* roll: AU55 tilt left = FAP 50 -60000, and tilt left = negative roll. Same sign: torso roll ->
  vertebra roll (base + 0).

The head itself goes onto the skullbase BAPs with the same values (FAP 48 -> BAP 50 tilt,
FAP 49 -> BAP 49 torsion, FAP 50 -> BAP 48 roll), by the same three sign arguments.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..parameters import HEAD_FAP_TO_BAP, HEAD_FAPS
from ..timeline import Track
from ..validation import check_number, check_positive
from .spine import DEFAULT_SPINE_WEIGHTS, spine_track

DEFAULT_NATURAL_FREQUENCY_HZ = 1.2
DEFAULT_DAMPING_RATIO = 1.0
#: Share of the head angle the torso takes at rest: pitch, yaw, roll.
DEFAULT_FOLLOW_RATIOS: tuple[float, float, float] = (0.3, 0.2, 0.25)


@dataclass(frozen=True)
class PDGains:
    """Gains of one axis.

    Attributes
    ----------
    kp : float
        Proportional gain, 1/s^2 (= omega^2). Must be > 0.
    kd : float
        Derivative gain, 1/s (= 2 zeta omega). Must be > 0.
    follow_ratio : float
        Torso angle / head angle at rest (dimensionless).
    """

    kp: float
    kd: float
    follow_ratio: float

    def __post_init__(self):
        object.__setattr__(self, "kp", check_positive(self.kp, "PD gain kp"))
        object.__setattr__(self, "kd", check_positive(self.kd, "PD gain kd"))
        object.__setattr__(self, "follow_ratio",
                           check_number(self.follow_ratio, "PD follow_ratio"))

    @classmethod
    def from_response(
        cls,
        natural_frequency_hz: float = DEFAULT_NATURAL_FREQUENCY_HZ,
        damping_ratio: float = DEFAULT_DAMPING_RATIO,
        follow_ratio: float = 0.3,
    ) -> PDGains:
        """Gains from a natural frequency (Hz) and a damping ratio (1 = critically damped)."""
        omega = 2.0 * np.pi * check_positive(natural_frequency_hz, "natural_frequency_hz")
        damping = check_positive(damping_ratio, "damping_ratio")
        return cls(kp=omega**2, kd=2.0 * damping * omega, follow_ratio=follow_ratio)

    @property
    def natural_frequency_hz(self) -> float:
        return float(np.sqrt(self.kp) / (2.0 * np.pi))

    @property
    def damping_ratio(self) -> float:
        return float(self.kd / (2.0 * np.sqrt(self.kp)))


#: Pitch, yaw, roll gains.
DEFAULT_GAINS: tuple[PDGains, PDGains, PDGains] = tuple(
    PDGains.from_response(DEFAULT_NATURAL_FREQUENCY_HZ, DEFAULT_DAMPING_RATIO, ratio)
    for ratio in DEFAULT_FOLLOW_RATIOS
)


def _expm_2x2(matrix: np.ndarray, duration: float) -> np.ndarray:
    """exp(matrix * duration) for a real 2x2 matrix (closed form via Cayley-Hamilton)."""
    half_trace = 0.5 * np.trace(matrix)
    centred = matrix - half_trace * np.eye(2)  # centred @ centred = q2 * I
    q2 = half_trace**2 - np.linalg.det(matrix)
    q = np.sqrt(abs(q2))
    x = q * duration
    if x < 1e-6:  # critically damped (or nearly): series of cosh and sinh(q T) / q
        even, odd = 1.0 + q2 * duration**2 / 2.0, duration * (1.0 + q2 * duration**2 / 6.0)
    elif q2 > 0:
        even, odd = np.cosh(x), np.sinh(x) / q
    else:
        even, odd = np.cos(x), np.sin(x) / q
    return np.exp(half_trace * duration) * (even * np.eye(2) + odd * centred)


@functools.lru_cache(maxsize=64)  # a render asks for the same few (gains, fps) pairs
def _discretize(gains: PDGains, fps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Phi, gamma_prev, gamma_cur) of the first-order-hold exact discretization."""
    period = 1.0 / fps
    a = np.array([[0.0, 1.0], [-gains.kp, -gains.kd]])
    b = np.array([0.0, gains.kp])
    a_inv = np.array([[-gains.kd, -1.0], [gains.kp, 0.0]]) / gains.kp
    phi = _expm_2x2(a, period)
    psi0 = a_inv @ (phi - np.eye(2))
    psi1 = a_inv @ phi - a_inv @ psi0 / period
    return phi, psi1 @ b, (psi0 - psi1) @ b


def _as_gains(gains) -> tuple[PDGains, PDGains, PDGains]:
    if isinstance(gains, PDGains):
        return (gains, gains, gains)
    gains = tuple(gains)
    if len(gains) != 3 or not all(isinstance(g, PDGains) for g in gains):
        raise InputError("gains must be one PDGains or three (pitch, yaw, roll)")
    return gains


def torso_from_head(head_angles, fps: float, gains=DEFAULT_GAINS) -> np.ndarray:
    """Torso rotation that follows the head.

    Parameters
    ----------
    head_angles : array, shape (n, 3)
        Head pitch, yaw, roll per frame = FAPs 48, 49, 50, in 1e-5 rad.
    fps : float
        Frame rate (Hz), > 0.
    gains : PDGains or sequence of three PDGains
        Pitch, yaw, roll gains (default :data:`DEFAULT_GAINS`).

    Returns
    -------
    ndarray, shape (n, 3)
        Torso pitch, yaw, roll in 1e-5 rad (same sign conventions as FAPs 48-50), 0 at frame 0.
    """
    head = _angles(head_angles, "head angles", "FAP 48, 49, 50")
    fps = check_positive(fps, "fps")
    axes = _as_gains(gains)
    torso = np.zeros(head.shape)
    for axis, axis_gains in enumerate(axes):
        torso[:, axis] = follow(axis_gains.follow_ratio * head[:, axis], fps, axis_gains)
    return torso


def follow(target, fps: float, gains: PDGains) -> np.ndarray:
    """The controlled angle x (x'' = kp (u - x) - kd x') for a target u per frame, from rest.

    The exact first-order-hold discretization of the module docstring (stable at every frame
    rate); ``gains.follow_ratio`` is not applied here (``u`` is the target itself). Any unit;
    frame 0 is 0.
    """
    u = np.asarray(target, dtype=float).reshape(-1)
    n = u.size
    if n == 0:
        return np.zeros(0)
    phi, gamma_prev, gamma_cur = _discretize(gains, check_positive(fps, "fps"))
    return np.fromiter(_recursion(u.tolist(), phi, gamma_prev, gamma_cur), float, count=n)


def _recursion(values: list, phi, gamma_prev, gamma_cur):
    """Yield the angle of every frame of ``follow`` (frame 0 first) for the target ``values``
    (a non-empty list).

    The recursion runs on plain Python floats (a 2x2 numpy product per frame costs ~20x more),
    the previous frame's target carried over from one frame to the next and the angles straight
    into ``np.fromiter``: no list of the results is built. The sums keep their order, term by
    term: the same bits as the recurrence written out.
    """
    (a, b), (c, d) = phi.tolist()
    p0, p1 = gamma_prev.tolist()
    c0, c1 = gamma_cur.tolist()
    angle = rate = 0.0  # at rest: angle 0, angular velocity 0
    yield angle
    prev = values[0]
    for cur in itertools.islice(values, 1, None):
        angle, rate = (a * angle + b * rate + p0 * prev + c0 * cur,
                       c * angle + d * rate + p1 * prev + c1 * cur)
        prev = cur
        yield angle


def _angles(values, name: str, columns: str) -> np.ndarray:
    """``values`` as an (n, 3) float array of finite angles (``columns`` named in errors)."""
    angles = np.asarray(values, dtype=float)
    if angles.ndim != 2 or angles.shape[1] != 3:
        raise InputError(f"{name} must have shape (n, 3) ({columns}), not {angles.shape}")
    if not np.all(np.isfinite(angles)):
        raise InputError(f"{name} hold non-finite values")
    return angles


def torso_track(torso_angles, weights: Mapping[str, float] = DEFAULT_SPINE_WEIGHTS) -> Track:
    """Spread a torso rotation over the vertebra BAPs (:func:`laughsynth.body.spine.spine_track`).

    Parameters
    ----------
    torso_angles : array, shape (n, 3)
        Torso pitch, yaw, roll in 1e-5 rad (from :func:`torso_from_head`).
    weights : mapping of vertebra name -> float
        The spine table, the one the torso lean uses too (a model bundle's
        ``BodyDimensions.lean_weights``; default
        :data:`~laughsynth.body.spine.DEFAULT_SPINE_WEIGHTS`, summing to 1 so the whole upper body
        turns by the torso angle).

    Returns
    -------
    Track
        kind ``"bap"``; per vertebra: base + 0 roll = w * roll, base + 1 torsion = w * yaw,
        base + 2 tilt = w * pitch (1e-5 rad).
    """
    torso = _angles(torso_angles, "torso angles", "pitch, yaw, roll")
    return spine_track(torso[:, 0], torso[:, 1], torso[:, 2], weights)


def head_bap_track(head_angles, subtract_torso: Sequence | np.ndarray | None = None) -> Track:
    """Head rotation as skullbase BAPs (Greta's players ignore FAPs 48-50).

    Parameters
    ----------
    head_angles : array, shape (n, 3)
        FAPs 48 (pitch), 49 (yaw), 50 (roll), 1e-5 rad.
    subtract_torso : array, shape (n, 3), optional
        Torso pitch, yaw, roll (1e-5 rad) already turned below the skull. The skullbase joint is
        relative to the spine, so passing the torso's total rotation keeps the head's orientation
        in the world equal to ``head_angles`` (small-angle approximation); by default the head
        angles are written as they are.

    Returns
    -------
    Track
        kind ``"bap"``, ids (48, 49, 50): BAP 48 roll = FAP 50, BAP 49 torsion = FAP 49,
        BAP 50 tilt = FAP 48, same values and signs (see the module docstring).
    """
    head = _angles(head_angles, "head angles", "FAP 48, 49, 50")
    if subtract_torso is not None:
        torso = _angles(subtract_torso, "torso angles", "pitch, yaw, roll")
        if torso.shape != head.shape:
            raise InputError(f"torso angles must have the head's shape {head.shape}, not "
                             f"{torso.shape}")
        head = head - torso
    column_of_fap = {fap: c for c, fap in enumerate(HEAD_FAPS)}
    pairs = sorted((bap, column_of_fap[fap]) for fap, bap in HEAD_FAP_TO_BAP.items())
    return Track("bap", tuple(bap for bap, _ in pairs), head[:, [c for _, c in pairs]])
