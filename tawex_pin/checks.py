"""Input checks shared by the numerical layers (one wording, the caller's error class)."""

from __future__ import annotations

import math

import numpy as np

from .exceptions import TawexError

__all__ = ["finite_vector"]


def finite_vector(name: str, x: object, sizes: int | tuple[int, ...],
                  error: type[TawexError]) -> np.ndarray:
    """``x`` as a finite 1-D float array of one of ``sizes`` entries, or ``error`` naming it.

    The common case (already a float64 vector of the right size) costs a few hundred
    nanoseconds, so this is cheap enough for real-time loops.

    Raises:
        error: ``"<name> is not numeric"``, ``"<name> must have shape (n,), got (...)"`` or
            ``"<name> is not finite: [...]"``.
    """
    sz = (sizes,) if isinstance(sizes, int) else tuple(sizes)
    if (type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 1 and x.size in sz
            and all(map(math.isfinite, x.tolist()))):
        return x
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} is not numeric: {x!r}") from exc
    if a.ndim != 1 or a.size not in sz:
        want = " or ".join(f"({n},)" for n in sz)
        raise error(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} is not finite: {a.tolist()}")
    return a
