"""The default body: one pulse per burst, a trunk that breathes, a sideways rock of its own.

What the literature says the body does in laughter (paper §1, after Ruch & Ekman 2001): laugh
pulses are forced exhalations that make the shoulders AND the trunk vibrate; head and trunk move
backward to ease the forced exhalations; the torso moves upward on the inhalations; a sideways
rocking has another origin. Here:

* **Pulses** (:mod:`laughsynth.body.pulses`): each burst of the transcript gives one pulse,
  phase-locked to the audio's intensity peak, sized by the burst's loudness within the laugh
  and by INT (Eq. 4: a pulse rises by 2 (A1 + A2), the trough-to-crest swing of Eq. 3's two
  harmonics). The pulse is a vertical displacement of the shoulders in head
  heights, shared between the clavicles and the trunk as in the CMU laughing trials
  (``scripts/cmu_body_check.py``): relative to the pelvis, the spine carries 27 % and 51 % of the
  shoulders' fast (3-15 Hz) rise and the clavicles none, the rest being the standing actors'
  pelvis bounce, which a seated agent's hips cannot make. So the clavicles carry
  :data:`CLAVICLE_SHARE` (60 %) of the rise, and the trunk tilts forward on each pulse by
  :data:`TRUNK_TILT_PER_HH` per head height of rise (the trials' 0.07-0.24 degrees of thorax
  pitch per millimetre of shoulder rise, mean 0.16, at the 0.23 m head height).
* **Respiration** (slow): during each run of forced exhalation (a bout, from its first to its
  last pulse) the trunk leans back by up to :data:`TRUNK_BACK_RAD` and the head throws back by
  up to :data:`HEAD_BACK_RAD` (times the run's loudness and the display gain of INT); on each
  inhalation the shoulders rise by :data:`INHALE_RISE_HH` and the trunk straightens up by
  :data:`INHALE_TRUNK_RAD`; in pauses both return towards neutral, the head with a slight
  overshoot forward (damping ratio 0.7). Each target is followed by a second-order response
  (:func:`laughsynth.body.pd.follow`), so nothing jumps.
* **Rocking**: a sideways roll of the trunk, the paper's torso harmonic (Eq. 3-4 on L: its A1
  and F1 at the laugh's INT and VEL) with a phase from the seed, faded in and out with the
  laughter episodes: it keeps its own tempo, unrelated to the pulses.
* **Head bob**: the head nods forward with each pulse by :data:`HEAD_BOB_PER_HH` per head height
  of rise (half the CMU trials' fast head-on-trunk pitch, which is theatrical).

The slow movements scale with :func:`laughsynth.bursts.display_gain` of INT, the gain that
scales the face (:mod:`laughsynth.face.display`), and the pulses with Eq. 4's amplitudes at INT,
so a guffaw moves more than a giggle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..arrays import sorted_unique
from ..bursts import DEFAULT_MAX_PAUSE_S, burst_rate_hz, display_gain, laughter_activity
from ..timeline import Track, frame_times, is_ordered, time_spans
from ..transcript import Transcript
from ..validation import check_nonnegative, check_number, check_unit_interval
from .control import DEFAULT_RAMP_S, raised_cosine_step
from .harmonics import control, velocity_for_frequency
from .pd import PDGains, follow
from .pulses import (
    PULSE_LAG_S,
    Pulse,
    PulseBout,
    bouts_displacement,
    find_pulses,
    loudness_weights,
    pulse_bout,
)
from .skeleton import BodyDimensions, lean_angle_rad, shoulder_track
from .spine import spine_track
from .statistics import RBMStatistics

BAP_PER_RAD = 1e5
#: Share of the pulses' shoulder rise made by the clavicles (the rest shows as trunk tilt).
CLAVICLE_SHARE = 0.6
#: Trunk tilt per head height of pulse rise, rad (0.16 degrees per mm x 230 mm).
TRUNK_TILT_PER_HH = math.radians(0.16 * 230.0)
#: Head nod per head height of pulse rise, rad (0.2 degrees per mm x 230 mm).
HEAD_BOB_PER_HH = math.radians(0.2 * 230.0)
#: Trunk lean back during a loud run of forced exhalation, rad (at display gain 1).
TRUNK_BACK_RAD = math.radians(3.0)
#: Head thrown back during a loud run, rad (at display gain 1).
HEAD_BACK_RAD = math.radians(8.0)
#: Shoulder rise on an inhalation, head heights (about 3 mm).
INHALE_RISE_HH = 0.013
#: Trunk straightening (tilt back) on an inhalation, rad.
INHALE_TRUNK_RAD = math.radians(1.0)
#: Second-order responses: natural frequency (Hz) and damping ratio of each slow target.
RUN_TRUNK_RESPONSE = (0.7, 1.0)
RUN_HEAD_RESPONSE = (0.9, 0.7)
INHALE_RESPONSE = (1.5, 1.0)
ACTIVITY_RESPONSE = (0.8, 1.0)
def _gains(response) -> PDGains:
    return PDGains.from_response(response[0], response[1], 1.0)


@dataclass(frozen=True, eq=False)
class BurstBody:
    """The body of one laugh on its frame grid; :meth:`evaluate` at any frame times.

    Attributes
    ----------
    bouts : tuple of PulseBout
        The pulse trains, in time order.
    pulses : tuple of Pulse
        The bursts they were made from.
    fps : float
    slow : dict of str -> ndarray
        Per frame of the render grid: ``"shoulder_hh"`` (inhalation rise), ``"trunk_rad"``
        (lean back on runs, straightening on inhalations), ``"roll_rad"`` (rocking),
        ``"head_rad"`` (throw-back; FAP 48's sign: positive down).
    intensity, gain : float
        INT and its display gain.
    shoulder_f1_hz : float or None
        The pulses' mean rate within bouts (the laugh's mean burst rate, refined on the audio).
    start_s, end_s : float
        First and last moment the body moves.
    """

    bouts: tuple[PulseBout, ...]
    pulses: tuple[Pulse, ...]
    fps: float
    slow: dict = field(repr=False)
    stats: RBMStatistics = field(repr=False, default=None)
    intensity: float = 0.5
    gain: float = 1.0
    shoulder_f1_hz: float | None = None
    start_s: float = 0.0
    end_s: float = 0.0
    release_s: float = 0.5
    changes: tuple = ()
    rest_s: float = math.inf
    grid: dict = field(default_factory=dict, repr=False, compare=False)  # shared by copies

    @property
    def stop_s(self) -> float:
        """From this time on the body is at rest: the end of its frame grid (the slow movements
        settle after the last pulse), or the end of a live stop's release."""
        return self.rest_s

    # -- live changes: a gain on the pulses and one on the slow movements ---------------------
    def _gains(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(pulse gain, slow gain) at ``times``: 1, then each change's ramp from the gains in
        force to its own (raised cosine over its ramp)."""
        pulse, slow = np.ones(times.shape), np.ones(times.shape)
        if not self.changes:
            return pulse, slow
        starts = np.array([change[0] for change in self.changes])
        which = np.searchsorted(starts, times, side="right") - 1
        for index in sorted_unique(which[which >= 0]):
            at, from_p, to_p, from_s, to_s, ramp = self.changes[index]
            sel = which == index
            w = raised_cosine_step((times[sel] - at) / ramp) if ramp > 0 else 1.0
            pulse[sel] = from_p + (to_p - from_p) * w
            slow[sel] = from_s + (to_s - from_s) * w
        return pulse, slow

    def parts_at(self, t: float) -> tuple[float, float, float]:
        """(shoulder rise in head heights, trunk tilt and roll in 1e-5 rad) at one time, in
        plain floats: a live player's frame. On the frame grid the pulses come from a table
        computed once; elsewhere from :meth:`evaluate`."""
        k = t * self.fps
        frame = int(round(k))
        slow = self.slow["shoulder_hh"]
        if abs(k - frame) > 1e-9 or not 0 <= frame < slow.size:
            parts = self.evaluate(np.array([t]))
            return (float(parts["shoulder_hh"][0]), float(parts["trunk_rad"][0]) * BAP_PER_RAD,
                    float(parts["roll_rad"][0]) * BAP_PER_RAD)
        if "rise" not in self.grid:
            self.grid["rise"] = self.displacement(np.arange(slow.size) / self.fps).tolist()
            self.grid.update({name: values.tolist() for name, values in self.slow.items()})
        pulse_gain, slow_gain = (float(g[0]) for g in self._gains(np.array([t]))) \
            if self.changes else (1.0, 1.0)
        rise = self.grid["rise"][frame] * pulse_gain
        return (CLAVICLE_SHARE * rise + slow_gain * self.grid["shoulder_hh"][frame],
                (TRUNK_TILT_PER_HH * rise + slow_gain * self.grid["trunk_rad"][frame])
                * BAP_PER_RAD,
                slow_gain * self.grid["roll_rad"][frame] * BAP_PER_RAD)

    def pruned(self, before_s: float) -> BurstBody:
        """This body as it plays from ``before_s`` on: the control changes before the one in
        force at ``before_s`` dropped (a live player's frames stay equally cheap)."""
        starts = [change[0] for change in self.changes]
        current = sum(1 for at in starts if at <= before_s) - 1
        if current <= 0:
            return self
        return replace(self, changes=self.changes[current:])

    def with_controls(self, intensity: float | None = None, velocity: float | None = None, *,
                      at_time_s: float, shoulder_f1_hz: float | None = None,
                      ramp_s: float = DEFAULT_RAMP_S) -> BurstBody:
        """A copy whose size follows a new INT from ``at_time_s`` on (ramped over ``ramp_s``).

        The pulses stay on the recording's bursts: a velocity or burst rate cannot move them
        (a warning says so; ``body="paper"`` plays a free rhythm whose rate can change).
        """
        import warnings

        at = check_number(at_time_s, "at_time_s")
        ramp = check_nonnegative(ramp_s, "ramp_s")
        if velocity is not None or shoulder_f1_hz is not None:
            warnings.warn("the body's pulses follow the recording's bursts: velocity and burst "
                          "rate do not change them (render with body='paper' for a free "
                          "rhythm)", UserWarning, stacklevel=3)
        if intensity is None:
            return self
        intensity = check_unit_interval(intensity, "intensity")
        now = np.array([at])
        from_p, from_s = (float(g[0]) for g in self._gains(now))
        to_p = _pulse_scale(self.stats, intensity) / _pulse_scale(self.stats, self.intensity)
        to_s = display_gain(intensity) / self.gain
        kept = tuple(c for c in self.changes if c[0] < at)
        return replace(self, changes=kept + ((at, from_p, to_p, from_s, to_s, ramp),))

    def with_end(self, end_s: float, release_s: float | None = None) -> BurstBody:
        """A copy that fades to rest from ``end_s`` over ``release_s`` (a live stop)."""
        end = check_number(end_s, "end_s")
        release = self.release_s if release_s is None else check_nonnegative(release_s,
                                                                             "release_s")
        now = np.array([end])
        from_p, from_s = (float(g[0]) for g in self._gains(now))
        kept = tuple(c for c in self.changes if c[0] < end)
        return replace(self, end_s=end, release_s=release, rest_s=min(self.rest_s, end + release),
                       changes=kept + ((end, from_p, 0.0, from_s, 0.0, release),))

    def _slow(self, name: str, times: np.ndarray) -> np.ndarray:
        grid = self.slow[name]
        return np.interp(times * self.fps, np.arange(grid.size), grid, right=0.0)

    def displacement(self, times_s) -> np.ndarray:
        """The pulses' shoulder rise, head heights (the sum of the bouts)."""
        t = np.asarray(times_s, dtype=float)
        out = np.zeros(t.shape)
        flat, out_flat = t.reshape(-1), out.reshape(-1)
        ordered = is_ordered(flat)
        # each bout on its own frames only: the cost grows with the duration, not with the
        # number of bouts times the number of frames
        spans = time_spans(flat, [bout.start_s for bout in self.bouts],
                           [bout.end_s for bout in self.bouts], closed=True, ordered=ordered)
        rises = bouts_displacement(self.bouts, [flat[span] for span in spans], self.fps)
        for span, rise in zip(spans, rises):  # in bout order, as overlapping bouts add up
            out_flat[span] += rise
        return out

    def evaluate(self, times_s) -> dict:
        """Joint angles at ``times_s``: ``shoulder_hh`` (clavicle rise, head heights), ``trunk_rad``
        (spine tilt, > 0 forward), ``roll_rad`` (spine roll) and ``head_rad`` (head pitch to add
        to FAP 48, > 0 down)."""
        t = np.asarray(times_s, dtype=float)
        pulse_gain, slow_gain = self._gains(t)
        rise = self.displacement(t) * pulse_gain
        return {
            "shoulder_hh": CLAVICLE_SHARE * rise + slow_gain * self._slow("shoulder_hh", t),
            "trunk_rad": TRUNK_TILT_PER_HH * rise + slow_gain * self._slow("trunk_rad", t),
            "roll_rad": slow_gain * self._slow("roll_rad", t),
            "head_rad": HEAD_BOB_PER_HH * rise + slow_gain * self._slow("head_rad", t),
        }

    def tracks(self, times_s, dims: BodyDimensions, parts: dict | None = None
               ) -> tuple[Track, Track]:
        """(shoulders BAPs 24/25/28/29, trunk BAPs: spine tilt and roll), 1e-5 rad.

        ``parts``: :meth:`evaluate` at ``times_s``, when the caller has it already.
        """
        parts = self.evaluate(times_s) if parts is None else parts
        trunk = spine_track(parts["trunk_rad"] * BAP_PER_RAD, None,
                            parts["roll_rad"] * BAP_PER_RAD, dims.lean_weights)
        return shoulder_track(parts["shoulder_hh"], dims), trunk


def _runs_and_inhalations(transcript: Transcript, bouts, weights_by_bout, times) -> tuple:
    """Per frame: the run target (the bout's loudness during it, 0 elsewhere) and 1 on
    inhalations."""
    run = np.zeros(times.shape)
    ordered = is_ordered(times)
    spans = time_spans(times, [bout.start_s for bout in bouts], [bout.end_s for bout in bouts],
                       closed=True, ordered=ordered)
    for span, weight in zip(spans, weights_by_bout):
        run[span] = weight
    inhale = np.zeros(times.shape)
    inhaled = [seg for seg in transcript.segments if seg.inhaled]
    for span in time_spans(times, [seg.start for seg in inhaled], [seg.end for seg in inhaled],
                           ordered=ordered):
        inhale[span] = 1.0
    return run, inhale


def burst_body(transcript: Transcript, envelope_db, envelope_step_s: float,
               stats: RBMStatistics, dims: BodyDimensions, *, fps: float, n_frames: int,
               intensity: float, velocity: float | None, seed: int,
               release_s: float = 0.5) -> BurstBody:
    """Build the body of a laugh (see the module docstring).

    Parameters
    ----------
    transcript : Transcript
    envelope_db, envelope_step_s
        The audio's intensity (dB) every ``envelope_step_s`` seconds (to time the pulses).
    stats : RBMStatistics
        The model's rhythm statistics: Eq. 4 sets the pulses' size from INT and the rocking.
    dims : BodyDimensions
    fps : float
    n_frames : int
        Frames of the render grid the slow components are computed on.
    intensity : float in [0, 1]
        INT.
    velocity : float in [0, 1] or None
        VEL of the rocking; None: from the laugh's burst rate (Eq. 4 reversed).
    seed : int
        The rocking's phase.
    """
    pulses = find_pulses(transcript, envelope_db, envelope_step_s, DEFAULT_MAX_PAUSE_S)
    rate = burst_rate_hz(transcript)
    if velocity is None:
        velocity = 0.5 if rate is None else velocity_for_frequency(stats.shoulder, rate)
    gain = display_gain(intensity)
    shoulder = control(stats.shoulder, intensity, velocity)
    peak_hh = 2.0 * float(shoulder.amplitudes.sum())
    period = 1.0 / (rate or float(shoulder.frequencies_hz[0]))
    weights = loudness_weights([p.level_db for p in pulses])
    bouts, bout_weights = [], []
    members_of: dict[int, list[int]] = {}
    for i, pulse in enumerate(pulses):
        members_of.setdefault(pulse.bout, []).append(i)
    for number in sorted(members_of):
        members = members_of[number]
        peaks = np.array([pulses[i].time_s for i in members]) + PULSE_LAG_S
        keep = np.concatenate([[True], np.diff(peaks) > 1e-3])  # two bursts on one peak: one
        amps = peak_hh * weights[members]
        bouts.append(pulse_bout(peaks[keep], amps[keep], period))
        bout_weights.append(float(np.mean(weights[members])))
    times = frame_times(int(n_frames), fps)
    run, inhale = _runs_and_inhalations(transcript, bouts, bout_weights, times)
    activity = follow(laughter_activity(transcript, fps, times.size), fps,
                      _gains(ACTIVITY_RESPONSE))
    torso = control(stats.torso, intensity, velocity)
    phase = float(np.random.default_rng(seed).uniform(0.0, 2 * np.pi))
    rock_rad = float(lean_angle_rad(torso.amplitudes[0], dims))
    inhaling = follow(inhale, fps, _gains(INHALE_RESPONSE))
    slow = {
        "shoulder_hh": INHALE_RISE_HH * gain * inhaling,
        "trunk_rad": (-TRUNK_BACK_RAD * gain * follow(run, fps, _gains(RUN_TRUNK_RESPONSE))
                      - INHALE_TRUNK_RAD * inhaling),
        "roll_rad": rock_rad * np.clip(activity, 0.0, None)
        * np.cos(2 * np.pi * torso.frequencies_hz[0] * times + phase),
        "head_rad": -HEAD_BACK_RAD * gain * follow(run, fps, _gains(RUN_HEAD_RESPONSE)),
    }
    intervals = [np.diff(b.peaks_s) for b in bouts if b.peaks_s.size > 1]
    mean_rate = 1.0 / float(np.mean(np.concatenate(intervals))) if intervals else None
    moving = [b.start_s for b in bouts] + [b.end_s for b in bouts]
    return BurstBody(tuple(bouts), pulses, float(fps), slow, stats, float(intensity), gain,
                     mean_rate, min(moving, default=0.0), max(moving, default=0.0), release_s,
                     rest_s=times.size / fps)


def _pulse_scale(stats: RBMStatistics, intensity: float) -> float:
    """A pulse's rise at INT, head heights: 2 (A1 + A2) of Eq. 4, the trough-to-crest swing of
    Eq. 3's two harmonics (a pulse rises from rest by its whole size)."""
    return 2.0 * float(control(stats.shoulder, intensity, 0.5).amplitudes.sum())


