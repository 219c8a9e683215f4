"""``tawex bench``: every benchmark in one process, each figure with its same-run baseline."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .common import dump_json

__all__ = ["add_parsers"]


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``bench`` on the ``tawex`` sub-command parser."""
    from ..bench import AREAS

    p = subparsers.add_parser(
        "bench", help="run every benchmark in one process (medians, same-run baselines)",
        description="Workspace maps against framesForwardKinematics, the simulator's RK4 step "
                    "against MuJoCo's, the real-time factor, controller updates and one "
                    "identification fit, each printed with its baseline measured in the same "
                    "run and their ratio. Timings are medians; on a shared machine compare "
                    "the ratios.")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--quick", action="store_true",
                   help="short runs that only prove the benchmark runs")
    p.add_argument("--area", action="append", choices=[a for a, _ in AREAS], default=None,
                   help="run only this area (repeatable; default all)")
    p.set_defaults(func=_cmd_bench)


def _cmd_bench(args: argparse.Namespace) -> int:
    from ..bench import run_all

    def echo(line: str) -> None:
        print(line, flush=True)

    res = run_all(args.quick, args.area, None if args.json else echo)
    if args.json:
        dump_json(res)
    else:
        sys.stdout.flush()
    return 0
