"""Progress output for long work (sweeps, long runs), on stderr.

One place decides whether a bar is shown and how: ``tqdm`` when it is
installed, else a plain counter line. ``enabled=None`` shows the bar only
when stderr is a terminal, so logs and captured test output stay clean;
``True`` forces it, ``False`` silences it.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import Any


def wanted(enabled: bool | None) -> bool:
    """Whether a bar is shown for ``enabled`` (``None``: stderr is a terminal)."""
    if enabled is None:
        return bool(getattr(sys.stderr, "isatty", lambda: False)())
    return bool(enabled)


class Progress:
    """A progress bar over ``total`` units of work, used as a context
    manager: ``with Progress(n, "sweep", True) as bar: ... bar.update()``."""

    #: Seconds between two lines of the plain counter on a non-terminal.
    PLAIN_INTERVAL = 2.0

    def __init__(self, total: int, description: str, enabled: bool | None = None, unit: str = "it") -> None:
        self.total = total
        self.description = description
        self.unit = unit
        self.shown = wanted(enabled)
        self.done = 0
        self._bar: Any = None
        self._last_line = 0.0

    def __enter__(self) -> Progress:
        if self.shown:
            try:
                from tqdm import tqdm  # type: ignore[import-untyped]
            except ImportError:
                self._line()
            else:
                self._bar = tqdm(total=self.total, desc=self.description, unit=self.unit, file=sys.stderr)
        return self

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self.shown and (self.done >= self.total or time.monotonic() - self._last_line >= self.PLAIN_INTERVAL):
            self._line()

    def __call__(self, done: int, total: int) -> None:
        """The kernel's ``progress(done, total)`` callback of a chunked run."""
        if total != self.total:
            self.total = total
            if self._bar is not None:
                self._bar.total = total
        self.update(done - self.done)

    def _line(self) -> None:
        self._last_line = time.monotonic()
        print(f"{self.description}: {self.done}/{self.total} {self.unit}", file=sys.stderr, flush=True)

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, trace: TracebackType | None
    ) -> None:
        if self._bar is not None:
            self._bar.close()
