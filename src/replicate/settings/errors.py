"""The error of an invalid settings file, and how a list of problems becomes one."""

from __future__ import annotations

class ConfigError(ValueError):
    """An invalid case or workflow-settings file; the message says where and why."""



def raise_problems(what: str, leaves: list[str]) -> None:
    """Raise one :class:`ConfigError` listing every problem of ``leaves`` (if there is any)."""
    if leaves:
        count = f"{len(leaves)} problem{'s' if len(leaves) != 1 else ''}"
        raise ConfigError(f"invalid {what} ({count}):\n  " + "\n  ".join(leaves))

