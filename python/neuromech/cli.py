"""Command line: ``neuromech demo [MODEL]``, ``neuromech info MODEL`` and
``neuromech default-model OUT.osim``."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def _demo(args: argparse.Namespace) -> int:
    from .models import load_model

    path = args.model
    if path is None:
        from .default_model import build_model

        print(
            f"[1/3] building neuromech's default model ({args.height:g} m, {args.mass:g} kg)",
            flush=True,
        )
        model = build_model(args.height, args.mass)
    else:
        print(f"[1/3] loading {path}", flush=True)
        model = load_model(path, strict=False)
    print(model.summary())
    rng = np.random.default_rng(args.seed)
    lo = np.maximum(model.range_min, -np.pi)
    hi = np.minimum(model.range_max, np.pi)
    print(f"[2/3] kinematics and dynamics at {args.poses} random poses within coordinate ranges")
    t0 = time.perf_counter()
    for k in range(args.poses):
        q = lo + (hi - lo) * rng.random(model.nq)
        u = rng.standard_normal(model.nu)
        com = model.center_of_mass(q)
        M = model.mass_matrix(q)
        tau = model.inverse_dynamics(q, u, np.zeros(model.nu))
        if k < 3:
            print(
                f"  pose {k}: CoM = [{com[0]:+.4f} {com[1]:+.4f} {com[2]:+.4f}] m, "
                f"trace(M) = {np.trace(M):.4f}, |tau(qdd=0)| = {np.linalg.norm(tau):.2f}"
            )
    dt = time.perf_counter() - t0
    print(f"[3/3] done: {args.poses} poses in {dt * 1e3:.1f} ms")
    return 0


def _info(args: argparse.Namespace) -> int:
    from .models import load_model

    model = load_model(args.model, strict=not args.lenient)
    print(model.summary())
    for w in model.spec.warnings:
        print("warning:", w)
    return 0


def _default_model(args: argparse.Namespace) -> int:
    from .default_model import write_model

    path = write_model(args.out, args.height, args.mass, foot_length=args.foot_length)
    print(f"wrote {path} (OpenSim 4.x, format 40600): {args.height:g} m, {args.mass:g} kg")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``neuromech`` command."""
    p = argparse.ArgumentParser(prog="neuromech", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("demo", help="model summary and a kinematics/dynamics demo")
    d.add_argument("model", nargs="?", help=".osim file (default: the project's default model)")
    d.add_argument("--poses", type=int, default=50)
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--height", type=float, default=1.80, help="default model: stature [m]")
    d.add_argument("--mass", type=float, default=75.0, help="default model: body mass [kg]")
    d.set_defaults(func=_demo)
    w = sub.add_parser("default-model", help="write the default model as an OpenSim .osim file")
    w.add_argument("out", help="output .osim path")
    w.add_argument("--height", type=float, default=1.80, help="stature [m]")
    w.add_argument("--mass", type=float, default=75.0, help="body mass [kg]")
    w.add_argument("--foot-length", type=float, default=None, help="heel to toe tip [m]")
    w.set_defaults(func=_default_model)
    i = sub.add_parser("info", help="print a model summary")
    i.add_argument("model")
    i.add_argument("--lenient", action="store_true", help="unknown elements are warnings")
    i.set_defaults(func=_info)
    args = p.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, IndexError, FileNotFoundError) as e:
        print(f"neuromech: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
