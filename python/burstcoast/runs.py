"""Case runs from Python: a flow or swimming case run into an output folder with the solver (the GIL
released, Ctrl-C honoured), and the outputs of a run read back as NumPy arrays."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import threading
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _native
from ._tables import dataframe
from .database import PathLike
from .errors import CaseError, DataError, InvalidInput, OutputError

#: The tables a run folder holds, by kind of run: (series file, summary file).
_LAYOUTS = {
    "swim": ("samples.csv", "summary.json"),
    "flow": ("forces.csv", "summary.json"),
    "tow-sweep": ("glide.csv", "glide_fit.json"),
}


@dataclass
class RunData:
    """What a run wrote: ``kind`` (``flow``, ``swim`` or ``tow-sweep``), ``summary`` (the content
    of summary.json, or glide_fit.json for a tow sweep), ``columns``, one NumPy array per column
    of its series (forces.csv, samples.csv or glide.csv), and ``bouts`` for a closed-loop gait. Column names carry their SI units as the
    files do (``time_s``, ``speed_m_s``, ``b0_fx_N_per_m``, ...); ``comment`` is the series file's
    leading ``#`` line, if any."""

    path: pathlib.Path
    kind: str
    summary: Dict[str, Any]
    columns: Dict[str, np.ndarray]
    comment: Optional[str] = None
    #: A closed-loop gait run's ``bouts.csv`` (one array per column: times s, speeds m/s, energies
    #: J or J/m, cost of transport), or ``None``.
    bouts: Optional[Dict[str, np.ndarray]] = None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def dataframe(self):
        """The series as a pandas DataFrame, one row per sample."""
        return dataframe(self.columns)


def load_run(out: PathLike) -> RunData:
    """The outputs of the run in the folder `out` (``burstcoast run ... --out OUT`` or :func:`run`)."""
    root = pathlib.Path(out)
    for kind, (series_name, summary_name) in _LAYOUTS.items():
        series, summary = root / series_name, root / summary_name
        if series.is_file() and summary.is_file():
            break
    else:
        raise DataError(
            f"{root}: holds no finished run (expected samples.csv, forces.csv or glide.csv with its summary)"
        )
    try:
        summary_data = json.loads(summary.read_text())
    except ValueError as e:
        raise DataError(f"{summary}: not JSON: {e}") from None
    comment, table = _read_series(series)
    bouts = _read_series(root / "bouts.csv")[1] if (root / "bouts.csv").is_file() else None
    return RunData(root, kind, summary_data, table, comment, bouts)


def _read_series(path: pathlib.Path):
    """The `#` comment line and the columns of a CSV series; numeric columns become float arrays."""
    comment = None
    with path.open(newline="") as f:
        lines = [line for line in f]
    body = []
    for line in lines:
        if line.startswith("#"):
            if comment is None:
                comment = line[1:].strip()
            continue
        body.append(line)
    rows = list(csv.reader(body))
    if not rows:
        raise DataError(f"{path}: has no header")
    header, records = rows[0], rows[1:]
    for n, record in enumerate(records, start=2):
        if len(record) != len(header):
            raise DataError(f"{path}: row {n} has {len(record)} fields, the header {len(header)}")
    table: Dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        cells = [r[i] for r in records]
        try:
            table[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
        except ValueError:
            table[name] = np.array(cells, dtype=str)
    return comment, table


def _nulls(value: Any, where: str = "") -> Optional[str]:
    """The dotted name of the first null in a case dictionary, if any (TOML has no null)."""
    if value is None:
        return where or "case"
    if isinstance(value, Mapping):
        for k, v in value.items():
            found = _nulls(v, f"{where}.{k}" if where else str(k))
            if found:
                return found
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = _nulls(v, f"{where}[{i}]")
            if found:
                return found
    return None


def _case_file(case: Mapping[str, Any], out: pathlib.Path) -> pathlib.Path:
    """Writes the case dictionary as `out`/case.toml (refusing a different case already there)."""
    null = _nulls(case)
    if null:
        raise CaseError(f"{null}: None is not allowed; leave the key out for its default")
    tables = json.loads(json.dumps(case, default=os.fspath))
    run_table = tables.get("run")
    glide = run_table.get("glide") if isinstance(run_table, dict) else None
    if isinstance(glide, str) and not os.path.isabs(glide):
        run_table["glide"] = os.path.abspath(glide)
    text = _native.case_toml(json.dumps(tables))
    path = out / "case.toml"
    try:
        if path.exists() and path.read_text() != text:
            raise InvalidInput(
                f"out {out}: its case.toml is another case; choose another directory for this case"
            )
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    except OSError as e:
        raise OutputError(f"{path}: cannot write the case: {e.strerror or e}") from None
    return path


def run(
    case: Union[PathLike, Mapping[str, Any]],
    out: PathLike,
    resume: bool = False,
    stop_after: Optional[int] = None,
    cancel: Optional[threading.Event] = None,
) -> Optional[RunData]:
    """Runs a flow or swimming case (a case file, or a dictionary of its tables as the TOML file would
    hold them, SI units; a relative ``run.glide`` is taken from the working directory and stored as
    an absolute path) into the folder `out`, as ``burstcoast run CASE --out OUT [--resume]`` does,
    and returns its outputs.

    The solver runs with the GIL released. Started from the main thread, Ctrl-C (or any signal
    handler that raises) stops it after the step in progress and the handler's exception
    (``KeyboardInterrupt``) propagates; from another thread, set the `cancel` event (a
    ``threading.Event``) to stop it with :class:`burstcoast.errors.Cancelled`. Either way the last
    checkpoint is kept and ``resume=True`` continues to exactly the files an unbroken run writes.
    `stop_after` stops after that many steps as a killed run would (then ``None`` is returned).
    The run's warnings become ``RuntimeWarning``.
    """
    if stop_after is not None and (
        isinstance(stop_after, bool) or not isinstance(stop_after, int) or not 1 <= stop_after < 2**63
    ):
        raise InvalidInput(f"stop_after: {stop_after!r} must be a positive whole number of steps")
    root = pathlib.Path(out)
    if isinstance(case, Mapping):
        path = _case_file(case, root)
    else:
        path = pathlib.Path(case)
    main = threading.current_thread() is threading.main_thread()
    outcome = json.loads(
        _native.run(os.fspath(path), os.fspath(root), bool(resume), stop_after, main, cancel)
    )
    if outcome["status"] != "finished":
        return None
    return load_run(root)
