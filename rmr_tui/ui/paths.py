"""File names for the prompts: the default name a save offers, and Tab completion.

A save offers a new, timestamped name (``map-YYYYMMDD-HHMMSS.yaml``), so saving twice never
overwrites the first map by accident; the prompt's hint names the directory it lands in.
Completion works as a shell's does: the longest common prefix of the names that match, a
``/`` after a directory, and the choices listed when there are several.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

__all__ = ["Completion", "complete_path", "default_map_name", "existing_targets"]

MAP_NAME_FORMAT = "map-%Y%m%d-%H%M%S.yaml"
MAX_CHOICES_SHOWN = 8


@dataclass(frozen=True)
class Completion:
    """The text after Tab, and the names that matched (more than one: the choices)."""

    text: str
    choices: tuple[str, ...] = ()

    def choices_line(self) -> str:
        """'3 match: arena.txt  arena.yaml  …' for the prompt's message line."""
        shown = "  ".join(self.choices[:MAX_CHOICES_SHOWN])
        more = "  …" if len(self.choices) > MAX_CHOICES_SHOWN else ""
        return f"{len(self.choices)} match: {shown}{more}"


def default_map_name(now: datetime) -> str:
    """A name no earlier save used (one per second): map-20250131-142502.yaml."""
    return now.strftime(MAP_NAME_FORMAT)


def complete_path(text: str, cwd: Path | None = None) -> Completion:
    """Complete the last component of ``text`` (``~`` allowed) from the files on disk."""
    if text.startswith("~") and os.sep not in text:
        home = os.path.expanduser(text)
        return Completion(text + os.sep if home != text and os.path.isdir(home) else text)
    expanded = os.path.expanduser(text)
    folder, stem = os.path.split(expanded)
    base = Path(folder) if folder else Path(".")
    if not base.is_absolute() and cwd is not None:
        base = cwd / base
    try:
        names = sorted(entry.name for entry in os.scandir(base)
                       if entry.name.startswith(stem) and (stem.startswith(".") or not entry.name.startswith(".")))
    except OSError:
        return Completion(text)
    if not names:
        return Completion(text)
    common = os.path.commonprefix(names)
    head = text[: len(text) - len(stem)]
    completed = head + common
    if len(names) == 1 and (base / common).is_dir():
        completed += os.sep
    choices = tuple(name + (os.sep if (base / name).is_dir() else "") for name in names) if len(names) > 1 else ()
    return Completion(completed, choices)


def existing_targets(targets: list[Path]) -> list[Path]:
    """The files of ``targets`` that a save would overwrite."""
    return [path for path in targets if path.exists()]
