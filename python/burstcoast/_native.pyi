"""Type stubs of the native module (Rust, PyO3). Use the functions of the `burstcoast` package;
these return JSON text that the package turns into dictionaries and NumPy arrays. Units as in the
package: speeds L/s, frequencies Hz, amplitudes L, times s, powers W (2D: W/m)."""

from typing import Any, List, Optional, Tuple

__version__: str

class NativeDatabase:
    """A gait database: `paper` or a database folder."""

    def __init__(self, source: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    def fish_json(self) -> str: ...
    def bursts_json(self) -> str: ...

def optimize(
    db: NativeDatabase, speeds: List[float], method_name: str, options: str
) -> Tuple[str, str]: ...
def continuous(db: NativeDatabase, speeds: List[float]) -> str: ...
def assemble(
    db: NativeDatabase, frequency: float, amplitude: float, upper: float, lower: float
) -> str: ...
def fit(source: str, out: Optional[str] = None) -> Tuple[str, str]: ...
def report(
    source: str, out: str, speeds: List[float], speed_step: float, options: str
) -> Tuple[str, str]: ...
def speed(
    db: NativeDatabase,
    speeds: Optional[List[float]],
    step: float,
    method_name: str,
    options: str,
    out: Optional[str] = None,
) -> Tuple[str, str]: ...
def case_toml(case: str) -> str: ...
def run(
    case: str,
    out: str,
    resume: bool = False,
    stop_after: Optional[int] = None,
    signals: bool = True,
    cancel: Optional[Any] = None,
) -> str: ...
