"""The ``laughsynth`` console script: the CLI, with a Ctrl-C during its imports handled too.

The command-line module imports numpy and friends; a SIGINT while they load would otherwise end in
a traceback before :func:`laughsynth.cli.main` can handle it.

When the command is done, every object is frozen out of the garbage collector (``gc.freeze``)
before the interpreter ends: its shutdown collections would otherwise walk every object the
command made (the model, the animation, numpy's and Praat's modules) only to let the process go
(a tenth of a CLI render here: ``scripts/bench_render.py --cases cli`` with the freeze
removed). Files are closed by then (every output is written and renamed inside the command),
and the standard streams are flushed at exit either way.
"""

from __future__ import annotations

import gc
import sys


def main() -> int:
    try:
        from .cli import main as cli_main
    except KeyboardInterrupt:
        print("laughsynth: interrupted", file=sys.stderr)
        return 130
    status = cli_main()
    gc.freeze()
    return status
