#!/usr/bin/env python
"""Pinocchio vs MuJoCo on the Fig. 11 tracking run; writes results/validate.{json,npz,png}.

Usage: python tools/validate_mujoco.py [--out results] [--duration 5] [--c-a 0.0] [--rate 2000]
Exit status 1 if the largest theta_a deviation exceeds 1e-3 rad.
"""

from __future__ import annotations

import argparse
import json
import sys


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results", help="output directory")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated time [s]")
    ap.add_argument("--rate", type=float, default=2000.0, help="integration rate [Hz]")
    ap.add_argument("--c-a", type=float, default=None, help="wrist coupling c_a override")
    ap.add_argument("--preset", default="paper", help="parameter preset")
    args = ap.parse_args(argv)

    from tawex_pin.model import build_model
    from tawex_pin.params import load_preset
    from tawex_pin.validate import validate

    params = load_preset(args.preset)
    if args.c_a is not None:
        params = params.with_overrides({"wrist.c_a": args.c_a})
    s = validate(build_model(params), args.out, duration=args.duration, rate=args.rate)
    print(json.dumps(s, indent=2, default=str))
    return 0 if s["max_theta_a_deviation_rad"] < 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main())
