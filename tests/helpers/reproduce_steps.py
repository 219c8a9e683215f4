"""Module-level ``reproduce`` steps (a worker process imports them by name)."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path
from typing import Any

from tawex_pin.exceptions import TawexError


def ok(params: Any, out: Path, quick: bool) -> dict[str, Any]:
    """Says where it ran and with how many pool processes."""
    from tawex_pin.scenarios import reproduce_worker as rw

    print("a line on stdout", flush=True)
    print("a line on stderr", file=sys.stderr, flush=True)
    return {"pid": os.getpid(), "pool": rw.step_pool_workers, "quick": quick,
            "preset": params.name}


def fails(params: Any, out: Path, quick: bool) -> dict[str, Any]:
    raise TawexError("boom")


def dies(params: Any, out: Path, quick: bool) -> dict[str, Any]:
    os.kill(os.getpid(), signal.SIGKILL)
    raise AssertionError("unreachable")
