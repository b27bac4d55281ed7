#!/usr/bin/env python
"""Balance closed-loop benchmark: wall time and real-time factor of a 3 s single-leg balance run
(subject 1, default model, 19 DoF, ten Hunt-Crossley spheres, 6 cm / 40 cm/s anterior platform
translation at 1 s) under the C++ BalanceController at 1 kHz, with the split by stage.

Usage::

    .venv/bin/python bench/bench_balance.py [--duration T] [--repeats N] [--muscles | --muscle-driven]
        [--integrator rosenbrock2 | dormand_prince45] [--accuracy TOL] [--large] [--config FILE]

Stages: the controller's own timers (references = task updates and surrogate evaluation;
pid = the three PIDs, delay line and posture PD; operational_space = the support-consistent
prioritized torques; allocation = static optimization of the 92 muscles with ``--muscles``, else
nothing: torque-driven)
and the rest of the run (integration of the multibody dynamics with contact, recording). With
``--muscle-driven`` the activations drive the 92 muscles (rigid tendons, activation = excitation,
``experiment.MUSCLE_DRIVEN``): the rest then includes the muscles' forces at every derivative
evaluation, split out as evaluations x (muscle-driven derivative - rigid-body forward dynamics)
timed per call at the initial state.
Medians over N runs; results go to ``bench/results/bench_balance-*.json``. Measured on the shared
2-core box (load ~1.5), ROS2 (the default, balance.INTEGRATION): real-time factor 11.9
torque-driven, 8.43 with SO of the 92 muscles every step (controller 60 us/tick, SO 29 us), 2.46
muscle-driven (controller 97 us/tick; the muscles 28 us per evaluation, 16.7k evaluations).
``--integrator dormand_prince45`` (1e-6): 1.06 with SO, 0.16 muscle-driven; its ~29 steps per ms
are stability-limited by the stance foot's stick friction (86k steps). Session 17 (2026-12-25,
static optimization of the forward muscles' own forces, muscle-driven at 1e-4,
balance.MUSCLE_DRIVEN_INTEGRATION): 11.4 torque-driven, 7.33 with SO, 3.53 muscle-driven
(controller 67.9 us/tick, allocation 40.4; 8.8k steps), 4.29 muscle-driven at 1e-3.
``--config FILE`` reads a TOML ``[controller]`` table over the benchmark's configuration. Session
18, torque-driven, 5 runs, twice each: the support's roll damping (``support_damping = [5.0,
0.0, 0.0]``) costs ~0.8 us per tick in the operational space (26.7 against 25.9 us), real-time
factor 12.5 against 12.8 and 10.9 without it (the machine's spread).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--integrator",
        choices=("rosenbrock2", "dormand_prince45"),
        default="rosenbrock2",
        help="rosenbrock2 (balance.INTEGRATION, the default) or the explicit dormand_prince45",
    )
    ap.add_argument(
        "--accuracy",
        type=float,
        default=None,
        help="relative and absolute integrator tolerance (default: 1e-3 for rosenbrock2, 1e-4 "
        "muscle-driven (balance.MUSCLE_DRIVEN_INTEGRATION), "
        "1e-6 and 1e-8 for dormand_prince45)",
    )
    ap.add_argument("--muscles", action="store_true", help="static optimization every step")
    ap.add_argument(
        "--muscle-driven",
        action="store_true",
        help="static optimization every step, its activations driving the muscles",
    )
    ap.add_argument(
        "--large",
        action="store_true",
        help="12 cm anterior with experiment.LARGE_TRANSLATION_CONFIG (capture-point law, "
        "support friction limits) instead of 6 cm with the default configuration",
    )
    ap.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="the controller's configuration, a TOML [controller] table over the benchmark's "
        "(neuromech.config.read_config; e.g. support_damping = [5.0, 0.0, 0.0])",
    )
    args = ap.parse_args()
    args.muscles = args.muscles or args.muscle_driven

    import neuromech as nm
    from neuromech import balance, experiment

    if args.accuracy is None:
        integ = (
            balance.closed_loop_integration(args.muscle_driven)
            if args.integrator == "rosenbrock2"
            else balance.REFERENCE_INTEGRATION
        )
        tol = (integ["accuracy"], integ["absolute_tolerance"])
    else:
        tol = (
            args.accuracy,
            args.accuracy if args.integrator == "rosenbrock2" else 1e-2 * args.accuracy,
        )
    args.accuracy = tol[0]
    setup = balance.single_leg_setup(
        balance.SUBJECT_1, translation=0.12 if args.large else 0.06, onset=1.0
    )
    cfg = experiment.LARGE_TRANSLATION_CONFIG if args.large else balance.BalanceConfig()
    if args.config:
        from neuromech import config

        cfg = config.read_config(args.config, base=cfg)
    runs = []
    for _ in range(args.repeats):
        alloc = (
            balance.muscle_allocation(setup.model, passive=args.muscle_driven)
            if args.muscles
            else None
        )
        ctrl = balance.make_controller(setup, cfg, allocation=alloc)
        t0 = time.perf_counter()
        r = balance.run(
            setup,
            ctrl,
            duration=args.duration,
            record_every=10,
            integrator=args.integrator,
            accuracy=tol[0],
            absolute_tolerance=tol[1],
            **(experiment.MUSCLE_DRIVEN if args.muscle_driven else {}),
        )
        wall = time.perf_counter() - t0
        st = ctrl.stage_times
        ctl = st["references"] + st["pid"] + st["operational_space"] + st["allocation"]
        runs.append(
            {
                "status": r.status,
                "wall": wall,
                "controller": ctl,
                "references": st["references"],
                "pid": st["pid"],
                "operational_space": st["operational_space"],
                "allocation": st["allocation"],
                "dynamics_and_rest": wall - ctl,
                "calls": st["calls"],
                "steps": r.steps,
                "evaluations": r.evaluations,
                "com_max_ground": balance.com_excursion(r, setup)["max_ground"],
                "support_limited_fraction": float(r.data["support_limited"].mean()),
            }
        )
    med = {k: float(np.median([x[k] for x in runs])) for k in runs[0] if k != "status"}
    if args.muscle_driven:
        # Per-evaluation cost of the muscles: muscle-driven derivative minus rigid-body forward
        # dynamics, at the initial state (median of 2000 calls each, Python call overhead in both).
        md = nm.MuscleDrivenModel(setup.model, rigid_tendon=True, activation_dynamics=False)
        x = np.concatenate([setup.q0, np.zeros(md.nu)])
        e = np.full(md.num_muscles, 0.1)
        tau = np.zeros(md.nu)

        def per_call(f) -> float:
            ts = []
            for _ in range(2000):
                t = time.perf_counter()
                f()
                ts.append(time.perf_counter() - t)
            return float(np.median(ts))

        t_md = per_call(lambda: md.derivative(0.0, x, e))
        t_fd = per_call(lambda: setup.model.forward_dynamics(setup.q0, x[md.nq :], tau))
        med["muscles_per_evaluation_us"] = 1e6 * (t_md - t_fd)
        med["muscles"] = med["evaluations"] * (t_md - t_fd)
    med["rtf"] = args.duration / med["wall"]
    med["per_step_us"] = {
        k: 1e6 * med[k] / med["calls"]
        for k in ("controller", "references", "pid", "operational_space", "allocation")
    }
    mode = (
        ", muscle-driven (92 muscles, SO every step)"
        if args.muscle_driven
        else " + SO of 92 muscles"
        if args.muscles
        else ""
    )
    print(
        f"balance closed loop{mode}, {args.duration} s "
        f"simulated, {args.integrator} at {tol[0]:g} / {tol[1]:g}, {args.repeats} runs, status "
        f"{[x['status'] for x in runs]}"
    )
    print(f"  wall {med['wall']:.3f} s median, real-time factor {med['rtf']:.2f}")
    print(
        f"  controller {med['controller']:.3f} s ({1e6 * med['controller'] / med['calls']:.1f} us"
        f"/tick): references {med['per_step_us']['references']:.1f} us, pid "
        f"{med['per_step_us']['pid']:.1f} us, operational space "
        f"{med['per_step_us']['operational_space']:.1f} us, allocation "
        f"{med['per_step_us']['allocation']:.1f} us"
    )
    print(
        f"  dynamics + contact + recording {med['dynamics_and_rest']:.3f} s "
        f"({med['steps']:.0f} steps, {med['evaluations']:.0f} evaluations)"
    )
    if args.muscle_driven:
        print(
            f"  of which muscles (forces at every evaluation) ~{med['muscles']:.3f} s "
            f"({med['muscles_per_evaluation_us']:.1f} us per evaluation)"
        )
    print(f"  CoM ground excursion {1e3 * med['com_max_ground']:.2f} mm")
    if args.large:
        print(
            f"  support friction limits acted on {100 * med['support_limited_fraction']:.0f}% of "
            "the recorded ticks"
        )
    out = {
        "median": med,
        "runs": runs,
        "duration": args.duration,
        "accuracy": args.accuracy,
        "integrator": args.integrator,
        "absolute_tolerance": tol[1],
        "config": args.config,
        "support_damping": list(cfg.support_damping),
        "machine": platform.platform(),
    }
    res = HERE / "results"
    res.mkdir(exist_ok=True)
    path = res / f"bench_balance-{time.strftime('%Y%m%d-%H%M%S')}.json"
    path.write_text(json.dumps(out, indent=2))
    print(f"  -> {path.relative_to(HERE.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
