"""The indirect method from Python: optimal burst-and-coast and continuous gaits, one assembled gait,
the optimal cruising speed, the Fig. 5 fits and the HTML report.

Every result keeps ``data``, the very object the command line prints with ``--json`` (speeds in
L/s, frequencies in Hz, amplitudes in L, durations in s, ``delta`` in %, costs of transport
dimensionless), and adds NumPy columns of it.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, Optional, Sequence, Union

import numpy as np

from . import _native
from ._tables import columns, dataframe
from .database import Database, PathLike
from .errors import InvalidInput

#: The optimisers: ``scan`` (the paper's exhaustive grid) and ``fast`` (grid plus Nelder-Mead).
METHODS = ("scan", "fast")

DatabaseLike = Union[Database, PathLike]


def _database(db: DatabaseLike) -> Database:
    if isinstance(db, Database):
        return db
    if os.fspath(db) == "paper":
        return Database.paper()
    return Database.load(db)


def _number(name: str, value: Any) -> float:
    """`value` as a finite float, or InvalidInput naming `name`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInput(f"{name}: {value!r} is not allowed; expected a finite number")
    return float(value)


def _speeds(speeds: Union[float, Iterable[float]]) -> list:
    """Target speeds (L/s) as floats; the library refuses an empty list and non-positive speeds."""
    if isinstance(speeds, (int, float)):
        speeds = [speeds]
    return [_number("speeds", s) for s in speeds]


def _options(options: Dict[str, Any]) -> str:
    """The metabolic and limit options as the native module's JSON; ``basal`` may be a power (W) or
    the name of a resting-rate law."""
    given: Dict[str, Any] = {}
    for name, value in options.items():
        if value is None:
            continue
        if name == "basal" and isinstance(value, str):
            given[name] = value
        elif name == "basal":
            given[name] = repr(_number(name, value))
        else:
            given[name] = _number(name, value)
    return json.dumps(given)


def _warn(notes: str) -> None:
    """The command's notes other than the count of files written, as RuntimeWarnings."""
    for line in notes.splitlines():
        if line and not line.startswith("wrote "):
            warnings.warn(line, RuntimeWarning, stacklevel=3)


@dataclass
class Optimization:
    """The optimal gaits at each target speed (``gait optimize``).

    ``target`` is in L/s; ``burst_coast``, ``continuous`` and ``worst`` hold one array per numeric
    field of those gaits (f Hz, A L, upper and lower L/s, t_burst and t_coast s, delta %, cot 1, and
    the metabolic costs when a cost model was given). ``note`` says what was searched and which
    limits applied; the flags of each optimum are in ``data``.
    """

    data: Dict[str, Any]
    note: str
    target: np.ndarray = field(init=False)
    burst_coast: Dict[str, np.ndarray] = field(init=False)
    continuous: Dict[str, np.ndarray] = field(init=False)
    worst: Dict[str, np.ndarray] = field(init=False)

    def __post_init__(self) -> None:
        speeds = self.data["speeds"]
        self.target = np.array([s["target"] for s in speeds], dtype=float)
        self.burst_coast = columns(s["burst_coast"] for s in speeds)
        self.continuous = columns(s["continuous"] for s in speeds)
        self.worst = columns(s["worst"] for s in speeds)

    def __repr__(self) -> str:
        return (
            f"Optimization(database={self.data['database']!r}, target={self.target.tolist()} L/s, "
            f"burst_coast cot={self.burst_coast['cot'].round(5).tolist()}, "
            f"continuous cot={self.continuous['cot'].round(5).tolist()})"
        )

    def dataframe(self):
        """One row per target speed: ``target``, then ``bc_*``, ``cont_*`` and ``worst_*`` columns."""
        table: Dict[str, Any] = {"target": self.target}
        for prefix, part in (("bc", self.burst_coast), ("cont", self.continuous), ("worst", self.worst)):
            table.update({f"{prefix}_{k}": v for k, v in part.items()})
        return dataframe(table)


def optimize(
    db: DatabaseLike,
    speeds: Union[float, Sequence[float]],
    method: str = "scan",
    *,
    basal: Union[None, float, str] = None,
    temperature: Optional[float] = None,
    depth: Optional[float] = None,
    muscle_efficiency: Optional[float] = None,
    coast_factor: Optional[float] = None,
    min_frequency: Optional[float] = None,
    max_frequency: Optional[float] = None,
    min_amplitude: Optional[float] = None,
    max_amplitude: Optional[float] = None,
    max_power: Optional[float] = None,
    min_burst: Optional[float] = None,
    min_coast: Optional[float] = None,
    max_acceleration: Optional[float] = None,
) -> Optimization:
    """The most economical burst-and-coast gait, the optimal continuous gait and the worst
    burst-and-coast gait at each mean speed in `speeds` (L/s), by `method` ("scan" or "fast").

    The keyword options are those of ``burstcoast gait optimize``: the metabolic cost (``basal`` a
    power in W or ``"clarke-johnston"`` with ``temperature`` in deg C; ``depth`` m for 2D databases;
    ``muscle_efficiency`` in (0, 1]; ``coast_factor``) and the actuator limits (frequencies Hz,
    amplitudes L, ``max_power`` W or W/m, ``min_burst``/``min_coast`` s, ``max_acceleration``
    L/s^2). Without them the cost is the paper's mechanical cost of transport.
    """
    options = dict(locals())
    for name in ("db", "speeds", "method"):
        del options[name]
    text, note = _native.optimize(_database(db)._native, _speeds(speeds), method, _options(options))
    return Optimization(json.loads(text), note)


@dataclass
class Continuous:
    """The optimal continuous gait (paper Eq. 12) at each target speed (``gait continuous``):
    ``target`` L/s, ``f`` Hz, ``A`` L, ``cot`` 1."""

    data: Dict[str, Any]
    target: np.ndarray = field(init=False)
    f: np.ndarray = field(init=False)
    A: np.ndarray = field(init=False)
    cot: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        speeds = self.data["speeds"]
        self.target = np.array([s["target"] for s in speeds], dtype=float)
        gaits = columns(s["continuous"] for s in speeds)
        self.f, self.A, self.cot = gaits["f"], gaits["A"], gaits["cot"]

    def __repr__(self) -> str:
        return (
            f"Continuous(database={self.data['database']!r}, target={self.target.tolist()} L/s, "
            f"f={self.f.round(3).tolist()} Hz, A={self.A.round(4).tolist()} L, cot={self.cot.round(5).tolist()})"
        )

    def dataframe(self):
        """One row per target speed: target, f, A, cot."""
        return dataframe({"target": self.target, "f": self.f, "A": self.A, "cot": self.cot})


def continuous(db: DatabaseLike, speeds: Union[float, Sequence[float]]) -> Continuous:
    """The optimal continuous gait at each mean speed in `speeds` (L/s), in the paper's search box."""
    return Continuous(json.loads(_native.continuous(_database(db)._native, _speeds(speeds))))


@dataclass
class AssembledGait:
    """One burst-and-coast gait assembled from the database (``gait assemble``).

    ``summary`` is what ``gait assemble --json`` prints (f Hz, A L, upper/lower L/s, t_burst/t_coast
    s, delta %, cot 1, mean_speed L/s, distance_per_cycle L, energy_per_cycle J or J/m); ``series``
    holds three cycles: time (s), velocity (L/s), distance (L), power (W; 2D: W/m) and bursting
    (bool).
    """

    summary: Dict[str, Any]
    series: Dict[str, np.ndarray]

    def dataframe(self):
        """The time series, one row per sample."""
        return dataframe(self.series)


def assemble(
    db: DatabaseLike, f: float, A: float, upper: float, lower: float
) -> AssembledGait:
    """The gait that bursts at frequency `f` (Hz) and amplitude `A` (L) from speed `lower` up to
    `upper` (L/s) and coasts back down (paper Eqs. 9-11)."""
    values = [_number(n, v) for n, v in (("f", f), ("A", A), ("upper", upper), ("lower", lower))]
    out = json.loads(_native.assemble(_database(db)._native, *values))
    series = {
        k: np.asarray(v, dtype=bool if k == "bursting" else float) for k, v in out["series"].items()
    }
    return AssembledGait(out["summary"], series)


@dataclass
class SpeedScan:
    """The mean-speed scan of ``gait speed``: ``data`` is its ``--json`` object (the optimal speeds
    of both gaits, mechanical and metabolic, and the range where burst-and-coast is cheaper);
    ``note`` the search box and cost."""

    data: Dict[str, Any]
    note: str


def speed(
    db: DatabaseLike,
    speeds: Optional[Sequence[float]] = None,
    step: float = 0.25,
    method: str = "scan",
    out: Optional[PathLike] = None,
    **options: Any,
) -> SpeedScan:
    """The optimal burst-and-coast and continuous gaits over a range of mean speeds (L/s; default:
    from `step` up to the fastest terminal speed) and the speed of least cost of each; the options
    are those of :func:`optimize`. With `out`, writes speed.json, speed.csv and the figures there."""
    text, note = _native.speed(
        _database(db)._native,
        None if speeds is None else _speeds(speeds),
        _number("step", step),
        method,
        _options(options),
        None if out is None else os.fspath(out),
    )
    return SpeedScan(json.loads(text), note)


def fit(db: DatabaseLike, out: Optional[PathLike] = None) -> Dict[str, Any]:
    """The Fig. 5 laws of a database folder with burst time series (``database fit``): the rate
    coefficient ``a`` of U(t) = U_T (1 - exp(-a t f sqrt(A/L))) and its ``r_squared``, the
    Re-Sw law Re = c Sw^k (``c``, ``k``), the mean power coefficient and the spread of each time
    scale. With `out`, also writes its tables and figures there."""
    source = db.source if isinstance(db, Database) else os.fspath(db)
    text, notes = _native.fit(source, None if out is None else os.fspath(out))
    _warn(notes)
    return json.loads(text)


def report(
    db: DatabaseLike,
    out: PathLike,
    speeds: Sequence[float] = (1, 2, 3, 4, 5),
    speed_step: float = 0.25,
    **metabolic: Any,
) -> pathlib.Path:
    """Writes the self-contained HTML report of a database (``burstcoast report``) to the folder
    `out`: the Fig. 5 fits, the optimal gaits at `speeds` (L/s), and the metabolic curves when
    `metabolic` options (``basal``, ``muscle_efficiency``, ...) are given, their cost curves every
    `speed_step` (L/s). The report's notes (a fit that failed, a speed no gait reaches) become
    RuntimeWarnings. Returns the page's path."""
    source = db.source if isinstance(db, Database) else os.fspath(db)
    _, notes = _native.report(
        source, os.fspath(out), _speeds(speeds), _number("speed_step", speed_step), _options(metabolic)
    )
    _warn(notes)
    return pathlib.Path(out) / "index.html"
