"""The exceptions burstcoast raises. Their messages are the command line's one-line messages: they
name the option, field or file and say what is allowed."""


class BurstcoastError(Exception):
    """Every error burstcoast raises."""


class InvalidInput(BurstcoastError, ValueError):
    """An option, value or request outside what is allowed (the message names it)."""


class CaseError(InvalidInput):
    """A case file or case dictionary that is unreadable or invalid (the message names the field)."""


class DataError(BurstcoastError):
    """An input that is not what it should be: a database folder, a run's output files."""


class SolverError(BurstcoastError):
    """The flow solver or the swimmer failed during a run (the message names the last good checkpoint)."""


class OutputError(BurstcoastError, OSError):
    """A file or folder could not be read or written (the message names it)."""


class Cancelled(BurstcoastError):
    """A run stopped because its ``cancel`` event was set; it can be resumed."""


__all__ = [
    "BurstcoastError",
    "InvalidInput",
    "CaseError",
    "DataError",
    "SolverError",
    "OutputError",
    "Cancelled",
]
