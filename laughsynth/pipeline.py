"""Render a laugh: the only place that knows the order of the stages.

readers and analysis (:func:`laughsynth.frontend.analyze_laugh`) -> synthesis (face: lips/jaw
CGMs and unit selection; body: the torso following the head, the rhythmic movements) -> one
timeline (every track on the frame grid, faded in and out) -> writers (:meth:`Animation.save`).
Each stage returns tracks; this module only wires them.
"""

from __future__ import annotations

from .body.pd import head_bap_track, torso_from_head, torso_track
from .bundle import ModelBundle, load_model
from .timeline import RELEASE_S, Animation, RenderInfo, apply_fade, frame_times, n_frames_for
from .validation import check_choice, check_fps, check_seed, check_unit_interval

#: The bodies ``render`` offers: ``"bursts"`` (default) pulses with each burst of the laugh;
#: ``"paper"`` is the paper's rhythmic model (F1 = the mean burst rate, one INT per laugh).
BODIES = ("bursts", "paper")


def render(
    audio,
    transcript=None,
    *,
    model=None,
    seed: int = 0,
    intensity: float | None = None,
    velocity: float | None = None,
    fps: float = 25.0,
    tier=None,
    unknown_labels: str = "error",
    extra_labels: dict | None = None,
    body: str = "bursts",
) -> Animation:
    """Render a laugh: audio + pseudo-phoneme transcript in, every animation track out.

    Parameters
    ----------
    audio : path or (ndarray, float)
        WAV/FLAC/OGG/MP3 file, or mono/multichannel samples in [-1, 1] (or integer PCM) with
        their rate in Hz. Both go through the same intake (mixed to mono, clipped to full scale).
    transcript : path, Transcript or None
        HTK ``.lab``, Praat ``.TextGrid``, Audacity labels (``.txt``) or ``.json``. None:
        transcribed from the audio by :func:`laughsynth.transcriber.transcribe` with the
        shipped transcriber model (``meta.transcript`` then starts with "automatic").
    model : path, ModelBundle or None
        A model bundle directory (read once per process while unchanged), a bundle, or None
        for the shipped default.
    seed : int >= 0
        Seeds every random choice (phases, tie-breaks); same inputs + seed = same files.
    intensity, velocity : float in [0, 1] or None
        The rhythmic-movement controls of paper Eq. 4. None: intensity is estimated from the
        audio and velocity follows from the laugh's burst rate.
    fps : float
        Frame rate of the output, 10 to 120 (Greta plays 25 whatever the file says).
    tier : str or int, optional
        TextGrid tier (name or 0-based index); default the first interval tier.
    unknown_labels : {"error", "vowel", "sil"}
    extra_labels : dict, optional
        Transcript label -> pseudo-phoneme class, added to the label table.
    body : {"bursts", "paper"}
        ``"bursts"``: one pulse of the shoulders and trunk per burst, phase-locked to the audio
        and sized by its loudness, a trunk that breathes, a sideways rock, a head that throws
        back on runs and bobs (:mod:`laughsynth.body.burst_body`). ``"paper"``: the paper's
        rhythmic model (:mod:`laughsynth.body.timing`). Either way the face is scaled by the
        display gain of INT and the smile held (:mod:`laughsynth.face.display`).

    Returns
    -------
    Animation
        Tracks ``"lips"``, ``"upper_face"``, ``"head"`` (FAPs), ``"head_skullbase"``,
        ``"torso"``, ``"shoulders"``, ``"torso_sway"`` (BAPs in 1e-5 rad; the face tracks when
        the model holds them), the 16 kHz audio, ``meta`` (a :class:`RenderInfo`) and
        ``rhythm`` (the rhythmic-movement episodes).
    """
    from .bursts import burst_rate_hz, display_gain, estimate_intensity
    from .frontend import analyze_laugh

    fps = check_fps(fps)
    intensity = check_unit_interval(intensity, "intensity", optional=True)
    velocity = check_unit_interval(velocity, "velocity", optional=True)
    seed = check_seed(seed)
    body = check_choice(body, "body", BODIES)
    bundle: ModelBundle = load_model(model)
    if transcript is None:
        from .transcriber import read_and_transcribe

        audio, transcript = read_and_transcribe(audio)
    laugh = analyze_laugh(audio, transcript, fps=fps, normalization=bundle.features, tier=tier,
                          unknown_labels=unknown_labels, extra_labels=extra_labels)

    estimated = estimate_intensity(laugh.prosody.intensity_db, laugh.frame_classes,
                                   laugh.transcript)
    used_intensity = estimated if intensity is None else intensity
    n_frames = n_frames_for(laugh.duration_s + RELEASE_S, fps)
    times = frame_times(n_frames, fps)

    tracks = _face(laugh, bundle, seed, display_gain(used_intensity))
    if body == "paper":
        rhythm, body_tracks, frequencies = _paper_body(laugh, bundle, times, used_intensity,
                                                       velocity, seed)
    else:
        rhythm, body_tracks, frequencies = _burst_body(laugh, bundle, times, used_intensity,
                                                       velocity, seed, tracks.get("head"))
    if "head" in tracks:
        head = tracks["head"].values
        tracks["torso"] = torso_track(torso_from_head(head, fps), bundle.body.lean_weights)
        # Greta's players ignore FAPs 48-50: the same head rotation goes out as skullbase BAPs
        tracks["head_skullbase"] = head_bap_track(head)
    tracks.update(body_tracks)

    info = RenderInfo(
        duration_s=laugh.duration_s, seed=seed, intensity=used_intensity,
        intensity_estimated=estimated, burst_rate_hz=burst_rate_hz(laugh.transcript),
        episodes=len(rhythm), transcript=laugh.transcript.source, body=body,
        display_gain=display_gain(used_intensity),
        model=None if bundle.path is None else str(bundle.path), **frequencies,
    )
    animation = Animation(fps=fps, n_frames=n_frames, audio=laugh.samples,
                          sample_rate=laugh.sample_rate, meta=info, rhythm=rhythm)
    for name, track in tracks.items():
        animation.add(name, track)
    apply_fade(animation, end_s=laugh.duration_s)
    return animation


def _face(laugh, bundle: ModelBundle, seed: int, gain: float) -> dict:
    """Lips/jaw, upper face and head tracks, the Duchenne display scaled by ``gain`` and the
    smile held through the laughter."""
    from .bursts import laughter_activity
    from .face.display import hold_smile, scale_display
    from .face.tracks import lip_jaw_track, upper_face_tracks

    fps = laugh.fps
    activity = laughter_activity(laugh.transcript, fps, laugh.n_frames)
    lips = lip_jaw_track(bundle.lips, laugh.features, laugh.frame_classes, fps)
    tracks = {"lips": hold_smile(scale_display(lips, gain), activity, fps)}
    if bundle.upper_face is not None:
        upper, head = upper_face_tracks(bundle.upper_face, laugh.transcript, fps,
                                        laugh.n_frames, seed, bundle.unit_selection.as_kwargs())
        if upper is not None:
            tracks["upper_face"] = hold_smile(scale_display(upper, gain), activity, fps)
        tracks["head"] = scale_display(head, gain)
    return tracks


def _paper_body(laugh, bundle: ModelBundle, times, intensity, velocity, seed):
    """The paper's body: one rhythmic-movement episode per run of laughter (§3.3, §4.2)."""
    from .body.episodes import laugh_rhythm, rhythm_tracks
    from .body.timing import warn_if_clamped

    rhythm = laugh_rhythm(laugh.transcript, bundle.rhythm, fps=laugh.fps, intensity=intensity,
                          velocity=velocity, seed=seed, release_s=RELEASE_S)
    for movement in rhythm.movements:
        warn_if_clamped(movement, stacklevel=3)
    shoulders, sway = rhythm_tracks(rhythm.movements, times, bundle.body, laugh.fps)
    first = rhythm.movements[0] if rhythm.movements else None
    frequencies = {"velocity": velocity, "shoulder_f1_source": rhythm.f1_source}
    if first is not None:
        frequencies.update(
            velocity=first.velocity,
            shoulder_f1_hz=float(first.shoulder.frequencies_hz[0]),
            shoulder_f2_hz=float(first.shoulder.frequencies_hz[1]),
            torso_f1_hz=float(first.torso.frequencies_hz[0]))
    return rhythm.movements, {"shoulders": shoulders, "torso_sway": sway}, frequencies


def _burst_body(laugh, bundle: ModelBundle, times, intensity, velocity, seed, head):
    """The default body: one pulse per burst, breathing, rocking; the head's throw-back and
    bob are added to ``head`` (FAP 48) in place."""
    from .body.burst_body import burst_body

    prosody = laugh.prosody
    body = burst_body(laugh.transcript, prosody.envelope_db, prosody.envelope_step_s,
                      bundle.rhythm, bundle.body, fps=laugh.fps, n_frames=times.size,
                      intensity=intensity, velocity=velocity, seed=seed, release_s=RELEASE_S)
    parts = body.evaluate(times)
    if head is not None:
        head.values[:, 0] += parts["head_rad"][: head.n_frames] * 1e5
    shoulders, trunk = body.tracks(times, bundle.body, parts)
    frequencies = {"velocity": velocity, "shoulder_f1_hz": body.shoulder_f1_hz,
                   "shoulder_f1_source": "burst rate" if body.pulses else ""}
    return (body,), {"shoulders": shoulders, "torso_sway": trunk}, frequencies
