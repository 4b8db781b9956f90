"""File and folder names that work on every platform rmp runs on (Linux, Windows, macOS).

Windows refuses its device names (``CON``, ``NUL``, ``COM1`` …, also with an extension such as
``NUL.txt``) as file or folder names and silently drops a trailing ``.``; Windows and macOS
compare names case-insensitively. Job names name output folders and programs name files, so both
are checked against these rules on every platform: a job planned on Linux CI plans on Windows too.
"""

from __future__ import annotations

#: Names Windows reserves for devices, upper case (compared case-insensitively, any extension).
WINDOWS_DEVICE_NAMES = frozenset(
    ["CON", "PRN", "AUX", "NUL"] + [f"{port}{n}" for port in ("COM", "LPT") for n in range(10)]
)


def is_windows_device_name(name: str) -> bool:
    """True when Windows reserves ``name`` (or its part before the first ``.``) for a device."""
    return name.split(".", 1)[0].upper() in WINDOWS_DEVICE_NAMES


def unportable_name_reason(name: str) -> str | None:
    """Why ``name`` cannot be a file or folder name on every platform; None when it can."""
    if is_windows_device_name(name):
        return f"'{name.split('.', 1)[0]}' is a device name on Windows"
    if name.endswith("."):
        return "Windows drops a trailing '.' from folder names"
    return None


def same_folder_key(name: str) -> str:
    """The key under which two names are the same folder on Windows and macOS (case-folded)."""
    return name.casefold()
