"""Render cost against its true floor, and peak memory, on short and hour-long inputs.

    python scripts/bench_render.py [--cases 60s,1h,1h800,44k] [--repeat 3] [--memory-only]

The **floor** is what no render can avoid: reading the audio (soundfile, as float64 mono),
resampling it to 16 kHz (soxr, the render's quality; nothing to do for a 16 kHz file) and Praat's
pitch and intensity at 16 kHz with the render's settings (10 ms step, 75-1000 Hz). For each case
the script runs ``--repeat`` rounds, each timing the floor, a render, a render + save and a save
once, in that order, and prints two ratios for each mode:

* the fastest run over the fastest floor (slower runs measure other load on the machine, not the
  code);
* the median of the rounds' own ratios (each run against the floor of its own round): a fastest
  floor can be a quiet moment of the host that no render shares (Praat's pitch runs on two
  threads, the rest of a render on one, so the two feel the host's load differently), and a
  median of paired runs does not hang on one such moment.

The modes:

* ``render / floor`` (``laughsynth.render``) and ``render+save / floor`` (``Animation.save``:
  ``.fap``, ``.bap``, ``.wav``), and the save alone of one rendered animation (its share of the
  floor: the difference of the two minima above is noisier);
* the peak resident memory (``VmHWM``) of a fresh process that does the floor, one that
  renders, and one that renders and saves (one run each: memory does not depend on the load);
* for the 44.1 kHz case, the render+save process's peak memory per audio minute: the slope
  between a 1-minute and a ``--minutes-44k`` input of the same laugh (what a longer input adds).

Cases (all made from the example laugh, ``corpora/example``, tiled):

* ``60s``: 15 tiles, one laugh of 62.5 s at 16 kHz;
* ``1h``: 863 tiles back to back (60.0 minutes at 16 kHz): one laugh, one rhythmic episode;
* ``1h800``: 800 tiles, each followed by 1.2 s of silence (71.6 minutes at 16 kHz): 800 separate
  laughs (a silence of 1 s or more ends a laughter episode), the input whose cost used to grow
  with the square of its length;
* ``44k``: the example resampled to 44.1 kHz, tiled to ``--minutes-44k`` minutes (memory).

Last, the wall time of a ``laughsynth render`` process on the example laugh against a bare
``python -c "import numpy, soundfile, parselmouth"`` process, ``--repeat-cli`` interleaved
rounds, the same two ratios; laughsynth's bytecode is compiled first, as ``pip install``
compiles it (an editable checkout run under ``PYTHONDONTWRITEBYTECODE`` would otherwise parse
every module anew).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "corpora" / "example"
TARGET_RATE = 16000
#: HTK .lab times are in units of 100 ns.
LAB_UNITS = 10_000_000


def _example():
    import soundfile

    samples, rate = soundfile.read(str(EXAMPLE / "laugh.wav"), dtype="int16")
    lines = [line.split() for line in (EXAMPLE / "laugh.lab").read_text().splitlines()
             if line.strip()]
    return samples, rate, [(int(a), int(b), label) for a, b, label in lines]


def make_input(out: Path, name: str, tiles: int, gap_s: float = 0.0, rate: int | None = None
               ) -> tuple[Path, Path, float]:
    """``tiles`` copies of the example laugh, each followed by ``gap_s`` seconds of silence, at
    ``rate`` Hz (default the example's own), as ``name.wav`` (16-bit PCM) and ``name.lab``.

    Returns the two paths and the duration in seconds.
    """
    import numpy as np
    import soundfile

    samples, own_rate, segments = _example()
    rate = rate or own_rate
    if rate != own_rate:
        import soxr

        floats = soxr.resample(samples.astype(np.float64) / 32768.0, own_rate, rate, "HQ")
        samples = np.clip(np.rint(floats * 32767.0), -32768, 32767).astype(np.int16)
    tile = np.concatenate([samples, np.zeros(int(round(gap_s * rate)), dtype=np.int16)])
    wav, lab = out / f"{name}.wav", out / f"{name}.lab"
    with soundfile.SoundFile(str(wav), "w", rate, 1, "PCM_16") as sound:
        for _ in range(tiles):
            sound.write(tile)
    tile_units = tile.size * LAB_UNITS / rate
    laugh_end = segments[-1][1]
    with open(lab, "w") as handle:
        for k in range(tiles):
            offset = round(k * tile_units)
            for start, end, label in segments:
                handle.write(f"{offset + start} {offset + end} {label}\n")
            gap_end = round((k + 1) * tile_units)
            if gap_end > offset + laugh_end:
                handle.write(f"{offset + laugh_end} {gap_end} sil\n")
    return wav, lab, tiles * tile.size / rate


_FLOOR = f"""
import numpy as np, soundfile, soxr, parselmouth
def floor(path):
    data, rate = soundfile.read(path, dtype="float64", always_2d=True)
    samples = data[:, 0] if data.shape[1] == 1 else data.mean(axis=1)
    del data
    if rate != {TARGET_RATE}:
        samples = soxr.resample(samples, rate, {TARGET_RATE}, quality="HQ")
    sound = parselmouth.Sound(samples, sampling_frequency={TARGET_RATE})
    sound.to_pitch_ac(time_step=0.01, pitch_floor=75.0, pitch_ceiling=1000.0,
                      voicing_threshold=0.45)
    sound.to_intensity(minimum_pitch=75.0, time_step=0.01)
"""

_CHILD = """
import json, resource, sys, time, warnings
warnings.simplefilter("ignore")
{floor}
mode, audio, transcript, out = sys.argv[1:5]
start = time.perf_counter()
if mode == "floor":
    floor(audio)
else:
    import laughsynth
    animation = laughsynth.render(audio, transcript)
    if mode == "save":
        animation.save(out)
# VmHWM, not ru_maxrss: Linux carries ru_maxrss over fork and exec, so a child of this
# benchmark would report the benchmark's own peak (hour-long timing runs) as its own.
with open("/proc/self/status") as status:
    hwm = [line for line in status if line.startswith("VmHWM:")]
peak = int(hwm[0].split()[1]) if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({{"seconds": time.perf_counter() - start, "peak_mib": peak / 1024}}))
"""


def peak_memory(mode: str, audio: Path, transcript: Path, out: Path) -> float:
    """Peak resident memory (MiB) of a fresh process doing ``mode`` (floor, render, save)."""
    code = _CHILD.format(floor=_FLOOR)
    result = subprocess.run([sys.executable, "-c", code, mode, str(audio), str(transcript),
                             str(out)], check=True, capture_output=True, text=True)
    return json.loads(result.stdout.strip().splitlines()[-1])["peak_mib"]


def interleaved(functions: dict, repeat: int) -> dict:
    """``repeat`` rounds, each running every function once in order: name -> the list of its
    times (seconds), one per round."""
    times: dict = {name: [] for name in functions}
    for _ in range(repeat):
        for name, fn in functions.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    return times


def ratios(times: dict, name: str, base: str) -> tuple[float, float]:
    """``name`` against ``base``: (fastest over fastest, median of the rounds' own ratios)."""
    paired = sorted(a / b for a, b in zip(times[name], times[base]))
    middle = len(paired) // 2
    median = paired[middle] if len(paired) % 2 else 0.5 * (paired[middle - 1] + paired[middle])
    return min(times[name]) / min(times[base]), median


def time_case(audio: Path, transcript: Path, out: Path, repeat: int) -> dict:
    import warnings

    import laughsynth

    namespace: dict = {}
    exec(_FLOOR, namespace)  # the same floor code the memory child runs
    floor = namespace["floor"]

    def render():
        laughsynth.render(audio, transcript)

    def render_and_save():
        laughsynth.render(audio, transcript).save(out / "bench")

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        render_and_save()  # warm lazy imports and the model cache once
        rendered = laughsynth.render(audio, transcript)
        return interleaved({"floor": lambda: floor(str(audio)), "render": render,
                            "render+save": render_and_save,
                            "save": lambda: rendered.save(out / "bench")}, repeat)


def cli_ratio(repeat: int, out: Path) -> dict:
    cli = [sys.executable, "-m", "laughsynth.cli", "render", str(EXAMPLE / "laugh.wav"),
           "--transcript", str(EXAMPLE / "laugh.lab"), "-o", str(out / "cli"), "--quiet"]
    bare = [sys.executable, "-c", "import numpy, soundfile, parselmouth"]
    # An installed package has its bytecode compiled by pip, as numpy's is; an editable checkout
    # under PYTHONDONTWRITEBYTECODE would recompile every module on every run (~0.14 s here).
    import compileall

    import laughsynth

    compileall.compile_dir(Path(laughsynth.__file__).parent, quiet=1)
    subprocess.run(cli, check=True)  # warm the file cache
    return interleaved({"cli": lambda: subprocess.run(cli, check=True),
                        "bare": lambda: subprocess.run(bare, check=True)}, repeat)


CASES = {
    "60s": dict(tiles=15),
    "1h": dict(tiles=863),
    "1h800": dict(tiles=800, gap_s=1.2),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="60s,1h,1h800,44k",
                        help="comma-separated: 60s, 1h, 1h800, 44k, cli")
    parser.add_argument("--repeat", type=int, default=3,
                        help="timed rounds (each runs the floor and every mode once)")
    parser.add_argument("--repeat-cli", type=int, default=9)
    parser.add_argument("--minutes-44k", type=float, default=20.0)
    parser.add_argument("--memory-only", action="store_true", help="skip the timings")
    args = parser.parse_args(argv)
    cases = [c for c in args.cases.split(",") if c]
    import laughsynth

    print(f"laughsynth from {Path(laughsynth.__file__).parent}")
    with tempfile.TemporaryDirectory(prefix="bench-render-") as tmp:
        tmp = Path(tmp)
        rows = []
        for case in [c for c in cases if c in CASES]:
            audio, transcript, duration = make_input(tmp, case, **CASES[case])
            times = {} if args.memory_only else time_case(audio, transcript, tmp, args.repeat)
            memory = {mode: peak_memory(mode, audio, transcript, tmp / "mem")
                      for mode in ("floor", "render", "save")}
            rows.append((case, duration, times, memory))
            _print_row(*rows[-1])
        if "44k" in cases:
            one = make_input(tmp, "44k_1", round(60 / 4.169), rate=44100)
            many = make_input(tmp, "44k_n", round(args.minutes_44k * 60 / 4.169), rate=44100)
            small, large = (peak_memory("save", a, t, tmp / "mem") for a, t, _ in (one, many))
            slope = (large - small) / ((many[2] - one[2]) / 60)
            print(f"44.1 kHz input: peak RSS {small:.0f} MiB at {one[2] / 60:.1f} min, "
                  f"{large:.0f} MiB at {many[2] / 60:.1f} min: {slope:.1f} MiB per audio "
                  "minute (target <= 25)")
        if "cli" in cases:
            times = cli_ratio(args.repeat_cli, tmp)
            fastest, median = ratios(times, "cli", "bare")
            print(f"CLI render of the example: {min(times['cli']) * 1e3:.0f} ms, bare import "
                  f"{min(times['bare']) * 1e3:.0f} ms (fastest of {args.repeat_cli}): ratio "
                  f"{fastest:.2f}, median of the rounds' ratios {median:.2f} (target <= 1.5)")
    return 0


def _print_row(case, duration, times, memory) -> None:
    text = f"{case:>6} ({duration / 60:5.1f} min):"
    if times:
        fastest = {name: min(runs) for name, runs in times.items()}
        text += f" floor {fastest['floor']:7.2f} s"
        for name in ("render", "render+save", "save"):
            ratio, median = ratios(times, name, "floor")
            label = "save alone" if name == "save" else name
            text += f"  {label} {fastest[name]:7.2f} s ({ratio:.2f}x; median {median:.2f}x)"
    text += (f"  peak RSS floor {memory['floor']:.0f} MiB, render {memory['render']:.0f} MiB, "
             f"render+save {memory['save']:.0f} MiB")
    print(text, flush=True)


if __name__ == "__main__":
    sys.exit(main())
