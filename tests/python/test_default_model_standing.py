"""Issue 4: the default model's 19-DoF configuration (hip rotation and mtp locked) scaled to the
two subjects of Mansouri et al. 2017 (1.72 m, 68 kg; 1.79 m, 84.5 kg) stands quietly on both
feet (five Hunt-Crossley spheres each, still platform) under a joint torque PD posture
controller for 3 s, from the static-equilibrium double-stance pose (balance.double_stance_pose
with depth=None: feet flat at the depth where the spheres carry the body weight, CoM over the
midpoint of the feet) with the standing torques as feed-forward (balance.standing_pd); static
optimisation of its 92 muscles (rigid-tendon physiology, no reserves) meets the standing joint
torques with activations in [0, 1]."""

from __future__ import annotations

import time

import numpy as np
import pytest

import neuromech as nm
from neuromech import _core, balance, default_model
from neuromech.control import floating_base_dofs
from neuromech.tools.static_optimization import max_isometric_forces, muscle_control_bounds

DURATION = 3.0
G = 9.80665
#: CoM offsets [m] (anterior of the midpoint of the feet's sphere centroids) that must stand.
#: Before the pose was put in static equilibrium (fixed 2 mm depth: the spheres carried 70 N less
#: than the weight of subject 1) and without feed-forward, only offsets near -0.045 m stood.
OFFSETS = (0.0, 0.01, -0.01)
#: PD posture gains: stiffness [N m/rad] and damping [N m s/rad] per joint group; the pelvis is
#: unactuated. Those of tests/python/test_closed_loop.py (gait2392, 19 DoF): the damping is
#: ~0.2 I_eff / dt of each joint (I_eff = 1 / (M^-1)_ii), below the 2 I_eff / dt at which the
#: 1 kHz zero-order hold goes unstable; kp = 1500 keeps the joints within ~0.05 rad of the
#: reference under the standing gravity torques (<= ~60 N m).
GAINS = {
    "hip": (1500.0, 15.0),
    "knee": (1500.0, 15.0),
    "ankle": (1500.0, 2.0),
    "subtalar": (300.0, 1.0),
    "lumbar": (1500.0, 20.0),
}


def posture_controller(model: nm.Model, contact: nm.ContactSet, q0: np.ndarray):
    """PD toward q0 with the static standing torques as feed-forward; also returns them."""
    q_ref, kp, kd, tau_ff = balance.standing_pd(model, contact, q0, GAINS)
    return nm.JointPDController(q_ref, kp, kd, "posture_pd"), tau_ff


def static_optimization(model: nm.Model, q: np.ndarray, tau: np.ndarray):
    """min sum a^2 s.t. R(q)^T (a * F(q)) = tau on the actuated coordinates, a within the
    muscles' control bounds; F the active fiber force at full activation with a rigid tendon
    (OpenSim's use_muscle_physiology) at rest. Returns (activations, max |R^T F a - tau|)."""
    paths = _core.PathSet(model)
    fmax = max_isometric_forces(model)
    names = [n for n in paths.names if n in fmax]
    rows = [paths.names.index(n) for n in names]
    mset = _core.MuscleSet(model)
    order = [mset.index(n) for n in names]
    lmt = np.ones(len(mset.names))
    lmt[order] = paths.lengths(model, q)[rows]
    fopt = _core.InextensibleTendonForce(mset).calc(lmt, np.zeros(len(mset.names)))[order]
    base = set(floating_base_dofs(model))
    act = [i for i in range(model.nu) if i not in base]
    A = (paths.moment_arms(model, q)[rows].T * fopt)[act]
    bounds = muscle_control_bounds(model)
    lo = np.array([bounds[n][0] for n in names])
    hi = np.array([bounds[n][1] for n in names])
    x, res = _core.BoundedQP(len(act), len(names)).solve(A, tau[act], np.ones(len(names)), lo, hi)
    assert res.status == _core.QPStatus.optimal, res.status
    return np.asarray(x), float(np.abs(A @ x - tau[act]).max())


@pytest.mark.parametrize(
    ("subject", "offset"),
    [(balance.SUBJECT_1, o) for o in OFFSETS] + [(balance.SUBJECT_2, 0.0)],
    ids=[f"s1_offset{o:+.2f}" for o in OFFSETS] + ["s2_offset+0.00"],
)
def test_default_model_stands_on_both_feet(subject: balance.Subject, offset: float) -> None:
    model = default_model.build_model(
        subject.height,
        subject.mass,
        foot_length=subject.foot_length,
        lock=default_model.LOCK_19DOF,
    )
    assert model.nq == 19
    spec = nm.contact.foot_contact_spec(model, foot_length=subject.foot_length)
    contact = nm.ContactSet(model, spec, nm.SupportSurface())
    q0 = balance.double_stance_pose(model, contact, spec, depth=None, com_offset=offset)
    # The pose: the ten spheres equally deep (feet flat, within 0.05 mm) and carrying the weight.
    c0 = contact.compute(model, q0, np.zeros(model.nu))
    depth = np.asarray(c0["depth"])
    assert np.ptp(depth) < 5e-5 and 0.001 < depth.mean() < 0.004
    weight = model.total_mass * G
    np.testing.assert_allclose(np.asarray(c0["group_force"])[:, 1].sum(), weight, rtol=1e-6)
    ctrl, tau_ff = posture_controller(model, contact, q0)
    # Static equilibrium at offset 0: the unactuated pelvis needs (almost) no generalized force.
    names = list(model.coordinate_names)
    pelvis = [i for i, n in enumerate(names) if n.startswith("pelvis")]
    if offset == 0.0:
        assert np.abs(tau_ff[pelvis]).max() < 0.5  # N m / N, against m g ~ 700 N
    t0 = time.perf_counter()
    r = nm.simulate(
        model,
        ctrl,
        duration=DURATION,
        q0=q0,
        contact=contact,
        control_rate=1000.0,
        record_every=10,
        fall_body="pelvis",
        fall_height=0.6,
    )
    seconds = time.perf_counter() - t0
    assert r.status == "completed", r.message
    d = r.data
    end = d[d.time > DURATION - 0.2]
    grf = end.foot_r_force_y + end.foot_l_force_y
    ty = names.index("pelvis_ty")
    pelvis_drift = float((d.pelvis_ty - q0[ty]).abs().max())
    com = d[["com_x", "com_z"]].to_numpy()
    com_drift = float(np.linalg.norm(com - com[0], axis=1).max())
    # Standing torques: the PD controller's output at the last recorded tick.
    tau = d[[f"{n}_tau" for n in names]].iloc[-1].to_numpy()
    a, residual = static_optimization(model, r.final_q, tau)
    print(
        f"{subject} offset {offset:+.2f}: {seconds:.1f} s for {DURATION} s; pelvis drift {pelvis_drift * 1e3:.2f} mm, "
        f"CoM drift {com_drift * 1e3:.2f} mm, GRF/weight {grf.iloc[-1] / weight:.4f} "
        f"(r {end.foot_r_force_y.iloc[-1] / weight:.3f}, l {end.foot_l_force_y.iloc[-1] / weight:.3f}), "
        f"max |tau| {np.abs(tau).max():.1f} N m, SO max activation {a.max():.3f}, "
        f"residual {residual:.1e} N m"
    )
    # Quiet at the equilibrium pose (measured: pelvis 0.02 / 0.04 mm, CoM 0.4 / 0.7 mm); 1 cm
    # off it the stiff PD body rocks on its feet (no CoM feedback; measured CoM 29-32 mm) but
    # stays up.
    assert pelvis_drift < (0.001 if offset == 0.0 else 0.005)
    assert com_drift < (0.002 if offset == 0.0 else 0.05)
    np.testing.assert_allclose(grf, weight, rtol=0.02)
    # Both feet loaded, each with at least a third of the weight.
    assert end.foot_r_force_y.min() > weight / 3 and end.foot_l_force_y.min() > weight / 3
    assert a.min() >= 0.0 and a.max() <= 1.0
    assert residual <= 1e-6
