"""Progress of long work on stderr: a tqdm bar on a terminal, periodic lines otherwise.

One helper for every long computation (simulations, control scenarios, studies, fits of long
recordings), so a run of minutes never stays silent, also when stderr is a log file.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import Any

__all__ = ["Progress"]


class Progress:
    """Report ``k`` of ``total`` units done; use as a context manager.

    On a terminal a tqdm bar (stderr); otherwise one ``tawex: <desc>: k/total <unit> (p%),
    t s`` line every ``every`` seconds (none for work that ends sooner). ``enabled=False``
    reports nothing.
    """

    def __init__(self, total: float, desc: str, unit: str = "step", enabled: bool | None = None,
                 every: float = 10.0) -> None:
        """Args: total: units of work; desc: what runs; unit: unit name; enabled: None =
        automatic (on); every: seconds between lines when stderr is not a terminal."""
        self.total = float(total)
        self.desc = desc
        self.unit = unit
        self.enabled = True if enabled is None else bool(enabled)
        self.every = float(every)
        self.n = 0.0
        self._t0 = time.perf_counter()
        self._last = self._t0
        self._bar: Any = None
        if self.enabled and _isatty():
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, unit=unit, desc=desc, mininterval=0.5,
                                 file=sys.stderr, leave=False,
                                 unit_scale=unit == "B", unit_divisor=1000)

    def update(self, n: float = 1.0) -> None:
        """``n`` more units done."""
        self.n += n
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(n)
            return
        now = time.perf_counter()
        if now - self._last >= self.every:
            self._last = now
            pct = 100.0 * self.n / self.total if self.total > 0 else 0.0
            if self.unit == "B":
                done = f"{self.n / 1e6:.0f}/{self.total / 1e6:.0f} MB"
            else:
                done = f"{self.n:g}/{self.total:g} {self.unit}"
            print(f"tawex: {self.desc}: {done} ({pct:.0f}%), {now - self._t0:.0f} s",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        """End the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def _isatty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False
