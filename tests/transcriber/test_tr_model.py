"""The classifier on clusters whose classes are known; the model files and their checks."""

import json

import numpy as np
import pytest

from laughsynth.errors import InputError
from laughsynth.transcriber.features import N_FEATURES
from laughsynth.transcriber.model import (
    ARRAYS_FILE,
    default_transcriber_path,
    fit_model,
    read_model,
    save_model,
    split_state,
    state_name,
)


def clusters(seed=0, n=400):
    """Three well separated Gaussian clusters in the feature space and their states."""
    rng = np.random.default_rng(seed)
    centres = rng.normal(0.0, 6.0, size=(3, N_FEATURES))
    names = ["sil", "a", "fricative:in"]
    labels = rng.integers(0, 3, size=n)
    x = centres[labels] + rng.normal(0.0, 1.0, size=(n, N_FEATURES))
    return x, [names[i] for i in labels]


def test_state_names_carry_the_airflow():
    assert state_name("a", True) == "a:in" and split_state("a:in") == ("a", True)
    assert state_name("sil", True) == "sil" and split_state("ne") == ("ne", False)


def test_separated_clusters_are_classified():
    x, states = clusters(0)
    model = fit_model([x], [states])
    test_x, test_states = clusters(0, n=1000)  # same centres, fresh noise (same seed: centres)
    found = np.array(model.states)[np.argmax(model.log_likelihoods(test_x[400:]), axis=1)]
    assert np.mean(found == np.array(test_states[400:])) > 0.99


def test_transitions_are_the_counted_ones():
    x = np.random.default_rng(1).normal(size=(6, N_FEATURES))
    model = fit_model([x], [["sil", "sil", "sil", "a", "a", "a"]])
    p = np.exp(model.log_transitions)
    sil, a = model.states.index("sil"), model.states.index("a")
    # counts + 1: sil->sil 2+1, sil->a 1+1 of 5; a->a 2+1 of 4
    assert p[sil, sil] == pytest.approx(3 / 5) and p[sil, a] == pytest.approx(2 / 5)
    assert p[a, a] == pytest.approx(3 / 4)
    assert np.allclose(p.sum(axis=1), 1.0)


def test_round_trip(tmp_path):
    x, states = clusters(2)
    model = fit_model([x], [states], {"corpus": "clusters"})
    save_model(model, tmp_path / "m")
    back = read_model(tmp_path / "m")
    assert back.states == model.states and back.provenance["corpus"] == "clusters"
    for name in ("mean", "scale", "means", "precision", "log_priors", "log_transitions"):
        assert np.array_equal(getattr(back, name), getattr(model, name))


def test_the_shipped_model_held_out_the_face_models_held_out_laughs():
    from laughsynth.bundle import default_model_path, read_bundle

    model = read_model(default_transcriber_path())
    face_held_out = set(read_bundle(default_model_path()).provenance.held_out)
    assert "sil" in model.states and face_held_out
    assert set(model.provenance["held_out"]) == face_held_out
    assert model.provenance["n_training_laughs"] == 48 - len(face_held_out)


def _saved(tmp_path):
    x, states = clusters(3)
    return save_model(fit_model([x], [states]), tmp_path / "m")


@pytest.mark.parametrize("change", [
    {"format": "laughsynth-model"}, {"format_version": 2}, {"states": ["a", "a"]},
    {"states": ["sil", "xylophone"]}, {"n_features": 3}, {"acoustic_weight": -1},
    {"acoustic_weight": True}, {"provenance": []},
])
def test_a_broken_manifest_is_refused(tmp_path, change):
    directory = _saved(tmp_path)
    manifest = json.loads((directory / "manifest.json").read_text())
    manifest.update(change)
    (directory / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match=str(directory)):
        read_model(directory)


def test_wrong_arrays_are_refused(tmp_path):
    directory = _saved(tmp_path)
    arrays = dict(np.load(directory / ARRAYS_FILE))
    arrays["means"] = arrays["means"][:, :5]
    np.savez(directory / ARRAYS_FILE, **arrays)
    with pytest.raises(InputError, match="means"):
        read_model(directory)
    arrays = dict(np.load(directory / ARRAYS_FILE))
    np.savez(directory / ARRAYS_FILE, **{**arrays, "means": np.full((3, 3), np.nan)})
    with pytest.raises(InputError):
        read_model(directory)


def test_an_object_array_is_never_unpickled(tmp_path):
    directory = _saved(tmp_path)
    arrays = dict(np.load(directory / ARRAYS_FILE))
    arrays["mean"] = np.array([{"a": 1}], dtype=object)
    np.savez(directory / ARRAYS_FILE, **arrays)
    with pytest.raises(InputError):
        read_model(directory)


def test_missing_directory_and_foreign_directory(tmp_path):
    with pytest.raises(InputError):
        read_model(tmp_path / "nothing")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "thesis.txt").write_text("mine")
    x, states = clusters(4)
    with pytest.raises(InputError, match="other files"):
        save_model(fit_model([x], [states]), tmp_path / "notes")
    assert (tmp_path / "notes" / "thesis.txt").read_text() == "mine"
