"""Columns of NumPy arrays from the records the native module returns, and pandas frames of them."""

from __future__ import annotations

import math
from typing import Any, Dict, Iterable, List, Mapping

import numpy as np


def columns(records: Iterable[Mapping[str, Any]]) -> Dict[str, np.ndarray]:
    """The numeric fields of `records` as float arrays, one per field, in first-seen order.

    A field absent or null in a record is NaN there; fields that are not numbers (flag lists, names)
    are left out.
    """
    rows: List[Mapping[str, Any]] = list(records)
    names: List[str] = []
    for row in rows:
        for key, value in row.items():
            if key not in names and _is_number(value):
                names.append(key)
    return {
        name: np.array(
            [row[name] if _is_number(row.get(name)) else math.nan for row in rows], dtype=float
        )
        for name in names
    }


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def dataframe(data: Mapping[str, Any]):
    """A pandas DataFrame of `data` (a mapping of equal-length columns); needs pandas."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError(
            "the DataFrame helpers need pandas: pip install pandas (or the burstcoast[pandas] extra)"
        ) from e
    return pandas.DataFrame(dict(data))
