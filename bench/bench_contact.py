#!/usr/bin/env python
"""Closed-loop standing benchmark: real-time factor of the 19-DoF gait2392 model standing on
ten Hunt-Crossley spheres under a torque PD posture controller, neuromech beside OpenSim.

Usage::

    .venv/bin/python bench/bench_contact.py [--duration T] [--repeats N] [--no-opensim]

neuromech: ``nm.simulate`` with ``JointPDController`` at 1 kHz (zero-order hold), contact on,
Dormand-Prince 5(4) at accuracy 1e-6, and again with ROS2 (linearly implicit in the contacts,
the balance loop's integrator) at 1e-3. OpenSim (PyPI opensim, in a subprocess of the same
interpreter: it bundles its own Simbody and must not share a process with neuromech._core):
the same model file with the same four coordinates locked (OpenSim keeps them as locked
coordinates), its ForceSet replaced by the same ten spheres with one HuntCrossleyForce each
and an ExpressionBasedCoordinateForce ``-kp (q - q_ref) - kd qdot`` per actuated coordinate
(the continuous-time version of the same PD law), integrated by its Manager (Runge-Kutta-
Merson) at accuracy 1e-6 from the same state. Both print median wall time over N runs and the
real-time factor (simulated / wall time); results go to ``bench/results/bench_contact-*.json``.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "tests" / "python"))
from opensim_oracle import (  # noqa: E402
    add_contact_spheres,
    ask_bench_worker,
    bench_main_arguments,
    init_state_at_rest,
    save_bench_results,
    serve_bench_worker,
)

LOCK = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
GAINS = {  # as tests/python/test_closed_loop.py
    "hip": (1500.0, 15.0),
    "knee": (1500.0, 15.0),
    "ankle": (1500.0, 2.0),
    "subtalar": (300.0, 1.0),
    "lumbar": (1500.0, 20.0),
}
LEAN = 0.07
HC = dict(stiffness=1.0e7, dissipation=3.0, us=0.8, ud=0.6, uv=0.0, vt=0.01)


def model_path() -> Path:
    data = Path(os.environ.get("NEUROMECH_SHARED_DATA", ROOT.parent / "shared" / "data"))
    return data / "opensim" / "gait2392" / "gait2392_thelen2003muscle.osim"


def run_neuromech(
    duration: float, repeats: int, integrator: str = "dormand_prince45", tol=(1e-6, 1e-8)
) -> dict:
    import neuromech as nm

    model = nm.load_model(model_path(), lock=LOCK)
    spec = nm.contact.foot_contact_spec(model)
    contact = nm.ContactSet(model, spec)
    names = list(model.coordinate_names)
    q0 = np.array(model.default_q)
    q0[names.index("pelvis_tilt")] = -LEAN
    q0[names.index("ankle_angle_r")] = q0[names.index("ankle_angle_l")] = LEAN
    q0[names.index("pelvis_ty")] += (
        contact.compute(model, q0, np.zeros(model.nu))["depth"].max() - 0.002
    )
    kp, kd = np.zeros(model.nu), np.zeros(model.nu)
    for j, n in enumerate(names):
        for g, (p, d) in GAINS.items():
            if n.startswith(g):
                kp[j], kd[j] = p, d
    ctrl = nm.JointPDController(q0, kp, kd, "posture_pd")
    times, r = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = nm.simulate(
            model,
            ctrl,
            duration=duration,
            q0=q0,
            contact=contact,
            control_rate=1000.0,
            integrator=integrator,
            accuracy=tol[0],
            absolute_tolerance=tol[1],
        )
        times.append(time.perf_counter() - t0)
        assert r.completed, r.message
    spheres = [
        {"name": s.name, "body": s.body, "location": list(s.location), "radius": s.radius}
        for s in spec.spheres
    ]
    return {
        "wall": times,
        "steps": r.steps,
        "evaluations": r.evaluations,
        "final_pelvis_ty": float(r.final_q[names.index("pelvis_ty")]),
        "final_com": r.data[["com_x", "com_y", "com_z"]].iloc[-1].tolist(),
        "q0": dict(zip(names, q0.tolist())),
        "kp": dict(zip(names, kp.tolist())),
        "kd": dict(zip(names, kd.tolist())),
        "spheres": spheres,
    }


def opensim_worker(request: dict) -> dict:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(str(model_path()))
    model.updForceSet().clearAndDestroy()
    model.updControllerSet().clearAndDestroy()
    add_contact_spheres(
        model,
        request["spheres"],
        {
            "stiffness": HC["stiffness"],
            "dissipation": HC["dissipation"],
            "static_friction": HC["us"],
            "dynamic_friction": HC["ud"],
            "viscous_friction": HC["uv"],
            "transition_velocity": HC["vt"],
        },
        floor="floor",
    )
    for name, kp in request["kp"].items():
        if kp == 0.0:
            continue
        kd, qr = request["kd"][name], request["q0"][name]
        f = osim.ExpressionBasedCoordinateForce(name, f"-{kp!r}*(q-({qr!r}))-{kd!r}*qdot")
        f.setName("pd_" + name)
        model.addForce(f)
    state, cset = init_state_at_rest(model, request["q0"], LOCK)
    times, s = [], None
    for _ in range(request["repeats"]):
        s = osim.State(state)
        s.setTime(0.0)
        manager = osim.Manager(model)
        manager.setIntegratorAccuracy(1e-6)
        manager.initialize(s)
        t0 = time.perf_counter()
        s = manager.integrate(request["duration"])
        times.append(time.perf_counter() - t0)
    model.realizePosition(s)
    return {
        "wall": np.array(times),
        "steps": np.array(-1),  # not exposed by the Python Manager
        "final_pelvis_ty": np.array(cset.get("pelvis_ty").getValue(s)),
        "final_com": model.calcMassCenterPosition(s).to_numpy(),
    }


def main() -> int:
    args = bench_main_arguments(__doc__.splitlines()[0], duration=1.0).parse_args()
    if serve_bench_worker(args, opensim_worker):
        return 0
    nm_res = run_neuromech(args.duration, args.repeats)
    # ROS2, linearly implicit in the contacts (the balance loop's integrator), at 1e-3.
    from neuromech.balance import INTEGRATION

    nm_ros = run_neuromech(
        args.duration,
        args.repeats,
        "rosenbrock2",
        (INTEGRATION["accuracy"], INTEGRATION["absolute_tolerance"]),
    )
    os_res = None
    if not args.no_opensim:
        ans = ask_bench_worker(
            Path(__file__),
            {
                **nm_res,
                "model": str(model_path()),
                "duration": args.duration,
                "repeats": args.repeats,
            },
            "OpenSim standing worker",
            "nm_bench_contact_",
        )
        if ans is None:
            return 1
        os_res = {
            "wall": ans["wall"].tolist(),
            "steps": int(ans["steps"]),
            "final_pelvis_ty": float(ans["final_pelvis_ty"]),
            "final_com": ans["final_com"].tolist(),
        }
    T = args.duration
    nm_med = float(np.median(nm_res["wall"]))
    print(f"standing, gait2392 19 DoF, 10 Hunt-Crossley spheres, PD at 1 kHz, {T} s simulated")
    print(
        f"  neuromech: median {nm_med:.3f} s wall, real-time factor {T / nm_med:.2f}, "
        f"{nm_res['steps']} steps, {nm_res['evaluations']} evaluations, "
        f"final pelvis_ty {nm_res['final_pelvis_ty']:.4f} m"
    )
    ros_med = float(np.median(nm_ros["wall"]))
    dcom = float(np.abs(np.subtract(nm_ros["final_com"], nm_res["final_com"])).max())
    print(
        f"  neuromech, rosenbrock2 at 1e-3: median {ros_med:.3f} s wall, real-time factor "
        f"{T / ros_med:.2f}, {nm_ros['steps']} steps, {nm_ros['evaluations']} evaluations, "
        f"final CoM within {dcom:.1e} m of Dormand-Prince's"
    )
    out = {
        "neuromech": nm_res,
        "neuromech_rosenbrock2": nm_ros,
        "duration": T,
        "machine": platform.platform(),
    }
    if os_res:
        os_med = float(np.median(os_res["wall"]))
        print(
            f"  OpenSim:   median {os_med:.3f} s wall, real-time factor {T / os_med:.2f}, "
            f"final pelvis_ty {os_res['final_pelvis_ty']:.4f} m"
        )
        print(f"  ratio OpenSim/neuromech wall time: {os_med / nm_med:.1f}")
        dos = float(np.abs(np.subtract(nm_ros["final_com"], os_res["final_com"])).max())
        print(
            f"  ratio OpenSim/neuromech rosenbrock2 wall time: {os_med / ros_med:.1f} "
            f"(final CoM within {dos:.1e} m of OpenSim's)"
        )
        out["opensim"] = os_res
    save_bench_results(HERE, "bench_contact", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
