"""Reading SUMO FCD (floating car data) output into a pandas DataFrame.

SUMO writes FCD as XML, or as CSV / Parquet when the output file name ends in .csv / .parquet.
XML is parsed with sumolib (``parse_fast_nested``), CSV and Parquet with pandas; all three give
the same columns:

    time, id, x, y, angle, speed, pos, lane (SUMO lane id), lane_index, acceleration (if recorded)

A file that is cut short or malformed raises one :class:`FcdError` naming the file and where it
broke; a frame is never returned half-read as if whole.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import sumolib

from highway_sumo.errors import HighwaySumoError

# in the order SUMO writes them: sumolib matches them in order
XML_ATTRIBUTES = ["id", "x", "y", "angle", "type", "speed", "pos", "lane", "slope", "acceleration", "accelerationLat",
                  "CO2", "fuel"]
COLUMNS = ["time", "id", "x", "y", "angle", "speed", "pos", "lane", "lane_index", "acceleration"]
EMISSIONS = ["CO2", "fuel"]  # mg/s per car, in an FCD written with sumo.fcd_emissions (SUMO's emissions device)
_TABLE_NAMES = {  # SUMO's CSV / Parquet column names
    "timestep_time": "time", "vehicle_id": "id", "vehicle_x": "x", "vehicle_y": "y", "vehicle_angle": "angle",
    "vehicle_speed": "speed", "vehicle_pos": "pos", "vehicle_lane": "lane", "vehicle_acceleration": "acceleration",
    "vehicle_fuel": "fuel", "vehicle_CO2": "CO2",
}


def per_km(samples: pd.DataFrame, quantity: str = "fuel") -> float:
    """``quantity`` (fuel or CO2, mg/s a car) per kilometre driven over the FCD ``samples``, in g/km: summed
    over the samples and divided by the distance they drove (mg/s over m/s: mg/m, g/km). NaN where the FCD
    has no such column (written without ``sumo.fcd_emissions``) or nothing moved."""
    if quantity not in samples.columns:
        return float("nan")
    moved = float(samples["speed"].sum())
    return float(samples[quantity].sum()) / moved if moved > 0 else float("nan")


class FcdError(HighwaySumoError):
    """An FCD file is missing, cut short, malformed, or lacks a vehicle it must hold."""


def _lane_index(lanes: pd.Series) -> pd.Series:
    index = lanes.str.rsplit("_", n=1).str[-1]
    return pd.to_numeric(index, errors="coerce").astype("Int64")


def _tail(path: Path, size: int) -> bytes:
    """The last ``size`` bytes of the file (all of it if shorter)."""
    with open(path, "rb") as f:
        f.seek(max(0, path.stat().st_size - size))
        return f.read()


def _check_xml_whole(path: Path, rows: int) -> None:
    """The XML must end with its closing tag and hold as many vehicle elements as were parsed."""
    tail = _tail(path, 256).decode("utf8", errors="replace").rstrip()
    if not tail.endswith("</fcd-export>"):
        raise FcdError(f"{path}: truncated: the file does not end with </fcd-export> "
                       f"(it ends with {tail[-60:]!r})")
    count = _count_occurrences(path, b"<vehicle ")
    if count != rows:
        bad = _first_unparsed_vehicle_line(path)
        raise FcdError(f"{path}: malformed vehicle element at line {bad}: parsed {rows} of {count} vehicle elements")


def _count_occurrences(path: Path, pattern: bytes) -> int:
    """Occurrences of ``pattern`` in the file, read in blocks (a match may straddle two blocks)."""
    count, carry = 0, b""
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 22), b""):
            data = carry + block
            count += data.count(pattern)
            carry = data[-(len(pattern) - 1):]  # too short to hold a whole match: none is counted twice
    return count


def _first_unparsed_vehicle_line(path: Path) -> int | None:
    num = r'"-?[0-9.]+(e[-+]?[0-9]+)?"'
    pattern = re.compile(rf'<vehicle id="[^"]*" x={num} y={num} angle={num} type="[^"]*" speed={num}')
    with open(path, encoding="utf8", errors="replace") as f:
        for number, line in enumerate(f, start=1):
            if "<vehicle " in line and not pattern.search(line):
                return number
    return None


def _check_root_element(path: Path) -> None:
    """An FCD XML starts with <fcd-export>: anything else (binary data, another SUMO file) is named."""
    with open(path, "rb") as f:
        head = f.read(4096)
    try:
        text = head.decode("utf8")
    except UnicodeDecodeError as err:
        if err.start < len(head) - 4:  # not merely a character cut at the end of the block
            raise FcdError(f"{path}: not an FCD file: it is not XML text (binary data at byte {err.start})") from None
        text = head[:err.start].decode("utf8")
    root = re.search(r"<([A-Za-z_][\w.-]*)", re.sub(r"<\?.*?\?>|<!--.*?-->", "", text, flags=re.S))
    if root is None or root.group(1) != "fcd-export":
        found = f"<{root.group(1)}>" if root else "no XML element"
        raise FcdError(f"{path}: not an FCD file: its root element is {found}, not <fcd-export>")


def _read_xml(path: Path) -> pd.DataFrame:
    _check_root_element(path)
    records = sumolib.xml.parse_fast_nested(str(path), "timestep", ["time"], "vehicle", XML_ATTRIBUTES,
                                            optional=True)
    times, cols = [], {a: [] for a in XML_ATTRIBUTES}
    try:
        for step, vehicle in records:
            times.append(step.time)
            for a in XML_ATTRIBUTES:
                cols[a].append(getattr(vehicle, a))
    except UnicodeDecodeError as err:
        raise FcdError(f"{path}: not an FCD file: not UTF-8 text past byte {err.start} of a block") from None
    _check_xml_whole(path, len(times))
    frame = pd.DataFrame({"time": times, **cols})
    numeric = ["time", "x", "y", "angle", "speed", "pos", "acceleration", *EMISSIONS]
    try:
        frame[numeric] = frame[numeric].apply(pd.to_numeric)
    except (ValueError, TypeError) as err:
        raise FcdError(f"{path}: malformed vehicle element at line {_first_unparsed_vehicle_line(path)}: "
                       f"a numeric attribute does not parse ({err})") from None
    required = ["time", "x", "y", "speed", "pos"]
    if frame[required].isna().any().any():  # x="" reads as NaN, like x="nan"
        raise FcdError(f"{path}: malformed vehicle element at line {_first_unparsed_vehicle_line(path)}: "
                       f"an attribute of {required} is empty or not a number")
    return frame


def looks_whole(path: Path) -> bool:
    """Whether SUMO finished writing the FCD file at ``path`` (cheap: its last bytes): XML ends with its
    closing tag, Parquet with its footer magic, CSV with a line break. A full disk or a kill cuts it."""
    try:
        tail = _tail(path, 64)
    except OSError:
        return False
    if path.suffix == ".parquet":
        return tail.endswith(b"PAR1")
    if path.suffix == ".csv":
        return tail.endswith(b"\n")
    return tail.rstrip().endswith(b"</fcd-export>")


def _read_table(path: Path) -> pd.DataFrame:
    try:
        if path.suffix == ".parquet":
            frame = pd.read_parquet(path)
        else:
            frame = pd.read_csv(path, sep=";")
    except Exception as err:  # pyarrow and the CSV parser raise many types for a damaged file
        raise FcdError(f"{path}: not a readable FCD table: {err}") from None
    if path.suffix == ".csv" and _tail(path, 1) not in (b"\n", b""):
        raise FcdError(f"{path}: looks cut mid-row: it does not end with a line break, as SUMO's rows do")
    missing = [c for c in ("timestep_time", "vehicle_id", "vehicle_x", "vehicle_pos") if c not in frame.columns]
    if missing:
        raise FcdError(f"{path}: not an FCD table: columns {missing} are missing")
    frame = frame.rename(columns=_TABLE_NAMES)
    frame = frame.dropna(subset=["id"])  # SUMO writes a row without vehicle for empty time steps
    numeric = [c for c in ("time", "x", "y", "speed", "pos") if c in frame.columns]
    values = frame[numeric].apply(pd.to_numeric, errors="coerce")
    bad = values.isna().any(axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        line = int(frame.index[row]) + 2  # the header is line 1
        last = " (the last row: the file looks cut mid-row)" if row == len(frame) - 1 else ""
        raise FcdError(f"{path}: line {line}: a number is missing or does not parse in {numeric}{last}")
    frame[numeric] = values
    _check_last_step_whole(path, frame)
    return frame


def _check_last_step_whole(path: Path, frame: pd.DataFrame) -> None:
    """A table has no closing tag: a file cut between rows shows as a last time step that lists
    only some of the vehicles of the step before."""
    times = np.unique(frame["time"].to_numpy())
    if len(times) < 2:
        return
    before = set(frame.loc[frame["time"] == times[-2], "id"])
    last = set(frame.loc[frame["time"] == times[-1], "id"])
    if not before <= last:
        raise FcdError(f"{path}: looks cut: its last time step ({times[-1]:g} s) lists {len(last)} of the "
                       f"{len(before)} vehicles of the step before")


def _check_regular_steps(path: Path, time: np.ndarray) -> None:
    """SUMO writes every step: a jump in time (a splice, an edit) would make a long episode of a short one."""
    steps = np.diff(np.unique(time))
    if len(steps) < 2:
        return
    period = float(np.median(steps))
    k = int(np.argmax(steps))
    if steps[k] > 1.5 * period + 1e-9:
        at = float(np.unique(time)[k])
        raise FcdError(f"{path}: time jumps from {at:g} s to {at + steps[k]:g} s; the steps are {period:g} s apart "
                       "elsewhere")


def read_fcd(path: str | Path, require: str | None = None) -> pd.DataFrame:
    """The FCD file at ``path`` as a DataFrame (see the module doc); ``require``: a vehicle id it must hold."""
    path = Path(path)
    if not path.exists():
        raise FcdError(f"{path}: no such FCD file")
    if path.is_dir():
        raise FcdError(f"{path}: is a folder, not an FCD file")
    frame = _read_table(path) if path.suffix in (".csv", ".parquet") else _read_xml(path)
    if frame.empty:
        raise FcdError(f"{path}: holds no vehicle")
    back = np.flatnonzero(np.diff(frame["time"].to_numpy(dtype=float)) < 0)
    if back.size:  # SUMO writes time steps in order: two files spliced together, or an edit
        k = int(back[0])
        raise FcdError(f"{path}: time goes back from {frame['time'].iloc[k]:g} s to {frame['time'].iloc[k + 1]:g} s "
                       f"(vehicle row {k + 2}): not one recorded episode")
    frame["lane_index"] = _lane_index(frame["lane"].astype(str))
    if "acceleration" not in frame.columns:
        frame["acceleration"] = np.nan
    emissions = [c for c in EMISSIONS if c in frame.columns and frame[c].notna().any()]
    frame = frame[COLUMNS + emissions].astype({"time": float, "x": float, "y": float, "speed": float, "pos": float,
                                               **dict.fromkeys(emissions, float)})
    if require is not None and not (frame["id"] == require).any():
        raise FcdError(f"{path}: no vehicle '{require}' in it")
    _check_regular_steps(path, frame["time"].to_numpy())
    return frame.sort_values(["time", "id"], kind="stable").reset_index(drop=True)
