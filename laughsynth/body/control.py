"""The live control engine of the rhythmic movements: changes of INT, VEL or F1 while playing.

A played movement (:class:`laughsynth.body.timing.RhythmicMovement`) is a sequence of
:class:`Piece` objects, stretches of constant controls. A change at output time c
(:func:`with_controls`) adds a piece from c on, in which

* each harmonic keeps its phase continuous: new phase = old phase + 2 pi (f_old - f_new) tau_c,
  tau_c the curve time at c, so a frequency change is seamless;
* amplitudes ramp from those in force at c to the new targets over ``ramp_s`` (0.1 s by
  default, a raised cosine: zero slope at both ends), so an intensity change has no jump either.

During the ramp both the old and the new amplitude are played at the NEW frequency, so both are
limited by the new frequency's band-limit gain (:func:`~laughsynth.body.harmonics.band_limit_gain`):
the ramp starts from min(amplitude played just before, amplitude in force x g_new); what the new
frequency cannot carry (the rest of what was played just before) fades out over the ramp at the
OLD frequency, which the frame rate carries (:class:`Carry`). So no frequency is played above
its gain (no alias) and the sum is continuous at every change, even when changes come faster
than the ramps. :func:`with_end` moves the end of a movement (a live laugh that stops).

Amplitudes are in head-height units, frequencies in Hz, phases in radians, times in seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arrays import sorted_unique
from ..errors import InputError
from ..validation import check_nonnegative, check_number, check_unit_interval
from .harmonics import (
    PASSBAND_FRACTION,
    Harmonics,
    band_limit_gain,
    harmonics_for_controls,
    playable_f1,
)

#: Default duration (seconds) of the amplitude ramp when the intensity changes while playing.
DEFAULT_RAMP_S = 0.1
#: The two movements every piece holds, by attribute name.
PARTS: tuple[str, str] = ("shoulder", "torso")

_NO_REST = np.zeros(2)  # the torso is played as l(tau) itself


def raised_cosine_step(x):
    """0 for x <= 0, 1 for x >= 1, 0.5 - 0.5 cos(pi x) between (zero slope at both ends)."""
    return 0.5 - 0.5 * np.cos(np.pi * np.clip(x, 0.0, 1.0))


@dataclass(frozen=True)
class Piece:
    """One stretch of constant controls, from output time ``from_s`` until the next piece.

    Phases are in curve time and chosen so that every harmonic's phase is continuous at
    ``from_s``; amplitudes ramp from ``*_from`` (those in force at ``from_s``) to the targets over
    ``ramp_s`` seconds with a raised cosine. The first piece of a movement starts at -inf.
    """

    from_s: float
    shoulder: Harmonics
    torso: Harmonics
    shoulder_from: Harmonics
    torso_from: Harmonics
    ramp_s: float


def _ramp_weight(piece: Piece, times: np.ndarray) -> np.ndarray:
    """Weight (len(times),) of the piece's target amplitudes: 0 -> 1 over its ramp."""
    if piece.ramp_s > 0:
        return raised_cosine_step((times - piece.from_s) / piece.ramp_s)
    return np.ones(times.size)


def _unlimited_amplitudes(piece: Piece, part: str, times: np.ndarray) -> np.ndarray:
    """Amplitudes (len(times), 2) of a part's harmonics with no band limit: the ramp itself."""
    target: Harmonics = getattr(piece, part)
    origin: Harmonics = getattr(piece, part + "_from")
    weight = _ramp_weight(piece, times)[:, None]
    return (1.0 - weight) * origin.amplitudes + weight * target.amplitudes


@dataclass(frozen=True)
class Carry:
    """How a piece's change splits the band-limited amplitudes in force at ``from_s`` (per part).

    ``kept`` (2,) goes on at the NEW frequencies and ramps to the target (it is at most the
    in-force amplitude x the new frequency's gain); ``faded`` (2,) is the rest, played at the OLD
    frequencies and faded out over the ramp. ``kept + faded`` is exactly what was played just
    before the change, so the curve does not jump, and no frequency is ever played above its own
    band-limit gain (no alias).
    """

    kept: dict
    faded: dict


def _extend_carries(pieces: tuple, fps, known: list) -> list:
    """The :class:`Carry` of every piece for ``fps``, extending the already ``known`` prefix.

    Piece 0 (no change) keeps nothing and fades nothing. For piece n at time c, the main
    amplitude played just before c is M = (1 - w) kept_{n-1} + w A_{n-1} g_{n-1} (w the previous
    ramp's weight at c); then kept_n = min(M, A_c g_n) with A_c the unlimited amplitude in force
    and faded_n = M - kept_n.
    """
    carries = list(known)
    if not carries:
        zero = {part: np.zeros(2) for part in PARTS}
        carries.append(Carry(zero, zero))
    for n in range(len(carries), len(pieces)):
        previous, piece = pieces[n - 1], pieces[n]
        # plain floats: a live player extends the carries in the frame after each change
        w = _weight_at(previous, piece.from_s)
        kept, faded = {}, {}
        for part in PARTS:
            before: Harmonics = getattr(previous, part)
            played = ((1.0 - w) * carries[n - 1].kept[part]
                      + w * before.amplitudes * _gains_at(before.frequencies_hz, fps))
            in_force = getattr(piece, part + "_from").amplitudes
            gain_new = _gains_at(getattr(piece, part).frequencies_hz, fps)
            kept[part] = np.minimum(played, in_force * gain_new)
            faded[part] = played - kept[part]
        carries.append(Carry(kept, faded))
    return carries


def cached_carries(cache: dict, pieces: tuple, fps) -> list:
    """Per-piece :class:`Carry` for ``fps``, computed once per movement and frame rate.

    ``cache`` maps a frame rate (float or None) to the carries known so far; it is extended in
    place when ``pieces`` has more pieces than it knows.
    """
    key = None if fps is None else float(fps)
    known = cache.get(key, [])
    if len(known) < len(pieces):
        known = _extend_carries(pieces, key, known)
        cache[key] = known
    return known


def shared_carry_cache(old_pieces: tuple, new_pieces: tuple, cache: dict) -> dict:
    """The part of ``cache`` (for ``old_pieces``) still valid for ``new_pieces``.

    A carry depends only on its piece and the pieces before it, so the carries of the leading
    pieces both tuples share (the same objects) carry over to a copy of the movement.
    """
    shared = 0
    for old, new in zip(old_pieces, new_pieces):
        if old is not new:
            break
        shared += 1
    return {key: known[:shared] for key, known in cache.items()}


def _ramped_amplitudes(piece: Piece, carry: Carry, part: str, times: np.ndarray,
                       fps) -> np.ndarray:
    """Band-limited amplitudes (len(times), 2) of a part's harmonics at the piece's frequencies.

    Both ends of the ramp are played at the NEW frequencies, so both are limited by the gain of
    the new frequencies (an old amplitude scaled by the old frequency's gain would alias when the
    new frequency is one the frame rate cannot carry): from ``carry.kept`` to target x gain.
    """
    target: Harmonics = getattr(piece, part)
    weight = _ramp_weight(piece, times)[:, None]
    new = target.amplitudes * band_limit_gain(target.frequencies_hz, fps)
    if not math.isfinite(piece.from_s):
        return np.broadcast_to(new, (times.size, 2))
    return (1.0 - weight) * carry.kept[part] + weight * new


def _fading_amplitudes(piece: Piece, carry: Carry, part: str, times: np.ndarray) -> np.ndarray:
    """Amplitudes (len(times), 2) played at the OLD frequencies over the piece's ramp.

    The share of the amplitude in force at the change that the new frequency's gain cannot carry
    (``carry.faded``), faded out with the ramp at the old frequency, where the frame rate does
    carry it: with :func:`_ramped_amplitudes` the curve is continuous at the change.
    """
    weight = _ramp_weight(piece, times)[:, None]
    return (1.0 - weight) * carry.faded[part]


def play_pieces(pieces: tuple, carries: list, times: np.ndarray, tau: np.ndarray,
                shoulder_rest: np.ndarray, fps) -> tuple[np.ndarray, np.ndarray]:
    """The ungated displacements of a sequence of pieces: shoulder v(tau) - rest, torso l(tau).

    Parameters
    ----------
    pieces : tuple of Piece
        Sorted by ``from_s``, the first from -inf.
    carries : list of Carry
        One per piece, for ``fps`` (:func:`cached_carries`).
    times, tau : ndarray, shape (n,)
        Output times (seconds) and the curve times they play.
    shoulder_rest : ndarray, shape (2,)
        cos(2 pi F_k t_min + PHI_k) of the first piece, subtracted from every shoulder harmonic
        so the shoulders start at 0.
    fps : float or None
        Band limit (:func:`~laughsynth.body.harmonics.band_limit_gain`).

    Returns
    -------
    shoulder, torso : ndarray, shape (n,)
        Head-height units, without the episode's start, torso start or release fade.
    """
    shoulder = np.zeros(times.size)
    torso = np.zeros(times.size)
    starts = np.array([p.from_s for p in pieces])
    which = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, None)
    parts = (("shoulder", shoulder, shoulder_rest), ("torso", torso, _NO_REST))

    def add(out, sel, amps, harmonics: Harmonics, rest):
        for k in range(2):
            phase = 2 * np.pi * harmonics.frequencies_hz[k] * tau[sel] + harmonics.phases_rad[k]
            out[sel] += amps[:, k] * (np.cos(phase) - rest[k])

    for index in sorted_unique(which):
        piece = pieces[index]
        sel = which == index
        for part, out, rest in parts:
            amps = _ramped_amplitudes(piece, carries[index], part, times[sel], fps)
            add(out, sel, amps, getattr(piece, part), rest)
    # What a change's new frequency cannot carry fades out at the old frequency over the
    # ramp, even when a later change has started meanwhile (it runs on its own schedule).
    for piece, carry in zip(pieces, carries, strict=True):
        if not (piece.ramp_s > 0 and math.isfinite(piece.from_s)):
            continue
        if not any(np.any(carry.faded[part]) for part in PARTS):
            continue
        sel = (times >= piece.from_s) & (times < piece.from_s + piece.ramp_s)
        if not sel.any():
            continue
        for part, out, rest in parts:
            amps = _fading_amplitudes(piece, carry, part, times[sel])
            add(out, sel, amps, getattr(piece, part + "_from"), rest)
    return shoulder, torso


def _change_piece(current: Piece, shoulder: Harmonics, torso: Harmonics, at: float, tau: float,
                  ramp: float) -> Piece:
    """The piece that takes ``shoulder`` and ``torso`` from output time ``at`` (curve time tau)."""
    now = np.array([at])

    def continued(old: Harmonics, new: Harmonics) -> Harmonics:
        phases = old.phases_rad + 2 * np.pi * (old.frequencies_hz - new.frequencies_hz) * tau
        return Harmonics(new.amplitudes, new.frequencies_hz, np.mod(phases, 2 * np.pi))

    def in_force(part: str) -> Harmonics:
        target: Harmonics = getattr(current, part)
        amps = _unlimited_amplitudes(current, part, now)[0]
        return Harmonics(amps, target.frequencies_hz, target.phases_rad)

    return Piece(
        at,
        continued(current.shoulder, shoulder),
        continued(current.torso, torso),
        in_force("shoulder"),
        in_force("torso"),
        ramp,
    )


def with_controls(movement, intensity: float | None = None, velocity: float | None = None, *,
                  at_time_s: float, shoulder_f1_hz: float | None = None,
                  ramp_s: float = DEFAULT_RAMP_S):
    """A copy of ``movement`` whose controls change at ``at_time_s`` without a jump in either curve.

    See :meth:`laughsynth.body.timing.RhythmicMovement.with_controls`, which calls this.
    ``movement`` is a :class:`~laughsynth.body.timing.RhythmicMovement`; a change at or before its
    start rebuilds it (:meth:`~laughsynth.body.timing.RhythmicMovement.rebuilt`), a later one
    adds a :class:`Piece`.
    """
    at = check_number(at_time_s, "at_time_s")
    ramp = check_nonnegative(ramp_s, "ramp_s")
    new_int = (movement.intensity if intensity is None
               else check_unit_interval(intensity, "intensity"))
    clamped_from = None
    if shoulder_f1_hz is not None:
        new_f1, clamped_from = playable_f1(shoulder_f1_hz, movement.fps)
    elif velocity is not None:
        new_f1 = None
    else:
        new_f1, clamped_from = movement.shoulder_f1_hz, movement.shoulder_f1_clamped_from_hz
    new_vel = velocity if velocity is not None else (None if shoulder_f1_hz is not None
                                                      else movement.velocity)
    if at <= movement.start_s:
        requested = new_f1 if clamped_from is None else clamped_from
        return movement.rebuilt(new_int, new_vel, requested)
    shoulder, torso, new_vel = harmonics_for_controls(movement.stats, new_int, new_vel, new_f1,
                                                      0.0, 0.0)
    pieces = tuple(p for p in movement.pieces if p.from_s < at) or movement.pieces[:1]
    tau = at - movement.start_s + movement.t_min_s
    pieces = pieces + (_change_piece(pieces[-1], shoulder, torso, at, tau, ramp),)
    torso_start = movement.torso_start_s
    if at < torso_start:
        torso_start = movement.torso_start_after(at, pieces)
    return movement.copy_with(
        pieces=pieces, intensity=new_int, velocity=new_vel, shoulder_f1_hz=new_f1,
        torso_start_s=torso_start, shoulder_f1_clamped_from_hz=clamped_from,
    )


def with_end(movement, end_s: float, release_s: float | None = None):
    """A copy of ``movement`` that ends at ``end_s`` (seconds), fading out over ``release_s``.

    See :meth:`laughsynth.body.timing.RhythmicMovement.with_end`. An open-ended movement whose
    torso had no start yet (no zero crossing before an infinite end) gets one now.
    """
    end = check_number(end_s, "end_s")
    release = (movement.release_s if release_s is None
               else check_nonnegative(release_s, "release_s"))
    if not end > movement.start_s:
        raise InputError(f"end_s must be after the movement's start {movement.start_s:g} s, "
                         f"not {end:g}")
    moved = movement.copy_with(end_s=end, release_s=release)
    if math.isinf(movement.torso_start_s):
        moved = moved.copy_with(torso_start_s=moved.torso_start_after(movement.start_s))
    return moved


def _gain_at(frequency_hz: float, fps) -> float:
    """:func:`~laughsynth.body.harmonics.band_limit_gain` of one frequency, in plain floats."""
    if fps is None:
        return 1.0
    freq = abs(frequency_hz)
    nyquist = 0.5 * fps
    if freq >= nyquist:
        return 0.0
    edge = PASSBAND_FRACTION * nyquist
    x = min(max((freq - edge) / (nyquist - edge), 0.0), 1.0)
    return 0.5 * (1.0 + math.cos(math.pi * x))


def _gains_at(frequencies_hz, fps) -> np.ndarray:
    """:func:`_gain_at` of each of a few frequencies."""
    return np.array([_gain_at(float(f), fps) for f in frequencies_hz])


def _weight_at(piece: Piece, t: float) -> float:
    if piece.ramp_s > 0:
        x = min(max((t - piece.from_s) / piece.ramp_s, 0.0), 1.0)
        return 0.5 - 0.5 * math.cos(math.pi * x)
    return 1.0


def play_at(pieces: tuple, carries: list, t: float, tau: float, shoulder_rest, fps
            ) -> tuple[float, float]:
    """:func:`play_pieces` at one time, in plain floats: what a live player needs per frame.

    The same terms in the same order (the piece in force, then the fading shares of the pieces
    whose ramp is running), computed with ``math`` instead of numpy, whose per-call overhead
    dominates for a single time. Equal to :func:`play_pieces` up to rounding.
    """
    index = 0
    for n in range(len(pieces) - 1, -1, -1):
        if pieces[n].from_s <= t:
            index = n
            break
    totals = [0.0, 0.0]
    rests = (shoulder_rest, (0.0, 0.0))
    piece, carry = pieces[index], carries[index]
    w = _weight_at(piece, t)
    for p, part in enumerate(PARTS):
        harmonics: Harmonics = getattr(piece, part)
        for k in range(2):
            freq = float(harmonics.frequencies_hz[k])
            new = float(harmonics.amplitudes[k]) * _gain_at(freq, fps)
            amp = new if not math.isfinite(piece.from_s) else (
                (1.0 - w) * float(carry.kept[part][k]) + w * new)
            phase = 2 * math.pi * freq * tau + float(harmonics.phases_rad[k])
            totals[p] += amp * (math.cos(phase) - float(rests[p][k]))
    for piece, carry in zip(pieces, carries):
        if not (piece.ramp_s > 0 and math.isfinite(piece.from_s)):
            continue
        if not (piece.from_s <= t < piece.from_s + piece.ramp_s):
            continue
        w = _weight_at(piece, t)
        for p, part in enumerate(PARTS):
            faded = carry.faded[part]
            if not (faded[0] or faded[1]):
                continue
            harmonics = getattr(piece, part + "_from")
            for k in range(2):
                phase = (2 * math.pi * float(harmonics.frequencies_hz[k]) * tau
                         + float(harmonics.phases_rad[k]))
                totals[p] += (1.0 - w) * float(faded[k]) * (math.cos(phase)
                                                             - float(rests[p][k]))
    return totals[0], totals[1]


#: Seconds over which a change of the phase distance C is carried out (see with_phase_distance).
PHASE_SHIFT_S = 0.25


def with_phase_distance(movement, phase_distance_rad: float, *, at_time_s: float,
                        shift_s: float = PHASE_SHIFT_S):
    """A copy of ``movement`` whose shoulder harmonics are ``phase_distance_rad`` apart from
    ``at_time_s`` + ``shift_s`` on (C of Eq. 4, the Smoothness Index's control, SPEC §8).

    C is the distance PHI2 - PHI1 of the two shoulder harmonics (in the piece in force, whose
    phases are in curve time). Changing it at once would make the second harmonic jump; instead
    its frequency is raised (or lowered) by delta / (2 pi shift_s) for ``shift_s`` seconds, delta
    the wrapped difference to the new C, then put back: phase and curve stay continuous.
    """
    at = check_number(at_time_s, "at_time_s")
    shift = check_number(shift_s, "shift_s", low=0.0, low_inclusive=False)
    target = check_number(phase_distance_rad, "phase_distance", low=0.0, high=math.pi)
    if at <= movement.start_s:
        at = movement.start_s + 1e-9  # nothing has played: shift from the very start
    pieces = tuple(p for p in movement.pieces if p.from_s <= at) or movement.pieces[:1]
    current = pieces[-1]
    tau = at - movement.start_s + movement.t_min_s
    # a shift still under way (called again before it ended): its piece runs faster than the
    # frequencies it returns to, those of the piece after it, which this change replaces
    later = [p for p in movement.pieces if p.from_s > at]
    base = (later[0] if later else current).shoulder.frequencies_hz
    frequencies = current.shoulder.frequencies_hz
    # the phases at the base frequencies that give the harmonics' phases now
    phases = current.shoulder.phases_rad + 2 * np.pi * (frequencies - base) * tau
    delta = float(np.angle(np.exp(1j * (target - (phases[1] - phases[0])))))
    if abs(delta) < 1e-12:
        if not later:
            return movement
        settled = Harmonics(current.shoulder.amplitudes, base, current.shoulder.phases_rad)
        return movement.copy_with(pieces=pieces + (
            _change_piece(current, settled, current.torso, at, tau, DEFAULT_RAMP_S),))
    faster = Harmonics(current.shoulder.amplitudes,
                       np.array([base[0], base[1] + delta / (2 * np.pi * shift)]),
                       current.shoulder.phases_rad)
    during = _change_piece(current, faster, current.torso, at, tau, DEFAULT_RAMP_S)
    after = _change_piece(during, Harmonics(faster.amplitudes, base, faster.phases_rad),
                          current.torso, at + shift, tau + shift, DEFAULT_RAMP_S)
    return movement.copy_with(pieces=pieces + (during, after))
