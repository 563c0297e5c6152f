"""``laughsynth.capture`` names its parts lazily; no submodule shadows a public name."""

from __future__ import annotations

import importlib
import subprocess
import sys

import laughsynth.capture as capture


def test_every_public_name_is_its_module_s_object_even_after_every_submodule_loads():
    for module in set(capture._LAZY.values()) | {"corpus", "neutral", "points", "result"}:
        importlib.import_module(f"laughsynth.capture.{module}")
    for name in capture.__all__:
        module = importlib.import_module(f"laughsynth.capture.{capture._LAZY[name]}")
        assert getattr(capture, name) is getattr(module, name), name
    assert sorted(capture.__all__) == sorted(capture._LAZY)
    assert callable(capture.retarget)


def test_import_loads_neither_scipy_nor_c3d():
    code = ("import sys, laughsynth.capture\n"
            "print(','.join(m for m in ('scipy', 'c3d') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == ""
