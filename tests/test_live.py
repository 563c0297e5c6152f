"""Live mode: frame by frame, controls changed while the laugh plays, no jumps."""

from pathlib import Path

import numpy as np
import pytest

from laughsynth import InputError, LiveLaugh, render

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "corpora" / "example"
SHOULDER_BAP = 24  # left clavicle elevation: + is up (SPEC §9)


def assert_live_equals_file(offline, make_live, extra_frames=5):
    """Every frame of the rendered file (the fade after the audio included), then neutral."""
    live = make_live()
    rows = {"fap": [], "bap": []}
    for _ in range(offline.n_frames):
        frame = live.next_frame()
        rows["fap"].append(frame.fap)
        rows["bap"].append(frame.bap)
    for kind in ("fap", "bap"):
        ids, values = offline.parameters(kind)
        assert all(tuple(row) == ids for row in rows[kind])
        live_values = np.array([[row[i] for i in ids] for row in rows[kind]])
        np.testing.assert_array_equal(live_values, np.rint(values).astype(int))
    assert live.finished
    for _ in range(extra_frames):  # after the file: neutral
        frame = live.next_frame()
        assert all(v == 0 for v in frame.bap.values()) and all(v == 0 for v in frame.fap.values())


def test_live_frames_match_the_offline_render_when_nothing_changes():
    offline = render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", seed=2)
    assert offline.n_frames > int(offline.meta.duration_s * offline.fps) + 1  # a release tail
    assert_live_equals_file(
        offline, lambda: LiveLaugh.from_recording(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab",
                                                  seed=2))


def two_episode_transcript(tmp_path):
    """The example's labels with 1.81-2.92 s made one silence (> 1 s): two laughter episodes."""
    lines = []
    merged = False
    for line in (EXAMPLE / "laugh.lab").read_text().split("\n"):
        if not line.strip():
            continue
        start, end, label = line.split()
        if 18090000 <= int(start) < 29230000:
            if not merged:
                lines.append("18090000 29230000 sil")
                merged = True
            continue
        lines.append(f"{start} {end} {label}")
    path = tmp_path / "two.lab"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("body", ["bursts", "paper"])
def test_live_frames_match_a_render_with_two_episodes(tmp_path, body):
    lab = two_episode_transcript(tmp_path)
    offline = render(EXAMPLE / "laugh.wav", lab, seed=5, body=body)
    assert len(offline.rhythm) == (2 if body == "paper" else 1)
    assert_live_equals_file(
        offline, lambda: LiveLaugh.from_recording(EXAMPLE / "laugh.wav", lab, seed=5, body=body))


def test_intensity_change_on_a_recorded_burst_body_scales_the_pulses_without_a_jump():
    live = LiveLaugh.from_recording(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", seed=5,
                                    intensity=0.3)
    same = LiveLaugh.from_recording(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", seed=5,
                                    intensity=0.3)
    changed, kept = [], []
    for k in range(90):
        if k == 20:
            live.set_controls(intensity=1.0)
            with pytest.warns(UserWarning, match="follow the recording's bursts"):
                live.set_controls(velocity=0.9)
        changed.append(live.next_frame().bap[SHOULDER_BAP])
        kept.append(same.next_frame().bap[SHOULDER_BAP])
    changed, kept = np.array(changed, float), np.array(kept, float)
    np.testing.assert_array_equal(changed[:21], kept[:21])
    assert changed[30:].max() > 1.5 * kept[30:].max()  # a stronger laugh from then on
    steps = np.abs(np.diff(changed))
    assert steps[18:24].max() <= 1.5 * steps[25:60].max()  # no jump at the change


def test_set_controls_on_a_recording_changes_the_episodes_not_yet_ended(tmp_path):
    lab = two_episode_transcript(tmp_path)
    live = LiveLaugh.from_recording(EXAMPLE / "laugh.wav", lab, seed=5, intensity=0.2,
                                    body="paper")
    first, second = live.movements
    assert first.end_s < 2.0 < second.start_s
    while live.time_s < 1.0:  # inside the first episode
        live.next_frame()
    live.set_controls(intensity=0.9)
    assert [m.intensity for m in live.movements] == [0.9, 0.9]
    assert len(live.movements[1].pieces) == 1  # the episode still to come is rebuilt
    while live.time_s < first.end_s + 0.1:  # the first has ended (fading): left as it is
        live.next_frame()
    live.set_controls(intensity=0.4)
    assert [m.intensity for m in live.movements] == [0.9, 0.4]


def test_velocity_change_mid_laugh_speeds_the_shoulders_without_a_jump():
    live = LiveLaugh(fps=25, seed=1)
    live.start(intensity=0.8, velocity=0.0)
    shoulder = []
    for k in range(250):
        if k == 125:
            live.set_controls(velocity=1.0)
        shoulder.append(live.next_frame().bap.get(SHOULDER_BAP, 0))
    shoulder = np.array(shoulder, dtype=float)
    steps = np.abs(np.diff(shoulder))
    assert steps[124] <= 1.5 * steps[100:124].max()  # the change frame is an ordinary step

    def dominant_hz(x):
        x = x - x.mean()
        n = 16 * len(x)
        spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x)), n))
        freqs = np.fft.rfftfreq(n, 1 / 25)
        band = freqs >= 2.5
        return freqs[band][np.argmax(spectrum[band])]

    slow, fast = dominant_hz(shoulder[25:125]), dominant_hz(shoulder[150:250])
    assert fast > slow + 0.8, (slow, fast)


def test_stop_returns_to_neutral_and_frames_use_the_file_syntax():
    live = LiveLaugh(fps=25, release_s=0.4)
    live.start(intensity=1.0, burst_rate_hz=5.0)
    for _ in range(50):
        live.next_frame()
    live.stop()
    frames = [live.next_frame() for _ in range(20)]
    assert all(v == 0 for v in frames[-1].bap.values())
    assert live.finished
    mask, values = frames[-1].lines("bap")
    assert len(mask.split(" ")) == 295
    assert values.split(" ")[0] == str(frames[-1].index)
    assert len(values.split(" ")) - 1 == mask.split(" ").count("1")


def test_stop_in_the_frame_of_start_cancels_the_laugh():
    live = LiveLaugh(fps=25)
    live.start(intensity=1.0, velocity=0.7)
    live.stop()
    assert live.finished
    frames = [live.next_frame() for _ in range(50)]
    assert all(v == 0 for frame in frames for v in frame.bap.values())
    assert live.finished


def shoulder_frames(live, n, actions=None):
    actions = actions or {}
    out = []
    for k in range(n):
        if k in actions:
            actions[k](live)
        out.append(live.next_frame().bap[SHOULDER_BAP])
    return np.array(out, dtype=float)


def test_start_while_fading_adds_a_laugh_from_zero():
    stop_at, restart_at, n = 30, 35, 80
    stopped = {0: lambda lv: lv.start(intensity=1.0, velocity=0.5), stop_at: LiveLaugh.stop}
    restarted = dict(stopped)
    restarted[restart_at] = lambda lv: lv.start(intensity=1.0, velocity=0.5)
    alone = shoulder_frames(LiveLaugh(fps=25, seed=3), n, stopped)
    live = LiveLaugh(fps=25, seed=3)
    both = shoulder_frames(live, n, restarted)
    # the new laugh starts at exactly 0: the frame of the restart is the fading laugh's own
    assert abs(alone[restart_at]) > 1000  # (the reviewer's case: 4980 -> 0 in one frame)
    np.testing.assert_array_equal(both[: restart_at + 1], alone[: restart_at + 1])
    steps = np.abs(np.diff(both))
    assert steps[restart_at - 1: restart_at + 3].max() <= 1.5 * steps[5:stop_at].max()
    assert np.ptp(both[60:]) > 0  # the new laugh plays on after the old one has faded out
    assert np.all(alone[60:] == 0)
    assert len(live.movements) == 1 and not live.finished  # the faded one is gone


def test_start_while_fading_keeps_both_movements():
    live = LiveLaugh(fps=25, seed=3)
    live.start()
    for _ in range(30):
        live.next_frame()
    live.stop()
    for _ in range(5):
        live.next_frame()
    live.start()
    assert len(live.movements) == 2
    old, new = live.movements
    assert old.end_s == pytest.approx(30 / 25) and new.start_s == pytest.approx(35 / 25)


def test_start_while_playing_changes_the_controls():
    changes = {0: lambda lv: lv.start(intensity=0.8, velocity=0.0)}
    again = dict(changes)
    again[60] = lambda lv: lv.start(intensity=0.5, velocity=1.0)
    controlled = dict(changes)
    controlled[60] = lambda lv: lv.set_controls(intensity=0.5, velocity=1.0)
    live = LiveLaugh(fps=25, seed=1)
    started_twice = shoulder_frames(live, 120, again)
    np.testing.assert_array_equal(started_twice,
                                  shoulder_frames(LiveLaugh(fps=25, seed=1), 120, controlled))
    assert len(live.movements) == 1


def test_controls_without_a_laugh_are_bad_input():
    with pytest.raises(InputError):
        LiveLaugh().set_controls(intensity=0.5)
    live = LiveLaugh()
    live.start()
    live.next_frame()
    live.stop()
    with pytest.raises(InputError):
        live.set_controls(intensity=0.5)


def test_a_burst_rate_the_frame_rate_cannot_carry_is_clamped_with_a_warning():
    live = LiveLaugh(fps=25)
    with pytest.warns(UserWarning, match="14.00 Hz"):
        live.start(burst_rate_hz=14.0)
    assert live.movements[0].shoulder.frequencies_hz[0] == pytest.approx(10.0)


def test_a_long_session_keeps_few_pieces_and_plays_what_the_full_history_plays():
    from laughsynth.body.frames import shoulder_frame

    live = LiveLaugh(fps=25, seed=3)
    live.start(intensity=0.6, velocity=0.5)
    rng = np.random.default_rng(1)
    played, changes = [], []
    history = None
    for k in range(600):
        if k and k % 7 == 0:
            controls = {"intensity": float(rng.uniform(0.2, 1.0)),
                        "velocity": float(rng.uniform(0.0, 1.0))}
            live.set_controls(**controls)
            changes.append((k / 25.0, controls))
        if k == 1:
            history = live.movements[0]  # the whole history is rebuilt from this one below
        played.append(live.next_frame().bap[SHOULDER_BAP])
    assert len(live.movements[0].pieces) <= 3  # 85 changes made, only the last ones kept
    full = history
    for at, controls in changes:
        full = full.with_controls(at_time_s=at, **controls)
    times = np.arange(600) / 25.0
    rise, _ = full.evaluate(times, fps=25.0)
    expected = [round(dict(shoulder_frame(r, live.bundle.body))[SHOULDER_BAP]) for r in rise]
    assert played[1:] == expected[1:]


def test_a_live_laugh_without_a_recording_has_a_face_on_the_bodys_pulses():
    live = LiveLaugh(fps=25, seed=0)
    live.start(intensity=0.4, velocity=0.5)
    jaw, corner, shoulder, ids = [], [], [], set()
    for k in range(200):
        if k == 100:
            live.set_controls(intensity=1.0, velocity=1.0)
        frame = live.next_frame()
        jaw.append(frame.fap[3])
        corner.append(frame.fap[12])
        shoulder.append(frame.bap[SHOULDER_BAP])
        ids.add(tuple(frame.fap))
    jaw, corner, shoulder = (np.array(x, dtype=float) for x in (jaw, corner, shoulder))
    assert len(ids) == 1 and jaw[0] == 0  # the same FAPs in every frame, neutral at the start
    window = slice(30, 100)
    # the jaw opens on the shoulder pulses: they rise and fall together
    assert np.corrcoef(jaw[window], shoulder[window])[0, 1] > 0.5
    assert corner[150:].mean() > 1.2 * corner[window].mean()  # a stronger laugh smiles more
    steps = np.abs(np.diff(jaw))
    # no jump at the change: no step there larger than the louder laugh's own
    assert steps[99:106].max() <= 1.2 * max(steps[window].max(), steps[120:].max())
    assert np.percentile(jaw[150:], 90) > 1.3 * np.percentile(jaw[window], 90)  # opens wider
    live.stop()
    rest = [live.next_frame() for _ in range(20)]
    assert all(v == 0 for v in rest[-1].fap.values())


def test_face_false_keeps_a_body_only_laugh():
    live = LiveLaugh(fps=25, face=False)
    live.start(intensity=0.8)
    assert live.next_frame().fap == {}


@pytest.mark.parametrize("seed", [0, 2])  # seeds whose single renders at INT 0.9 opened little
def test_a_bigger_live_laugh_opens_the_jaw_wider_whatever_the_seed(seed):
    jaw_p90 = []
    for intensity in (0.2, 0.9):
        live = LiveLaugh(fps=25, seed=seed)
        live.start(intensity=intensity, velocity=0.5)
        jaw = [live.next_frame().fap[3] for _ in range(150)][25:]
        jaw_p90.append(np.percentile(jaw, 90))
    # the display gain of a render: 0.55 + 0.9 INT, 1.86 times from INT 0.2 to 0.9
    assert jaw_p90[1] > 1.6 * jaw_p90[0]
