"""3D marker trajectories from optical motion capture: C3D, TRC and CSV/TSV, read and written.

Every reader returns a :class:`MarkerTrajectories`: the marker names, the frame rate and the
positions, shape (n_frames, n_markers, 3), **in metres** (the file's unit converted), NaN where
a marker was not seen. A marker at exactly (0, 0, 0) is a gap too (what many systems write for
an occluded marker), as is a C3D sample flagged invalid (negative residual). Gaps are left as
NaN here; :func:`laughsynth.capture.fill_gaps` interpolates the short ones.

Formats (``docs/capture.md`` has examples):

* **C3D** (``.c3d``, read with the ``c3d`` package, the ``capture`` extra): the points of
  ``POINT:LABELS``, the rate ``POINT:RATE``, the unit ``POINT:UNITS`` (``mm`` when empty, as
  the C3D convention has it). Frame k is at k / rate from the file's first frame.
* **TRC** (``.trc``, OpenSim / Motion Analysis): tab-separated; line 1 ``PathFileType ...``,
  lines 2-3 the header keys and values (``DataRate``, ``NumMarkers``, ``Units``), line 4
  ``Frame#``, ``Time`` and the marker names (each followed by two empty cells), line 5 the
  ``X1 Y1 Z1 ...`` labels, then one row per frame. Empty cells are gaps; a row may stop early
  (its last markers missing).
* **CSV/TSV** (``.csv``, ``.tsv``, ``.txt``; comma, tab or semicolon separated, found from the
  header): optional comment lines ``# units: mm`` and ``# fps: 100`` first; then one header line
  whose first one or two columns are ``frame`` (or ``frame#``) and/or ``time`` (or ``time_s``,
  ``t``; seconds), followed by three columns per marker named ``NAME_x, NAME_y, NAME_z`` (the
  separator before the axis may be ``_``, ``.``, ``:`` or a space, the axis in either case:
  ``NAME:X``, ``NAME.y``, ``NAME Z``); one row per frame. Empty cells, ``nan`` and ``NaN`` are
  gaps. The unit is ``# units:`` or the caller's ``units``, else millimetres (what capture
  software exports). With a ``time`` column the rate is the one the stamps keep (or ``# fps:``),
  with only ``frame`` it must be given (``# fps:`` or the caller's ``fps``).

In TRC and CSV files, frames missing from the frame numbers or time stamps (a stamp one or more
steps after the previous one) are gaps too; stamps off the rate's grid by more than a quarter of
a step are refused. Sizes are bounded before anything is allocated (:data:`MAX_MARKERS`,
:data:`MAX_POINT_SAMPLES`, :data:`MAX_TEXT_BYTES`, :data:`MAX_C3D_BYTES`).
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import check_choice, check_number, check_path
from .files import MiB, check_regular_file, read_limited

#: Largest text marker file (TRC, CSV/TSV) read, bytes: an hour of 60 markers at 120 Hz.
MAX_TEXT_BYTES = 512 * MiB
#: Largest C3D file read, bytes.
MAX_C3D_BYTES = 1024 * MiB
#: Most markers a file may hold (facial layouts have 30-100; a C3D header may claim 65535).
MAX_MARKERS = 1000
#: Most marker positions (frames x markers) a file may hold: 100 markers for 83 minutes at
#: 100 Hz; the positions take 24 bytes each in memory.
MAX_POINT_SAMPLES = 50_000_000
#: Frame rates accepted, frames per second (facial capture runs at 60-250).
MIN_CAPTURE_FPS, MAX_CAPTURE_FPS = 1.0, 10_000.0
#: Largest coordinate magnitude accepted, metres (10 km: far beyond any capture volume).
MAX_ABS_METRES = 1e4
#: Longest marker name accepted, characters.
MAX_NAME_CHARS = 128
#: Length units and their size in metres.
UNITS: dict[str, float] = {
    "mm": 1e-3, "millimeter": 1e-3, "millimeters": 1e-3, "millimetre": 1e-3,
    "millimetres": 1e-3, "cm": 1e-2, "centimeter": 1e-2, "centimeters": 1e-2,
    "centimetre": 1e-2, "centimetres": 1e-2, "m": 1.0, "meter": 1.0, "meters": 1.0,
    "metre": 1.0, "metres": 1.0,
}
#: File suffixes :func:`read_markers` reads.
SUFFIXES = (".c3d", ".trc", ".csv", ".tsv", ".txt")

_AXIS_COLUMN = re.compile(r"^(.+?)[ _.:]([xyzXYZ])$")
_TIME_COLUMNS = ("time", "time_s", "t", "time (s)")
_FRAME_COLUMNS = ("frame", "frame#", "frames", "frame_number")


@dataclass(frozen=True)
class MarkerTrajectories:
    """Marker positions over the frames of one capture.

    Attributes
    ----------
    names : tuple of str
        Marker names, in column order.
    fps : float
        Frames per second; frame k is at k / fps seconds from the first frame.
    positions : ndarray, shape (n_frames, n_markers, 3)
        Metres, in the capture's (lab) axes; NaN where a marker was not seen.
    units : str
        The unit the file was written in (converted to metres here).
    source : Path or None
        The file read.
    """

    names: tuple[str, ...]
    fps: float
    positions: np.ndarray
    units: str = "m"
    source: Path | None = None

    @property
    def n_frames(self) -> int:
        return self.positions.shape[0]

    @property
    def duration_s(self) -> float:
        """``n_frames / fps`` seconds."""
        return self.n_frames / self.fps

    def index(self, name: str) -> int:
        """Column of marker ``name`` (exact name)."""
        return self.names.index(name)

    def visible(self) -> np.ndarray:
        """Bool (n_frames, n_markers): where the marker was seen (no coordinate NaN)."""
        return ~np.isnan(self.positions).any(axis=2)


def _unit_scale(text: str, source) -> tuple[str, float]:
    unit = str(text).strip().lower()
    if unit not in UNITS:
        raise InputError(f"unknown length unit {str(text).strip()[:20]!r} (use mm, cm or m)",
                         source)
    return unit, UNITS[unit]


def _valid_names(names, source) -> tuple[str, ...]:
    names = tuple(str(n).strip() for n in names)
    if not names:
        raise InputError("holds no marker", source)
    if len(names) > MAX_MARKERS:
        raise InputError(f"holds {len(names)} markers, more than the {MAX_MARKERS} accepted",
                         source)
    for i, name in enumerate(names):
        if not name:
            raise InputError(f"marker {i + 1} has no name", source)
        if len(name) > MAX_NAME_CHARS or not name.isprintable():
            raise InputError(f"marker {i + 1}: the name {name[:24]!r}... is longer than "
                             f"{MAX_NAME_CHARS} characters or not printable", source)
    seen: dict[str, int] = {}
    for i, name in enumerate(names):
        if name in seen:
            raise InputError(f"marker name {name!r} appears twice (markers {seen[name] + 1} "
                             f"and {i + 1})", source)
        seen[name] = i
    return names


def _refuse_oversize(n_frames: int, n_markers: int, source) -> None:
    if n_frames * n_markers > MAX_POINT_SAMPLES:
        raise InputError(f"{n_frames} frames of {n_markers} markers are more than the "
                         f"{MAX_POINT_SAMPLES} marker positions accepted", source)


def _finish(names, fps, positions: np.ndarray, unit: str, scale: float,
            source) -> MarkerTrajectories:
    """Checked trajectories in metres: zeros and invalid samples as NaN, coordinates bounded."""
    names = _valid_names(names, source)
    fps = check_number(fps, "frame rate", low=MIN_CAPTURE_FPS, high=MAX_CAPTURE_FPS,
                       source=source)
    if positions.shape[0] < 2:
        raise InputError(f"holds {positions.shape[0]} frame(s); a capture needs at least 2",
                         source)
    positions = positions * scale
    with np.errstate(invalid="ignore"):
        if np.any(np.abs(positions) > MAX_ABS_METRES):
            raise InputError(f"a coordinate is over {MAX_ABS_METRES:g} m in magnitude (a wrong "
                             "unit or a corrupt file?)", source)
        gap = np.isnan(positions).any(axis=2) | (positions == 0).all(axis=2)
    positions[gap] = np.nan
    return MarkerTrajectories(names, fps, positions, unit, None if source is None
                              else Path(source))


# -- text files: TRC and CSV/TSV -------------------------------------------------------------

def _text(path: Path, what: str) -> str:
    raw = read_limited(path, what, MAX_TEXT_BYTES)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(f"line {line}: not a UTF-8 text file", path) from None


def _cell_value(cell: str) -> float:
    text = cell.strip()
    if not text:
        return math.nan
    try:
        return float(text)  # also 'nan' and 'NaN', the gaps some tools write
    except ValueError:
        return float(text.strip('"'))


def _row_values(cells: list[str], width: int, line_no: int, path) -> list[float]:
    """``width`` numbers from ``cells`` (missing trailing cells and empty cells are NaN)."""
    if len(cells) > width:
        if any(c.strip() for c in cells[width:]):
            raise InputError(f"line {line_no}: {len(cells)} cells, the header names {width}",
                             path)
        cells = cells[:width]
    try:
        values = [_cell_value(c) for c in cells]
    except ValueError:
        bad = next(c.strip() for c in cells if not _is_number(c.strip().strip('"') or "0"))
        raise InputError(f"line {line_no}: {bad[:24]!r} is not a number", path) from None
    if any(math.isinf(v) for v in values):
        raise InputError(f"line {line_no}: a value is infinite", path)
    return values + [math.nan] * (width - len(values))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _frame_grid(frames, times, fps, path) -> tuple[np.ndarray, float]:
    """Row -> frame index (from frame numbers, else time stamps) and the frame rate.

    ``frames``/``times``: one value per row (NaN where the file gives none) or None.
    """
    n = len(frames if frames is not None else times)
    if frames is not None and not np.isnan(frames).any():
        if np.any(frames != np.round(frames)):
            raise InputError("frame numbers must be whole numbers", path)
        index = frames - frames[0]
        if fps is None:
            if times is None or np.isnan(times).any():
                raise InputError("give the frame rate (a '# fps: N' line, or the capture "
                                 "frame rate option): the file has frame numbers only", path)
            fps = _rate_from_times(times, index, path)
    elif times is not None and not np.isnan(times).any():
        shifted = times - times[0]
        steps = np.diff(shifted)
        if np.any(steps <= 0):
            row = int(np.flatnonzero(steps <= 0)[0]) + 2
            raise InputError(f"data row {row}: time stamps must increase", path)
        if fps is None:
            step = float(np.median(steps))
            if not step >= 1.0 / MAX_CAPTURE_FPS:
                raise InputError(f"time stamps {step:.3g} s apart: more than "
                                 f"{MAX_CAPTURE_FPS:g} frames per second", path)
            fps = 1.0 / step
        index = np.round(shifted * fps)
        off = np.abs(shifted * fps - index)
        if np.any(off > 0.25):
            row = int(np.argmax(off > 0.25)) + 1
            raise InputError(f"data row {row}: time {times[row - 1]!r} s is off the "
                             f"{fps:g} Hz grid of frames", path)
    else:
        raise InputError("every row needs its frame number or time stamp", path)
    if n and np.any(np.diff(index) <= 0):
        row = int(np.flatnonzero(np.diff(index) <= 0)[0]) + 2
        raise InputError(f"data row {row}: frames must increase", path)
    if not index[-1] < MAX_POINT_SAMPLES:  # (also NaN and inf) before any allocation
        raise InputError(f"the frame numbers or time stamps span {index[-1]:.4g} frames, more "
                         f"than the {MAX_POINT_SAMPLES} accepted", path)
    return index.astype(np.int64), float(fps)


def _rate_from_times(times, index, path) -> float:
    if index[-1] <= 0:
        raise InputError("cannot tell the frame rate from one frame's time", path)
    return float(index[-1] / (times[-1] - times[0])) if times[-1] > times[0] else math.inf


def _grid_positions(rows: list[np.ndarray], index: np.ndarray, n_markers: int,
                    path) -> np.ndarray:
    n_frames = int(index[-1]) + 1 if index.size else 0
    _refuse_oversize(n_frames, n_markers, path)
    positions = np.full((n_frames, n_markers, 3), np.nan)
    if rows:
        positions[index] = np.array(rows, dtype=float).reshape(len(rows), n_markers, 3)
    return positions


def _csv_header(text_lines: list[str], path):
    """Comment options, the header line's number and cells, and the delimiter."""
    options: dict[str, str] = {}
    for number, line in enumerate(text_lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            key, _, value = stripped.lstrip("#").partition(":")
            if key.strip().lower() in ("units", "fps") and value.strip():
                options[key.strip().lower()] = value.strip()
            continue
        delimiter = max(("\t", ",", ";"), key=line.count)
        if line.count(delimiter) == 0:
            raise InputError(f"line {number}: a header of comma, tab or semicolon separated "
                             "columns expected", path)
        cells = next(csv.reader([line], delimiter=delimiter))
        return options, number, cells, delimiter
    raise InputError("no header line", path)


def _csv_columns(cells: list[str], number: int, path):
    """The frame/time columns and the marker names of a CSV header."""
    lowered = [c.strip().lower() for c in cells]
    lead = 0
    frame_col = time_col = None
    while lead < min(2, len(lowered)) and lowered[lead] in _TIME_COLUMNS + _FRAME_COLUMNS:
        if lowered[lead] in _FRAME_COLUMNS:
            frame_col = lead
        else:
            time_col = lead
        lead += 1
    if lead == 0:
        raise InputError(f"line {number}: the first column must be 'frame' or 'time', not "
                         f"{cells[0].strip()[:24]!r}", path)
    markers = cells[lead:]
    if not markers or len(markers) % 3:
        raise InputError(f"line {number}: {len(markers)} coordinate columns; three per marker "
                         "(NAME_x, NAME_y, NAME_z) expected", path)
    names = []
    for k in range(0, len(markers), 3):
        parts = [_AXIS_COLUMN.match(c.strip()) for c in markers[k:k + 3]]
        ok = all(parts) and len({p.group(1) for p in parts}) == 1 and \
            "".join(p.group(2).lower() for p in parts) == "xyz"
        if not ok:
            shown = ", ".join(c.strip()[:24] for c in markers[k:k + 3])
            raise InputError(f"line {number}: columns {lead + k + 1}-{lead + k + 3} ({shown}) "
                             "are not NAME_x, NAME_y, NAME_z of one marker", path)
        names.append(parts[0].group(1).strip())
    return frame_col, time_col, lead, names


def read_marker_table(path, *, units: str | None = None,
                      fps: float | None = None) -> MarkerTrajectories:
    """Read a CSV/TSV marker table (the layout is in the module docstring).

    Parameters
    ----------
    path : path-like
    units : {"mm", "cm", "m"}, optional
        The file's length unit when it has no ``# units:`` line (default millimetres).
    fps : float, optional
        The frame rate (frames per second) when the file has no ``# fps:`` line; needed when
        it has frame numbers but no time stamps.
    """
    path = check_path(path, "marker file path")
    lines = _text(path, "marker table").splitlines()
    options, number, cells, delimiter = _csv_header(lines, path)
    frame_col, time_col, lead, names = _csv_columns(cells, number, path)
    unit, scale = _unit_scale(options.get("units", units or "mm"), path)
    rate = fps if fps is not None else options.get("fps")
    if isinstance(rate, str):
        if not _is_number(rate):
            raise InputError(f"'# fps: {rate[:20]}' is not a number", path)
        rate = float(rate)
    if rate is not None:
        rate = check_number(rate, "frame rate", low=MIN_CAPTURE_FPS, high=MAX_CAPTURE_FPS,
                            source=path)
    width = lead + 3 * len(names)
    _valid_names(names, path)
    rows, frames, times = [], [], []
    for line_no in range(number + 1, len(lines) + 1):
        line = lines[line_no - 1]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        values = _row_values(line.split(delimiter), width, line_no, path)
        rows.append(values[lead:])
        frames.append(values[frame_col] if frame_col is not None else np.nan)
        times.append(values[time_col] if time_col is not None else np.nan)
        _refuse_oversize(len(rows), len(names), path)
    if len(rows) < 2:
        raise InputError(f"holds {len(rows)} data row(s); a capture needs at least 2", path)
    index, rate = _frame_grid(np.array(frames) if frame_col is not None else None,
                              np.array(times) if time_col is not None else None, rate, path)
    positions = _grid_positions(rows, index, len(names), path)
    return _finish(names, rate, positions, unit, scale, path)


def _trc_header(lines: list[str], path):
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise InputError("line 1: a TRC file starts with 'PathFileType'", path)
    keys = [k.strip().lower() for k in lines[1].split("\t")]
    values = [v.strip() for v in lines[2].split("\t")]
    header = dict(zip(keys, values))
    rate_text = header.get("datarate") or header.get("camerarate")
    if rate_text is None or not _is_number(rate_text):
        raise InputError("line 3: no numeric DataRate", path)
    unit, scale = _unit_scale(header.get("units", ""), path)
    names = [c.strip() for c in lines[3].split("\t")[2:] if c.strip()]
    declared = header.get("nummarkers")
    if declared is not None and re.fullmatch("[0-9]{1,9}", declared) and \
            int(declared) != len(names):
        raise InputError(f"line 4: {len(names)} marker names, the header's NumMarkers is "
                         f"{declared}", path)
    return float(rate_text), unit, scale, names


def read_trc(path) -> MarkerTrajectories:
    """Read a TRC marker file (OpenSim / Motion Analysis; the layout is in the module
    docstring)."""
    path = check_path(path, "marker file path")
    lines = _text(path, "TRC file").splitlines()
    rate, unit, scale, names = _trc_header(lines, path)
    rate = check_number(rate, "TRC DataRate", low=MIN_CAPTURE_FPS, high=MAX_CAPTURE_FPS,
                        source=path)
    _valid_names(names, path)
    width = 2 + 3 * len(names)
    rows, frames, times = [], [], []
    for line_no in range(6, len(lines) + 1):
        line = lines[line_no - 1]
        if not line.strip():
            continue
        cells = line.split("\t") if "\t" in line else line.split()
        values = _row_values(cells, width, line_no, path)
        rows.append(values[2:])
        frames.append(values[0])
        times.append(values[1])
        _refuse_oversize(len(rows), len(names), path)
    if len(rows) < 2:
        raise InputError(f"holds {len(rows)} data row(s); a capture needs at least 2", path)
    frames_arr, times_arr = np.array(frames), np.array(times)
    index, rate = _frame_grid(None if np.isnan(frames_arr).any() else frames_arr,
                              times_arr, rate, path)
    positions = _grid_positions(rows, index, len(names), path)
    return _finish(names, rate, positions, unit, scale, path)


# -- C3D ---------------------------------------------------------------------------------------

def _c3d_module(path):
    try:
        import c3d
    except ImportError:  # pragma: no cover - optional dependency
        raise InputError("reading C3D needs the c3d package: pip install "
                         "'laughsynth[capture]'", path) from None
    return c3d


def _c3d_frames(reader, path, size: int) -> np.ndarray:
    """Every frame's points (n_frames, n_points, 4: x, y, z, residual), after the header's
    frame size and count are checked against the file and the limits."""
    n_points = int(reader.point_used)
    word = 4 if reader.point_scale < 0 else 2  # a negative scale marks float data
    analog = int(reader.analog_used) * int(reader.analog_per_frame) if reader.analog_used else 0
    frame_bytes = word * (4 * n_points + analog)  # Python ints: uint16 products wrap
    if frame_bytes > size:
        raise InputError(f"the C3D header describes frames of {frame_bytes} bytes, more than "
                         f"the file's {size}", path)
    n_frames = int(reader.last_frame) - int(reader.first_frame) + 1
    if n_frames < 1:
        raise InputError(f"the C3D header gives frames {int(reader.first_frame)} to "
                         f"{int(reader.last_frame)}", path)
    _refuse_oversize(min(n_frames, size // max(frame_bytes, 1)), n_points, path)
    frames = [points[:, :4].copy() for _, points, _ in reader.read_frames(copy=False)]
    if not frames:
        raise InputError("the C3D file holds no frame", path)
    return np.stack(frames)


def read_c3d_markers(path) -> MarkerTrajectories:
    """Read every labelled point of a C3D file (the ``c3d`` package; see the module docstring).

    Raises
    ------
    InputError
        The file is missing, larger than :data:`MAX_C3D_BYTES`, not a C3D file, corrupt,
        or its header claims more than the file holds or the limits allow.
    """
    path = check_path(path, "marker file path")
    c3d = _c3d_module(path)
    size = check_regular_file(path, "C3D file", MAX_C3D_BYTES)
    try:
        with open(path, "rb") as handle, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the c3d package warns about absent analog data
            reader = c3d.Reader(handle)
            n_points = int(reader.point_used)
            if not 1 <= n_points <= MAX_MARKERS:
                raise InputError(f"the C3D file holds {n_points} points (1 to {MAX_MARKERS} "
                                 "accepted)", path)
            labels = [str(label).strip() for label in reader.point_labels][:n_points]
            labels += [""] * (n_points - len(labels))
            names = [label or f"point{i + 1}" for i, label in enumerate(labels)]
            rate = float(reader.point_rate)
            units_param = reader.get("POINT:UNITS")
            units = units_param.string_value.strip() if units_param is not None else ""
            data = _c3d_frames(reader, path, size)
    except InputError:
        raise
    except Exception as exc:  # the c3d package raises assorted types on a corrupt file
        reason = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise InputError(f"cannot read C3D: {reason}", path) from None
    if not math.isfinite(rate):
        raise InputError("the C3D point rate is not a number", path)
    unit, scale = _unit_scale(units or "mm", path)
    positions = data[:, :, :3].astype(float)
    with np.errstate(invalid="ignore"):
        positions[~(data[:, :, 3] >= 0)] = np.nan
    return _finish(names, rate, positions, unit, scale, path)


def read_markers(path, *, units: str | None = None,
                 fps: float | None = None) -> MarkerTrajectories:
    """Read marker trajectories from a ``.c3d``, ``.trc`` or ``.csv``/``.tsv``/``.txt`` file.

    ``units`` and ``fps`` apply to CSV/TSV tables only (see :func:`read_marker_table`); C3D and
    TRC files state their own.

    Raises
    ------
    InputError
        One line naming the file and the problem.
    """
    path = check_path(path, "marker file path")
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(f"not a marker file (expected {', '.join(SUFFIXES)})", path)
    if suffix in (".c3d", ".trc"):
        if units is not None or fps is not None:
            raise InputError(f"a {suffix} file states its own unit and frame rate (the units "
                             "and frame rate options are for CSV/TSV tables)", path)
        return read_c3d_markers(path) if suffix == ".c3d" else read_trc(path)
    if units is not None:
        check_choice(units, "units", ("mm", "cm", "m"))
    return read_marker_table(path, units=units, fps=fps)


# -- writers (the synthetic captures; also a way to export a cleaned capture) ------------------

def _in_unit(trajectories: MarkerTrajectories, unit: str) -> np.ndarray:
    return trajectories.positions / UNITS[unit]


def format_trc(trajectories: MarkerTrajectories, name: str = "capture.trc",
               unit: str = "mm") -> str:
    """The text of a TRC file (tabs, gaps as empty cells, coordinates to 1e-4 of ``unit``)."""
    values = _in_unit(trajectories, unit)
    n_frames, n_markers = values.shape[:2]
    fps = f"{trajectories.fps:.6g}"
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{name}",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
             "OrigDataStartFrame\tOrigNumFrames",
             f"{fps}\t{fps}\t{n_frames}\t{n_markers}\t{unit}\t{fps}\t1\t{n_frames}",
             "Frame#\tTime\t" + "\t".join(f"{m}\t\t" for m in trajectories.names),
             "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, n_markers + 1)),
             ""]
    for k in range(n_frames):
        cells = ["" if math.isnan(v) else f"{v:.4f}" for v in values[k].ravel()]
        lines.append("\t".join([str(k + 1), f"{k / trajectories.fps:.6f}", *cells]))
    return "\n".join(lines) + "\n"


def format_marker_table(trajectories: MarkerTrajectories, delimiter: str = ",",
                        unit: str = "mm") -> str:
    """The text of a CSV/TSV marker table: ``# units``/``# fps`` lines, ``frame,time`` and
    ``NAME_x,NAME_y,NAME_z`` columns, gaps as empty cells."""
    values = _in_unit(trajectories, unit)
    header = ["frame", "time", *(f"{m}_{a}" for m in trajectories.names for a in "xyz")]
    lines = [f"# units: {unit}", f"# fps: {trajectories.fps:.6g}", delimiter.join(header)]
    for k in range(values.shape[0]):
        cells = ["" if math.isnan(v) else f"{v:.4f}" for v in values[k].ravel()]
        lines.append(delimiter.join([str(k), f"{k / trajectories.fps:.6f}", *cells]))
    return "\n".join(lines) + "\n"


def write_c3d_markers(path, trajectories: MarkerTrajectories, unit: str = "mm") -> None:
    """Write a C3D file of float points (gaps flagged invalid), ``POINT:UNITS`` = ``unit``."""
    path = check_path(path, "output path")
    c3d = _c3d_module(path)
    values = _in_unit(trajectories, unit).astype(np.float32)
    writer = c3d.Writer(point_rate=float(trajectories.fps), analog_rate=0.0, point_scale=-1.0,
                        point_units=f"{unit:<4}")
    writer.set_point_labels(list(trajectories.names))
    no_analog = np.zeros((0, 0), np.float32)
    frames = []
    for k in range(values.shape[0]):
        points = np.zeros((values.shape[1], 5), np.float32)
        gap = np.isnan(values[k]).any(axis=1)
        points[:, :3] = np.where(gap[:, None], 0.0, values[k])
        points[gap, 3] = -1.0  # the C3D "invalid" residual
        frames.append((points, no_analog))
    writer.add_frames(frames)
    with open(path, "wb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer.write(handle)


def write_markers(path, trajectories: MarkerTrajectories, unit: str = "mm") -> Path:
    """Write ``trajectories`` as C3D, TRC, CSV or TSV by the suffix of ``path``."""
    path = check_path(path, "output path")
    suffix = path.suffix.lower()
    check_choice(unit, "unit", ("mm", "cm", "m"))
    if suffix == ".c3d":
        write_c3d_markers(path, trajectories, unit)
    elif suffix == ".trc":
        path.write_text(format_trc(trajectories, path.name, unit), encoding="utf-8",
                        newline="\n")
    elif suffix in (".csv", ".tsv"):
        text = format_marker_table(trajectories, "\t" if suffix == ".tsv" else ",", unit)
        path.write_text(text, encoding="utf-8", newline="\n")
    else:
        raise InputError("marker files are written as .c3d, .trc, .csv or .tsv", path)
    return path
