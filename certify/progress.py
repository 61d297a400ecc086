"""Progress of long work, as data: stages emit `Event`s through the callback the CLI passes in, and only the
CLI decides how to show them (a line, or a bar redrawn in place on a terminal). No one parses the words.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["Event", "Progress", "silent"]


@dataclass(frozen=True)
class Event:
    """One step of a stage's work.

    stage : the stage ("constants", "rigorous", "synthesis", "theorems", "simulation"; "" for the CLI's own
    lines);
    text : what is being done, in words; done, total : how far a counted piece of work has got (both or
    neither).
    """

    stage: str
    text: str
    done: int | None = None
    total: int | None = None

    def __str__(self) -> str:
        count = f"{self.done}/{self.total} " if self.total is not None else ""
        return f"{self.stage}: {count}{self.text}" if self.stage else f"{count}{self.text}"


Progress = Callable[[Event], None]


def silent(_event: Event) -> None:
    """A `Progress` that shows nothing."""
