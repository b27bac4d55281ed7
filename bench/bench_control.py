#!/usr/bin/env python
"""Task-space control benchmark: one support-consistent three-task step, neuromech vs Pinocchio.

Usage::

    .venv/bin/python bench/bench_control.py [--repeats N] [--poses P] [--seed S] [--no-pinocchio]

The model is gait2392 reduced to the 19-DoF balance model (hip rotation and mtp locked at 0)
with the knee's spline coupling replaced by a pin joint (the two knee translations frozen at their
value at knee angle 0), built twice from the same .osim text: by neuromech, and as a Pinocchio
model (PyPI ``pin``) with the same tree, joint axes, frames and inertias (checked: mass matrix,
mass center and frames agree to rounding at random poses). The step: the right foot stands on
three contact points, tasks CoM (3), left-foot station (3) and torso orientation (3) in that
priority; it computes M, b + g, the contact Jacobian, Ns, Phi*, the support-consistent task
Jacobians, the priority recursion, torques and contact forces (Sentis, Park & Khatib 2010).

Columns (median per step over P seeded random states x N repeats):
  (a) neuromech C++ (``_core._bench_support_consistent``: setState + compute in a C++ loop),
  (b) neuromech from Python (``SupportConsistentControl.compute``),
  (c) Pinocchio's kernels (FK, Jacobians, CRBA, nonLinearEffects, computeMinverse, frame
      Jacobians/accelerations) called from Python plus the same algebra in NumPy,
  (d) Pinocchio's kernel calls alone (a lower bound for the Pinocchio side from Python).
Both implementations' torques and contact forces are compared at every state.
Results go to ``bench/results/bench_control-<time>.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import neuromech as nm
from neuromech import _core, control

HERE = Path(__file__).resolve().parent
LOCKED = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
FOOT = [[0.0, -0.01, 0.0], [0.17, -0.01, 0.04], [0.17, -0.01, -0.04]]


# --------------------------------------------------------------------------------------------
# The reduced model text: knee translations frozen (spline -> constant at knee angle 0).


def reduced_osim_text(path: Path) -> str:
    text = path.read_text()
    root = ET.fromstring(text)
    for joint in root.iter("CustomJoint"):
        if joint.get("name") not in ("knee_r", "knee_l"):
            continue
        for ax in joint.iter("TransformAxis"):
            spline = ax.find("SimmSpline")
            if spline is None:
                continue
            x = np.array(spline.find("x").text.split(), float)
            y = np.array(spline.find("y").text.split(), float)
            value = float(np.interp(0.0, x, y))
            ax.remove(spline)
            const = ET.SubElement(ax, "Constant", name="function")
            ET.SubElement(const, "value").text = repr(value)
            ax.find("coordinates").text = ""
    return ET.tostring(root, encoding="unicode")


# --------------------------------------------------------------------------------------------
# Pinocchio model from the same .osim text (CustomJoints as composite joints).


def _vec(el, tag, n=3):
    return np.array(el.find(tag).text.split(), float)[:n]


def _rot_xyz(a):
    # OpenSim frame orientation: body-fixed X-Y-Z angles.
    import pinocchio as pin

    return (
        pin.utils.rpyToMatrix(a[0], 0, 0)
        @ pin.utils.rpyToMatrix(0, a[1], 0)
        @ pin.utils.rpyToMatrix(0, 0, a[2])
    )


def _axis_angle(axis, angle):
    import pinocchio as pin

    return pin.AngleAxis(angle, axis / np.linalg.norm(axis)).matrix()


def build_pinocchio(text: str, locked: list[str]):
    import pinocchio as pin

    root = ET.fromstring(text)
    model_el = root.find("Model")
    pm = pin.Model()
    pm.gravity.linear = _vec(model_el, "gravity")
    bodies = {}
    for b in model_el.find("BodySet/objects"):
        inertia = np.array(b.find("inertia").text.split(), float)
        Ic = np.array(
            [
                [inertia[0], inertia[3], inertia[4]],
                [inertia[3], inertia[1], inertia[5]],
                [inertia[4], inertia[5], inertia[2]],
            ]
        )
        bodies[b.get("name")] = pin.Inertia(float(b.find("mass").text), _vec(b, "mass_center"), Ic)
    where = {"ground": (0, pin.SE3.Identity())}  # body -> (pinocchio joint, X_joint_body)
    coords = []  # neuromech coordinate names in Pinocchio q order
    for j in model_el.find("JointSet/objects"):
        frames = {}
        for f in j.findall("frames/PhysicalOffsetFrame"):
            parent = f.find("socket_parent").text.split("/")[-1]
            X = pin.SE3(_rot_xyz(_vec(f, "orientation")), _vec(f, "translation"))
            frames[f.get("name")] = (parent, X)

        def frame(name, frames=frames):
            if name in frames:
                return frames[name]
            return name.split("/")[-1], pin.SE3.Identity()

        pbody, X_PF = frame(j.find("socket_parent_frame").text)
        cbody, X_BM = frame(j.find("socket_child_frame").text)
        pj, X_JP = where[pbody]
        pending = X_JP * X_PF
        subs = []  # (joint model, placement) of the variable sub-joints
        axes = {ax.get("name"): ax for ax in j.find("SpatialTransform")}
        t_const = np.zeros(3)
        for name in ("translation1", "translation2", "translation3"):
            ax = axes[name]
            c = (ax.find("coordinates").text or "").split()
            a = _vec(ax, "axis")
            fn = ax[-1]
            if c and c[0] not in locked:
                assert fn.tag == "LinearFunction" and fn.find("coefficients").text.split() == [
                    "1",
                    "0",
                ]
                subs.append((pin.JointModelPrismaticUnaligned(a / np.linalg.norm(a)), c[0]))
            else:
                val = float(fn.find("value").text) if fn.tag == "Constant" else 0.0
                t_const += val * a
        pending = pending * pin.SE3(np.eye(3), t_const)
        trans_subs = subs
        subs = []
        rot_pending = pin.SE3.Identity()
        rot_subs = []
        for name in ("rotation1", "rotation2", "rotation3"):
            ax = axes[name]
            c = (ax.find("coordinates").text or "").split()
            a = _vec(ax, "axis")
            fn = ax[-1]
            if c and c[0] not in locked:
                assert fn.tag == "LinearFunction" and fn.find("coefficients").text.split() == [
                    "1",
                    "0",
                ]
                rot_subs.append(
                    (pin.JointModelRevoluteUnaligned(a / np.linalg.norm(a)), c[0], rot_pending)
                )
                rot_pending = pin.SE3.Identity()
            else:
                val = float(fn.find("value").text) if fn.tag == "Constant" else 0.0
                rot_pending = rot_pending * pin.SE3(_axis_angle(a, val), np.zeros(3))
        subs = [(jm, c, pin.SE3.Identity()) for jm, c in trans_subs] + rot_subs
        X_MB = X_BM.inverse()
        if not subs:  # weld: merge into the parent joint
            X_JB = pending * rot_pending * X_MB
            pm.appendBodyToJoint(pj, bodies[cbody], X_JB)
            where[cbody] = (pj, X_JB)
            continue
        if len(subs) == 1:
            jm, c, pl = subs[0]
            jid = pm.addJoint(pj, jm, pending * pl, j.get("name"))
        else:
            comp = pin.JointModelComposite()
            for jm, _c, pl in subs:
                comp.addJoint(jm, pl)
            jid = pm.addJoint(pj, comp, pending, j.get("name"))
        coords += [c for _, c, _ in subs]
        X_JB = rot_pending * X_MB
        pm.appendBodyToJoint(jid, bodies[cbody], X_JB)
        where[cbody] = (jid, X_JB)
    return pm, where, coords


# --------------------------------------------------------------------------------------------
# The step with Pinocchio + NumPy (the algorithm of cpp/src/control/support_consistent.cpp).


def pinv_psd(a, tol=1e-10):
    w, v = np.linalg.eigh(a)
    keep = w > tol * max(w.max(), 0.0)
    return (v[:, keep] / w[keep]) @ v[:, keep].T, int(keep.sum())


class PinocchioStep:
    def __init__(self, pm, where, stance, swing_body, swing_station, torso):
        import pinocchio as pin

        self.pin = pin
        self.m = pm
        self.frames = []
        for k, (b, s) in enumerate(stance):
            j, X = where[b]
            self.frames.append(
                pm.addFrame(
                    pin.Frame(f"contact{k}", j, X * pin.SE3(np.eye(3), np.array(s)), pin.OP_FRAME)
                )
            )
        j, X = where[swing_body]
        self.swing = pm.addFrame(
            pin.Frame("swing", j, X * pin.SE3(np.eye(3), np.array(swing_station)), pin.OP_FRAME)
        )
        j, X = where[torso]
        self.torso = pm.addFrame(pin.Frame("torso", j, X, pin.OP_FRAME))
        self.d = pm.createData()
        self.zero = np.zeros(pm.nv)

    def kernels(self, q, v):
        pin, m, d = self.pin, self.m, self.d
        W = pin.LOCAL_WORLD_ALIGNED
        pin.forwardKinematics(m, d, q, v, self.zero)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        pin.crba(m, d, q)
        nle = pin.nonLinearEffects(m, d, q, v)
        minv = pin.computeMinverse(m, d, q)
        jc = pin.jacobianCenterOfMass(m, d, q, False)
        pin.centerOfMass(m, d, q, v, self.zero)
        js = [pin.getFrameJacobian(m, d, f, W)[:3] for f in self.frames]
        jsdu = [pin.getFrameClassicalAcceleration(m, d, f, W).linear for f in self.frames]
        jf = pin.getFrameJacobian(m, d, self.swing, W)
        af = pin.getFrameClassicalAcceleration(m, d, self.swing, W).linear
        jt = pin.getFrameJacobian(m, d, self.torso, W)
        at = pin.getFrameAcceleration(m, d, self.torso, W).angular
        return nle, minv, jc, d.acom[0], js, jsdu, jf[:3], af, jt[3:], at

    def step(self, q, v, xdd, act):
        nle, minv, jc, ac, js, jsdu, jf, af, jt, at = self.kernels(q, v)
        minv = np.triu(minv) + np.triu(minv, 1).T
        Js = np.vstack(js)
        jsd = np.concatenate(jsdu)
        y = minv @ nle
        Xs = minv @ Js.T
        Ls, _ = pinv_psd(Js @ Xs)
        XsL = Xs @ Ls
        fs0 = Ls @ (Js @ y - jsd)
        qdd0 = -y + Xs @ fs0
        Xa = minv[:, act]
        UXs = Xs[act]
        phi = Xa[act] - XsL[act] @ UXs.T
        phinv, _ = pinv_psd(phi)
        n = len(act)
        N = np.eye(n)
        gamma = np.zeros(n)
        for J, jdu, a in ((jc, ac, xdd[0]), (jf, af, xdd[1]), (jt, at, xdd[2])):
            X = minv @ J.T
            X = X - XsL @ (Js @ X)
            psiT = X[act]
            jstar = psiT.T @ phinv
            c = jdu + J @ qdd0
            wjpt = N @ psiT
            jp = jstar @ N
            lam, _ = pinv_psd(jstar @ wjpt)
            f = lam @ (a - c - psiT.T @ gamma)
            gamma = gamma + jp.T @ f
            N = N - (wjpt @ lam) @ jp
        fs = fs0 - Ls @ (UXs.T @ gamma)
        return gamma, fs


# --------------------------------------------------------------------------------------------


def median_us(samples_ns):
    return float(np.median(samples_ns)) / 1e3


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--poses", type=int, default=20)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--no-pinocchio", action="store_true")
    args = ap.parse_args()

    path = nm.shared_data_dir() / "opensim" / "gait2392" / "gait2392_thelen2003muscle.osim"
    text = reduced_osim_text(path)
    spec = nm.read_osim_string(text, "gait2392_pinknee.osim")
    model = nm.Model(spec.lock_coordinates(LOCKED, [0.0] * len(LOCKED)))
    assert model.nu == 19, model.nu
    names = list(model.coordinate_names)
    swing_station = model.body_mass_center("calcn_l")
    tasks = [
        control.ComTask(model),
        control.StationTask(model, "calcn_l", swing_station),
        control.OrientationTask(model, "torso"),
    ]
    stance = [("calcn_r", p) for p in FOOT]
    ctrl = control.SupportConsistentControl(model, stance, tasks)
    act = ctrl.actuated

    rng = np.random.default_rng(args.seed)
    lo = np.maximum(model.range_min, np.where(model.coordinate_is_rotational, -0.8, -0.3))
    hi = np.minimum(model.range_max, np.where(model.coordinate_is_rotational, 0.8, 0.3))
    Q = rng.uniform(lo, hi, (args.poses, model.nq))
    U = rng.uniform(-1, 1, (args.poses, model.nu))
    for i in range(args.poses):  # stance-foot points at rest (Js u = 0), as on the ground
        js = np.vstack([model.station_jacobian(Q[i], b, np.array(p)) for b, p in stance])
        U[i] -= np.linalg.pinv(js) @ (js @ U[i])
    XDD = rng.uniform(-1, 1, (args.poses, 9))
    xdd_list = [[x[0:3], x[3:6], x[6:9]] for x in XDD]

    # (a) C++ loop, (b) Python calls.
    _core._bench_support_consistent(ctrl, Q, U, XDD, 5)  # warm-up
    a = _core._bench_support_consistent(ctrl, Q, U, XDD, args.repeats)
    samples = []
    for _ in range(max(1, args.repeats // 4)):
        for i in range(args.poses):
            t0 = time.perf_counter_ns()
            ctrl.compute(Q[i], U[i], xdd_list[i])
            samples.append(time.perf_counter_ns() - t0)
    res = {
        "model": "gait2392 19 DoF, knee as pin joint",
        "nu": model.nu,
        "actuated": len(act),
        "contact_points": len(stance),
        "poses": args.poses,
        "repeats": args.repeats,
        "neuromech_cpp_us": a["median_ns"] / 1e3,
        "neuromech_cpp_iqr_us": [a["q25_ns"] / 1e3, a["q75_ns"] / 1e3],
        "neuromech_python_us": median_us(samples),
        "machine": platform.platform(),
        "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }

    if not args.no_pinocchio:
        import pinocchio as pin

        pm, where, pcoords = build_pinocchio(text, LOCKED)
        perm = [names.index(c) for c in pcoords]  # q_pin = q_nm[perm]
        assert sorted(perm) == list(range(model.nu)), (pcoords, names)
        ps = PinocchioStep(pm, where, stance, "calcn_l", swing_station, "torso")
        act_pin = [perm.index(k) for k in act]  # actuated DoF in Pinocchio order, nm's order
        # Same model: M, CoM, frames.
        err_M = err_com = err_frame = err_tau = err_fs = 0.0
        for i in range(args.poses):
            qp, up = Q[i][perm], U[i][perm]
            M = pin.crba(pm, ps.d, qp)
            M = np.triu(M) + np.triu(M, 1).T
            Mn = model.mass_matrix(Q[i])[np.ix_(perm, perm)]
            err_M = max(err_M, np.abs(M - Mn).max() / np.abs(Mn).max())
            com = pin.centerOfMass(pm, ps.d, qp)
            err_com = max(err_com, np.abs(com - model.center_of_mass(Q[i])).max())
            pin.framesForwardKinematics(pm, ps.d, qp)
            for f, (b, s) in zip(ps.frames, stance):
                err_frame = max(
                    err_frame,
                    np.abs(
                        ps.d.oMf[f].translation - model.station_position(Q[i], b, np.array(s))
                    ).max(),
                )
            gamma, fs = ps.step(qp, up, xdd_list[i], act_pin)
            tau = ctrl.compute(Q[i], U[i], xdd_list[i])
            err_tau = max(err_tau, np.abs(gamma - tau[act]).max() / max(1.0, np.abs(tau).max()))
            err_fs = max(
                err_fs, np.abs(fs - ctrl.contact_forces).max() / max(1.0, np.abs(fs).max())
            )
        res.update(
            same_model_rel_err_M=err_M,
            same_model_err_com_m=err_com,
            same_model_err_contact_frames_m=err_frame,
            same_result_rel_err_torque=err_tau,
            same_result_rel_err_contact_forces=err_fs,
        )
        ps_samples, k_samples = [], []
        for _ in range(max(1, args.repeats // 4)):
            for i in range(args.poses):
                qp, up = Q[i][perm], U[i][perm]
                t0 = time.perf_counter_ns()
                ps.step(qp, up, xdd_list[i], act_pin)
                t1 = time.perf_counter_ns()
                ps.kernels(qp, up)
                t2 = time.perf_counter_ns()
                ps_samples.append(t1 - t0)
                k_samples.append(t2 - t1)
        res["pinocchio_python_numpy_us"] = median_us(ps_samples)
        res["pinocchio_kernels_only_us"] = median_us(k_samples)
        res["pinocchio_version"] = pin.__version__
        res["ratio_pinocchio_step_over_neuromech_cpp"] = (
            res["pinocchio_python_numpy_us"] / res["neuromech_cpp_us"]
        )
        res["ratio_pinocchio_kernels_over_neuromech_cpp"] = (
            res["pinocchio_kernels_only_us"] / res["neuromech_cpp_us"]
        )

    print(
        f"support-consistent 3-task step, {res['model']} ({res['nu']} DoF, {res['actuated']} actuated,"
    )
    print(
        f"  {res['contact_points']} contact points), {args.poses} states x {args.repeats} repeats; median per step:"
    )
    print(
        f"  (a) neuromech C++ loop          {res['neuromech_cpp_us']:8.2f} us  "
        f"(IQR {res['neuromech_cpp_iqr_us'][0]:.2f}-{res['neuromech_cpp_iqr_us'][1]:.2f})"
    )
    print(f"  (b) neuromech from Python       {res['neuromech_python_us']:8.2f} us")
    if "pinocchio_python_numpy_us" in res:
        print(
            f"  (c) Pinocchio {res['pinocchio_version']} + NumPy      {res['pinocchio_python_numpy_us']:8.2f} us"
            f"   ratio (c)/(a) = {res['ratio_pinocchio_step_over_neuromech_cpp']:.2f}"
        )
        print(
            f"  (d) Pinocchio kernels only      {res['pinocchio_kernels_only_us']:8.2f} us"
            f"   ratio (d)/(a) = {res['ratio_pinocchio_kernels_over_neuromech_cpp']:.2f}"
        )
        print(
            f"  same model: M rel err {res['same_model_rel_err_M']:.1e}, CoM {res['same_model_err_com_m']:.1e} m, "
            f"contact frames {res['same_model_err_contact_frames_m']:.1e} m"
        )
        print(
            f"  same result: torque rel err {res['same_result_rel_err_torque']:.1e}, "
            f"contact forces rel err {res['same_result_rel_err_contact_forces']:.1e}"
        )
    out = HERE / "results" / f"bench_control-{time.strftime('%Y%m%d-%H%M%S')}.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(res, indent=2))
    print(f"written {out.relative_to(HERE.parent)}")


if __name__ == "__main__":
    main()
