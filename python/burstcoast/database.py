"""Gait databases: the paper's surrogate and the database folders burstcoast builds or ships."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Union

import numpy as np

from . import _native

PathLike = Union[str, "os.PathLike[str]"]


class Database:
    """A gait database: 40 bursts over (frequency, amplitude), a coast and a glide drag curve.

    Make one with :meth:`paper` or :meth:`load`. Speeds are in body lengths per second (L/s),
    frequencies in Hz, amplitudes (peak-to-peak tail amplitude) in body lengths.
    """

    def __init__(self, native: _native.NativeDatabase) -> None:
        self._native = native

    @classmethod
    def paper(cls) -> "Database":
        """The built-in surrogate of the paper's fits (Li et al. 2023, Eqs. 7-11 and Fig. 5)."""
        return cls(_native.NativeDatabase("paper"))

    @classmethod
    def load(cls, path: PathLike) -> "Database":
        """The database folder at `path` (with its manifest.json), e.g. the shipped ``data/2d-64``."""
        return cls(_native.NativeDatabase(os.fspath(path)))

    @property
    def name(self) -> str:
        """The database's name (from its manifest)."""
        return self._native.name

    @property
    def source(self) -> str:
        """``paper`` or the folder the database was read from."""
        return self._native.source

    @property
    def fish(self) -> Dict[str, Any]:
        """The fish and fluid: length_m (m), mass (kg; 2D: kg/m), density_kg_per_m3,
        kinematic_viscosity_m2_per_s, dimension (2 or 3), produced_by."""
        return json.loads(self._native.fish_json())

    @property
    def bursts(self) -> Dict[str, np.ndarray]:
        """The burst table as arrays: frequency (Hz), alpha (1), amplitude (L), terminal_velocity
        (L/s), terminal_power (W; 2D: W/m)."""
        table = json.loads(self._native.bursts_json())
        return {k: np.asarray(v, dtype=float) for k, v in table.items()}

    def __repr__(self) -> str:
        return f"Database({self.source!r}, name={self.name!r})"
