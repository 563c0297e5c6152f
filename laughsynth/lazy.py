"""Lazily loaded package names (PEP 562), so ``import laughsynth.X`` stays cheap.

A package lists which submodule defines each public name; :func:`attach` returns the package's
``__getattr__`` and ``__dir__``, which import the submodule on first use and keep the name.
"""

from __future__ import annotations

import importlib
import sys


def attach(package: str, names: dict[str, str]):
    """``(__getattr__, __dir__)`` for ``package`` whose ``names`` map a public name to the
    submodule (relative to ``package``) that defines it."""
    def __getattr__(name):
        if name in names:
            module = importlib.import_module(f"{package}.{names[name]}")
            value = getattr(module, name)
            setattr(sys.modules[package], name, value)  # later lookups skip __getattr__
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
