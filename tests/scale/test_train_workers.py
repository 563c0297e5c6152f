"""Training on every core and the prosody cache: same bundle whatever the worker count or the
cache, a warm cache skips Praat, and the cache trusts nothing it cannot read."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sklearn")

import laughsynth.prosody as prosody_module  # noqa: E402
from laughsynth.prosody import Prosody  # noqa: E402
from laughsynth.synthetic.corpus import make_bootstrap_corpus  # noqa: E402
from laughsynth.train_workers import ProsodyCache, WorkerPool  # noqa: E402
from laughsynth.training import train  # noqa: E402


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    directory = tmp_path_factory.mktemp("workers") / "corpus"
    make_bootstrap_corpus(directory, seed=5, n=6)
    return directory


def _bundle_digest(folder: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            digest.update(path.relative_to(folder).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


@pytest.mark.slow
def test_the_bundle_is_byte_identical_whatever_the_workers_and_the_cache(corpus, tmp_path,
                                                                         monkeypatch):
    report_one = train(corpus, tmp_path / "one", workers=1, progress=False)
    report_two = train(corpus, tmp_path / "two", workers=2, progress=False)
    one, two = report_one.output, report_two.output
    assert _bundle_digest(one) == _bundle_digest(two)
    # the held-out evaluation runs in the pool: its figures are exactly those of one process
    assert report_one.upper_rmse and report_one.upper_rmse == report_two.upper_rmse
    assert report_one.continuity == report_two.continuity
    assert report_one.lips_rmse == report_two.lips_rmse
    cache = tmp_path / "cache"
    cold = train(corpus, tmp_path / "cold", workers=2, cache_dir=cache, progress=False).output
    assert len(list(cache.glob("*.npz"))) == 6  # one entry per laugh's audio
    # a warm cache measures nothing: Praat may not be called
    monkeypatch.setattr(prosody_module.AnalysisSound, "prosody",
                        lambda *a, **k: pytest.fail("measured despite the cache"))
    warm = train(corpus, tmp_path / "warm", workers=1, cache_dir=cache, progress=False).output
    assert _bundle_digest(cold) == _bundle_digest(warm) == _bundle_digest(one)


def test_the_cache_key_follows_the_audio_content_not_its_name(tmp_path):
    first = tmp_path / "a.wav"
    first.write_bytes(b"RIFF" + bytes(range(256)) * 10)
    same = tmp_path / "elsewhere.wav"
    shutil.copy(first, same)
    edited = tmp_path / "edited.wav"
    edited.write_bytes(first.read_bytes()[:-1] + b"\x00")
    key = ProsodyCache.key(first, 25.0)
    assert ProsodyCache.key(same, 25.0) == key
    assert ProsodyCache.key(edited, 25.0) != key
    assert ProsodyCache.key(first, 30.0) != key  # another frame grid: another measurement


def test_the_cache_gives_back_what_was_stored_and_nothing_it_cannot_trust(tmp_path):
    cache = ProsodyCache(tmp_path / "cache")
    stored = Prosody(25.0, np.array([0.0, 220.5, 230.25]), np.array([40.0, 70.5, 71.0]),
                     np.linspace(40.0, 71.0, 9), 0.01)
    cache.store("k1", stored, 0.09)
    got, duration = cache.load("k1")
    assert duration == 0.09 and got.fps == 25.0 and got.envelope_step_s == 0.01
    for name in ("f0_hz", "intensity_db", "envelope_db"):
        np.testing.assert_array_equal(getattr(got, name), getattr(stored, name))
    assert cache.load("absent") is None
    (tmp_path / "cache" / "broken.npz").write_bytes(b"PK\x03\x04 not a zip")
    assert cache.load("broken") is None
    # an entry holding an object array would need pickle to read: refused, not unpickled
    np.savez(tmp_path / "cache" / "objects.npz", fps=25.0, f0_hz=np.array([{}], dtype=object),
             intensity_db=np.zeros(1), envelope_db=np.zeros(1), envelope_step_s=0.01,
             duration_s=1.0)
    assert cache.load("objects") is None
    np.savez(tmp_path / "cache" / "nan.npz", fps=25.0, f0_hz=np.array([np.nan]),
             intensity_db=np.zeros(1), envelope_db=np.zeros(1), envelope_step_s=0.01,
             duration_s=1.0)
    assert cache.load("nan") is None


def _square(x):
    return x * x


def _pid_and_square(x):
    import os

    return os.getpid(), x * x


@pytest.mark.parametrize("workers", [1, 2])
def test_the_pool_gives_results_in_task_order_and_keeps_its_processes(workers):
    import os

    with WorkerPool(workers) as pool:
        assert list(pool.map(_square, range(7), 2)) == [x * x for x in range(7)]
        first = [pool.submit(_pid_and_square, x) for x in range(4)]
        got = [f.result() for f in first]
        assert [square for _pid, square in got] == [0, 1, 4, 9]
        pids = {pid for pid, _square in got}
        if workers == 1:
            assert pids == {os.getpid()}  # one worker: this process, no pool
        else:
            assert os.getpid() not in pids and len(pids) <= 2
            # the processes of the analysis serve the evaluation too: no new start
            assert {pid for pid, _ in pool.map(_pid_and_square, range(6))} <= \
                set(pool._executor._processes)


@pytest.mark.parametrize("rate", [16000, 22050])
def test_the_analysis_of_the_decoded_audio_is_that_of_the_file(corpus, tmp_path, rate):
    # the worker hands the samples the corpus reader decoded to the analysis (no second
    # decode): the laugh measured is the one measured from the file, at 16 kHz or another rate
    import soundfile

    from laughsynth.features import FeatureNormalization
    from laughsynth.frontend import analyze_laugh
    from laughsynth.io.audio import load_audio, resample
    from laughsynth.io.corpus import corpus_files, load_laugh_and_audio
    from laughsynth.train_workers import _measure, _Task

    _root, laughs = corpus_files(corpus)
    name, files = laughs[0]
    if rate != 16000:
        wav = next(p for p in files if p.suffix == ".wav")
        samples, file_rate = load_audio(wav)
        copy = tmp_path / wav.name
        soundfile.write(copy, resample(samples, file_rate, rate), rate, subtype="PCM_16")
        files = [copy if p == wav else p for p in files]
    recording, _notes, audio = load_laugh_and_audio(name, files)
    samples, file_rate = load_audio(recording.audio_path)
    assert audio[1] == file_rate == rate
    np.testing.assert_array_equal(audio[0], samples)
    task = _Task(name, tuple(files), 25.0, None, "error", FeatureNormalization(), None)
    got = _measure(task, recording, audio)
    expected = analyze_laugh(recording.audio_path, recording.transcript, fps=25.0,
                             normalization=FeatureNormalization())
    assert got.duration_s == expected.duration_s
    np.testing.assert_array_equal(got.samples, expected.samples)
    for field in ("f0_hz", "intensity_db", "envelope_db"):
        np.testing.assert_array_equal(getattr(got.prosody, field),
                                      getattr(expected.prosody, field))
    np.testing.assert_array_equal(got.features, expected.features)
    np.testing.assert_array_equal(got.frame_classes, expected.frame_classes)
