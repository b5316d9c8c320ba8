"""The exception types a user can cause.

Every mistake a user can make (a bad file, a bad configuration, a bad command
line) is raised as one of these, with the file and the reason, so the CLI can
print one line instead of a traceback from deep inside numpy.
"""

from __future__ import annotations

from pathlib import Path


class PipelineError(Exception):
    """Base class of every user-facing error of this project."""


class ConfigError(PipelineError):
    """A configuration file or override is invalid (unknown key, wrong type, impossible value)."""


class InputFileError(PipelineError):
    """A raw input file cannot be used.

    Parameters
    ----------
    path : str or Path
        The offending file.
    reason : str
        A short, human-readable reason (it goes into the quarantine ledger).
    code : str, optional
        A stable machine-readable reason code (e.g. ``"non_numeric"``).
    """

    def __init__(self, path: str | Path, reason: str, code: str = "invalid") -> None:
        self.path = str(path)
        # One line, always: the reason goes into a ledger cell and a terminal line.
        self.reason = " ".join(str(reason).splitlines())
        self.code = code
        super().__init__(f"{self.path}: {reason}")


class DataContractError(PipelineError):
    """Processed data on disk does not match the contract a later stage expects."""
