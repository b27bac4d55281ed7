#!/usr/bin/env python
"""Muscle-driven standing benchmark: real-time factor of the 19-DoF default model (subject 1,
92 Thelen muscles, hip rotation and mtp locked) standing on both feet on ten Hunt-Crossley
spheres, neuromech beside OpenSim's forward simulation of the same exported model.

Usage::

    .venv/bin/python bench/bench_muscle_standing.py [--duration T] [--repeats N] [--no-opensim]

Both sides start from the least-squares double-stance pose (balance.double_stance_pose), at
rest, with the activations of a static optimization of the standing torques (inverse dynamics
at the pose with its contact forces; rigid-tendon physiology, 1 N m reserves) and the fibers at
equilibrium, and integrate activation dynamics, fiber lengths, q and u at accuracy 1e-6:

- ``open loop``: those activations held as constant excitations; neuromech
  (``nm.simulate(..., muscles=True)``, a controller returning them at 1 kHz, Dormand-Prince
  5(4)) and OpenSim (PyPI opensim, in a subprocess: the same .osim written by
  default_model.write_model, the four coordinates locked, the file's own foot contact switched
  off and the same ten spheres as neuromech's with one HuntCrossleyForce each, a PrescribedController of Constant excitations, equilibrateMuscles,
  Manager (Runge-Kutta-Merson)). No feedback: the body slowly collapses, on both sides the
  same ODE, so the pelvis height and CoM every 0.1 s are printed side by side (no fall
  detection in this run).
- ``closed loop`` (neuromech only): PD posture torques with the standing torques as
  feed-forward, static optimization to the 92 excitations at every 1 kHz tick
  (nm.AllocatedController), the reserves added as torques.

``open loop`` is also run with ROS2 (``integrator="rosenbrock2"``, linearly implicit in the
contacts) at ``--rosenbrock2-accuracy`` (default 1e-5; measured: CoM within 0.51 mm of
Dormand-Prince's over the 0.5 s collapse, 99x faster than OpenSim; at 1e-4 4.9 mm, at 1e-3 12 mm). Prints medians over N runs, real-time factors (simulated / wall time) and the ratio; results go
to ``bench/results/bench_muscle_standing-*.json``.
"""

from __future__ import annotations

import platform
import sys
import tempfile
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
    muscles_only_with_constant_excitations,
    save_bench_results,
    serve_bench_worker,
)

LOCK = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
#: The pose of the figures in the README (2 mm deep spheres, CoM 4.5 cm behind the feet's
#: midpoint); the tests now stand from balance.double_stance_pose(depth=None), in equilibrium.
COM_OFFSET = -0.045
HC = dict(
    stiffness=1.0e7,
    dissipation=3.0,
    static_friction=0.8,
    dynamic_friction=0.6,
    viscous_friction=0.0,
    transition_velocity=0.01,
)


def setup(osim_path: Path):
    import neuromech as nm
    from neuromech import balance, default_model

    s = balance.SUBJECT_1
    default_model.write_model(osim_path, s.height, s.mass, foot_length=s.foot_length)
    model = nm.load_model(osim_path, lock=LOCK)
    spec = nm.contact.foot_contact_spec(model, foot_length=s.foot_length)
    contact = nm.ContactSet(model, spec, nm.SupportSurface())
    q0 = balance.double_stance_pose(model, contact, spec, com_offset=COM_OFFSET)
    q_ref, kp, kd, _ = balance.standing_pd(model, contact, q0)  # balance.STANDING_GAINS
    return model, spec, contact, q0, q_ref, kp, kd


def run_neuromech(osim_path: Path, duration: float, repeats: int, ros2_tol: float = 1e-3) -> dict:
    import neuromech as nm
    from neuromech import balance

    model, spec, contact, q0, q_ref, kp, kd = setup(osim_path)
    names = list(model.coordinate_names)

    def closed_loop():
        alloc = balance.muscle_allocation(model)
        return nm.AllocatedController(nm.JointPDController(q_ref, kp, kd), alloc), alloc

    # The static-optimization activations at q0 (the first tick of the closed loop).
    ctrl, alloc = closed_loop()
    nm.simulate(model, ctrl, duration=1e-3, q0=q0, contact=contact, muscles=True)
    a0 = np.clip(np.asarray(alloc.activations), 0.0, 1.0)
    sim_names = list(nm.MuscleDrivenModel(model).muscle_names)

    class Held(nm.Controller):
        def compute(self, t, q, u):
            return np.zeros(model.nu), a0

    out = {"excitations": dict(zip(sim_names, a0.tolist()))}
    # ROS2 (linearly implicit in the contacts, the balance loop's integrator).
    ros2 = {"integrator": "rosenbrock2", "accuracy": ros2_tol, "absolute_tolerance": ros2_tol}
    for label, make, integ in (
        ("open_loop", lambda: (Held(), None), {}),
        ("closed_loop", closed_loop, {}),
        ("open_loop_rosenbrock2", lambda: (Held(), None), ros2),
    ):
        walls, r = [], None
        fall = {} if label.startswith("open_loop") else {"fall_body": "pelvis", "fall_height": 0.6}
        for _ in range(repeats):
            c, _ = make()
            t0 = time.perf_counter()
            r = nm.simulate(
                model,
                c,
                duration=duration,
                q0=q0,
                contact=contact,
                control_rate=1000.0,
                record_every=100,
                muscles=True,
                activations0=a0,
                **fall,
                **integ,
            )
            walls.append(time.perf_counter() - t0)
        out[label] = {
            "times": r.data.time.tolist(),
            "pelvis_ty": r.data.pelvis_ty.tolist(),
            "com": r.data[["com_x", "com_y", "com_z"]].to_numpy().tolist(),
            "wall": walls,
            "status": r.status,
            "message": r.message,
            "end_time": r.end_time,
            "steps": r.steps,
            "evaluations": r.evaluations,
            "final_pelvis_ty": float(r.final_q[names.index("pelvis_ty")]),
            "final_com": r.data[["com_x", "com_y", "com_z"]].iloc[-1].tolist(),
        }
    out["q0"] = dict(zip(names, q0.tolist()))
    out["spheres"] = [
        {"name": s.name, "body": s.body, "location": list(s.location), "radius": s.radius}
        for s in spec.spheres
    ]
    return out


def opensim_worker(request: dict) -> dict:
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(request["model"])
    # The file's own foot contact (default_model's spheres) off: neuromech's side uses
    # foot_contact_spec's ten spheres, added here the same.
    muscles = muscles_only_with_constant_excitations(model, request["excitations"])
    add_contact_spheres(model, request["spheres"], HC, floor="nm_floor")
    state, cset = init_state_at_rest(model, request["q0"], LOCK)
    model.assemble(state)
    for name, e in request["excitations"].items():
        muscles.get(name).setActivation(state, float(e))
    model.equilibrateMuscles(state)
    times, s = [], None
    report = request["report_times"]
    for _ in range(request["repeats"]):
        s = osim.State(state)
        s.setTime(0.0)
        manager = osim.Manager(model)
        manager.setIntegratorAccuracy(1e-6)
        manager.initialize(s)
        pelvis, com = [], []
        t0 = time.perf_counter()
        for t in report:
            if t > 0:
                s = manager.integrate(t)
            model.realizePosition(s)
            pelvis.append(cset.get("pelvis_ty").getValue(s))
            com.append(model.calcMassCenterPosition(s).to_numpy())
        times.append(time.perf_counter() - t0)
    return {
        "wall": np.array(times),
        "pelvis_ty": np.array(pelvis),
        "com": np.array(com),
        "end_time": np.array(s.getTime()),
        "final_pelvis_ty": np.array(cset.get("pelvis_ty").getValue(s)),
        "final_com": model.calcMassCenterPosition(s).to_numpy(),
    }


def main() -> int:
    ap = bench_main_arguments(__doc__.splitlines()[0], duration=0.5)
    ap.add_argument("--rosenbrock2-accuracy", type=float, default=1e-5)
    args = ap.parse_args()
    if serve_bench_worker(args, opensim_worker):
        return 0
    T = args.duration
    with tempfile.TemporaryDirectory(prefix="nm_bench_muscle_") as tmp:
        osim_path = Path(tmp) / "default_model_s1.osim"
        nm_res = run_neuromech(osim_path, T, args.repeats, args.rosenbrock2_accuracy)
        os_res = None
        if not args.no_opensim:
            ans = ask_bench_worker(
                Path(__file__),
                {
                    "model": str(osim_path),
                    "q0": nm_res["q0"],
                    "spheres": nm_res["spheres"],
                    "excitations": nm_res["excitations"],
                    "duration": T,
                    "report_times": nm_res["open_loop"]["times"],
                    "repeats": args.repeats,
                },
                "OpenSim muscle-driven standing worker",
                "nm_bench_muscle_os_",
            )
            if ans is None:
                return 1
            os_res = {k: np.asarray(v).tolist() for k, v in ans.items()}
    print(
        "muscle-driven standing, default model subject 1, 19 DoF, 92 Thelen muscles, "
        f"10 Hunt-Crossley spheres, {T} s simulated, accuracy 1e-6"
    )
    for label in ("open_loop", "closed_loop", "open_loop_rosenbrock2"):
        r = nm_res[label]
        med = float(np.median(r["wall"]))
        print(
            f"  neuromech {label:21s}: median {med:.3f} s wall, real-time factor {T / med:.3f}, "
            f"{r['status']} at {r['end_time']:.3f} s, {r['steps']} steps, "
            f"{r['evaluations']} evaluations, final pelvis_ty {r['final_pelvis_ty']:.4f} m"
        )
    out = {"neuromech": nm_res, "duration": T, "machine": platform.platform()}
    if os_res:
        os_med = float(np.median(os_res["wall"]))
        nm_med = float(np.median(nm_res["open_loop"]["wall"]))
        print(
            f"  OpenSim   open_loop  : median {os_med:.3f} s wall, real-time factor "
            f"{T / os_med:.3f}, reached {os_res['end_time']:.3f} s, final pelvis_ty "
            f"{os_res['final_pelvis_ty']:.4f} m"
        )
        print("  open loop, t [s]: pelvis_ty neuromech / OpenSim [m], |CoM difference| [mm]")
        nl = nm_res["open_loop"]
        for k, t in enumerate(nl["times"]):
            dc = np.linalg.norm(np.subtract(nl["com"][k], os_res["com"][k]))
            print(
                f"    {t:.2f}: {nl['pelvis_ty'][k]:.4f} / {os_res['pelvis_ty'][k]:.4f}, "
                f"{dc * 1e3:.2e}"
            )
        print(f"  ratio OpenSim/neuromech wall time (open loop): {os_med / nm_med:.1f}")
        nr = nm_res["open_loop_rosenbrock2"]
        ros_med = float(np.median(nr["wall"]))
        dc = max(
            float(np.linalg.norm(np.subtract(nr["com"][k], os_res["com"][k])))
            for k in range(len(nr["times"]))
        )
        print(
            f"  ratio OpenSim/neuromech rosenbrock2 wall time (open loop): {os_med / ros_med:.1f}"
            f" (CoM within {dc * 1e3:.2e} mm of OpenSim's at every 0.1 s)"
        )
        out["opensim"] = os_res
    save_bench_results(HERE, "bench_muscle_standing", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
