"""The shipped transcriber is what regenerating the bootstrap corpus and retraining gives."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _script():
    spec = importlib.util.spec_from_file_location("make_default_model",
                                                  ROOT / "scripts" / "make_default_model.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_regenerate_and_retrain_reproduces_models_transcriber(tmp_path):
    script = _script()
    report = script.build_transcriber(tmp_path / "t", ROOT / "models" / "default", 0, 48)
    shipped = ROOT / "models" / "transcriber"
    assert (json.loads((shipped / "manifest.json").read_text())
            == json.loads((tmp_path / "t" / "manifest.json").read_text()))
    with np.load(shipped / "transcriber.npz") as ours, \
            np.load(tmp_path / "t" / "transcriber.npz") as theirs:
        assert sorted(ours.files) == sorted(theirs.files)
        for key in ours.files:
            # another machine's BLAS may round the last bits of the covariance's inverse
            np.testing.assert_allclose(theirs[key], ours[key], rtol=1e-7, atol=1e-9,
                                       err_msg=key)
    assert report.frame_accuracy > 0.85
