"""burstcoast from Python: burst-and-coast and continuous swimming gaits of self-propelled fish.

The gait method of Li et al. (Phys. Rev. Fluids 8, 013101, 2023) on a database (:class:`Database`):
:func:`optimize`, :func:`continuous`, :func:`assemble`, :func:`speed`, :func:`fit` and
:func:`report`; and the Navier-Stokes runs of flow and swimming cases (:func:`run`,
:func:`load_run`). Units: speeds in body lengths per second (L/s), frequencies Hz, amplitudes L,
times s; run outputs in SI as their column names say. Errors are the exceptions of
:mod:`burstcoast.errors`.
"""

from . import errors
from ._native import __version__
from .database import Database
from .errors import (
    BurstcoastError,
    Cancelled,
    CaseError,
    DataError,
    InvalidInput,
    OutputError,
    SolverError,
)
from .gaits import (
    METHODS,
    AssembledGait,
    Continuous,
    Optimization,
    SpeedScan,
    assemble,
    continuous,
    fit,
    optimize,
    report,
    speed,
)
from .runs import RunData, load_run, run

__all__ = [
    "__version__",
    "errors",
    "Database",
    "METHODS",
    "Optimization",
    "Continuous",
    "AssembledGait",
    "SpeedScan",
    "RunData",
    "optimize",
    "continuous",
    "assemble",
    "speed",
    "fit",
    "report",
    "run",
    "load_run",
    "BurstcoastError",
    "InvalidInput",
    "CaseError",
    "DataError",
    "SolverError",
    "OutputError",
    "Cancelled",
]
