"""Task-space control from Python (bind_control.cpp): the support-consistent three-task step on
the 19-DoF gait2392 checked against the model's own kinematics and inverse dynamics."""

from __future__ import annotations

import numpy as np
import pytest

import neuromech as nm
from neuromech import control

LOCKED = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
FOOT = [np.array([0.0, -0.01, 0.0]), np.array([0.17, -0.01, 0.04]), np.array([0.17, -0.01, -0.04])]


@pytest.fixture(scope="module")
def model(opensim_data):
    return nm.load_model(opensim_data / "gait2392" / "gait2392_thelen2003muscle.osim", lock=LOCKED)


def test_psd_inverse_pseudo_inverse() -> None:
    rng = np.random.default_rng(1)
    b = rng.standard_normal((5, 2))
    a = b @ b.T
    x, rank = control.psd_inverse(a)
    assert rank == 2
    np.testing.assert_allclose(x, np.linalg.pinv(a), atol=1e-10)


def test_operational_space_identities(model) -> None:
    rng = np.random.default_rng(2)
    q = model.default_q + rng.uniform(-0.3, 0.3, model.nq)
    u = rng.uniform(-1, 1, model.nu)
    os_ = control.operational_space(model, q, u, control.ComTask(model))
    j, jbar, n = os_["jacobian"], os_["jbar"], os_["nullspace"]
    assert os_["rank"] == 3
    np.testing.assert_allclose(j @ jbar, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(n @ n, n, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(os_["lambda"]) > 0)


def test_support_consistent_step(model) -> None:
    rng = np.random.default_rng(3)
    tasks = [
        control.ComTask(model),
        control.StationTask(model, "calcn_l", model.body_mass_center("calcn_l")),
        control.OrientationTask(model, "torso"),
    ]
    ctrl = control.SupportConsistentControl(model, [("calcn_r", p) for p in FOOT], tasks)
    assert ctrl.actuated == list(range(6, model.nu))
    q = model.default_q + rng.uniform(-0.3, 0.3, model.nq)
    # Speeds with the stance-foot points at rest (Js u = 0), as on the ground.
    js = np.vstack([model.station_jacobian(q, "calcn_r", p) for p in FOOT])
    u = rng.uniform(-1, 1, model.nu)
    u -= np.linalg.pinv(js) @ (js @ u)
    xdd = [rng.uniform(-1, 1, 3) for _ in tasks]
    tau = ctrl.compute(q, u, xdd)
    qdd = ctrl.accelerations
    assert np.all(tau[:6] == 0)
    for t, a in zip(tasks, xdd):
        t.update(model, q, u)
        np.testing.assert_allclose(t.jacobian @ qdd + t.jdot_u, a, atol=1e-9)
    # Contact points do not accelerate; inverse dynamics minus the contact forces gives tau.
    gen = np.zeros(model.nu)
    fs = ctrl.contact_forces.reshape(-1, 3)
    for p, f in zip(FOOT, fs):
        js = model.station_jacobian(q, "calcn_r", p)
        acc = js @ qdd + model.station_jdot_u(q, u, "calcn_r", p)
        np.testing.assert_allclose(acc, 0, atol=1e-9)
        gen += js.T @ f
    tid = model.inverse_dynamics(q, u, qdd)
    np.testing.assert_allclose(tid - gen, tau, atol=1e-8 * max(1.0, np.abs(tid).max()))
    # Swapping priorities keeps feasible tasks exact.
    ctrl.priority_order = [2, 0, 1]
    ctrl.compute(q, u, xdd)
    assert ctrl.recursion["ranks"] == [3, 3, 3]


def test_support_limits_keep_the_forces_in_the_friction_pyramids(model) -> None:
    """SupportConsistentControl.limit_support (C++ SupportWrenchLimits) at rest on three points
    of the right foot placed around the CoM's vertical: a feasible demand is left as it is; a
    4 m/s^2 forward CoM demand makes the welded foot pull, and the limited solution's forces lie
    in the pyramids while the model's own inverse dynamics with them reproduces its torques (the
    pelvis unactuated) and the contact points stay still."""
    q = model.default_q.copy()
    q[model.coordinate_index("knee_angle_l")] = -0.8
    u = np.zeros(model.nu)
    com = np.asarray(model.center_of_mass(q))
    heel = np.asarray(model.station_position(q, "calcn_r", np.zeros(3)))
    # The foot is level in the default pose: ground offsets are foot-frame offsets.
    c = np.array([com[0] - heel[0], -0.01, com[2] - heel[2]])
    pts = [c + np.array(o) for o in ((-0.10, 0, 0), (0.08, 0, 0.04), (0.08, 0, -0.04))]
    tasks = [control.ComTask(model), control.OrientationTask(model, "torso")]
    ctrl = control.SupportConsistentControl(model, [("calcn_r", p) for p in pts], tasks)
    ctrl.compute(q, u, [np.zeros(3), np.zeros(3)])
    same = ctrl.limit_support([1e4, 1.0])
    assert not same["limited"]
    np.testing.assert_array_equal(same["torque"], ctrl.torque)
    ctrl.compute(q, u, [np.array([4.0, 0.0, 0.0]), np.zeros(3)])
    assert ctrl.contact_forces.reshape(-1, 3)[:, 1].min() < 0  # the welded foot pulls
    lim = ctrl.limit_support([1e4, 1.0], friction=0.6, min_load=10.0)
    assert lim["limited"] and lim["status"] == 0
    f = lim["contact_forces"].reshape(-1, 3)
    weight = model.total_mass * 9.80665
    assert (f[:, 1] >= 10.0 - 1e-9 * weight).all()
    assert (np.abs(f[:, 0]) + np.abs(f[:, 2]) <= 0.6 * f[:, 1] + 1e-9 * weight).all()
    qdd, tau = lim["accelerations"], lim["torque"]
    gen = np.zeros(model.nu)
    for p, fk in zip(pts, f):
        js = model.station_jacobian(q, "calcn_r", p)
        np.testing.assert_allclose(
            js @ qdd + model.station_jdot_u(q, u, "calcn_r", p), 0, atol=1e-9
        )
        gen += js.T @ fk
    tid = model.inverse_dynamics(q, u, qdd)
    np.testing.assert_allclose(tid - gen, tau, atol=1e-8 * np.abs(tid).max())
    assert np.all(tau[:6] == 0)
    # The CoM still accelerates forward, less than asked (the CoP cannot pass the forefoot).
    tasks[0].update(model, q, u)
    cdd = tasks[0].jacobian @ qdd + tasks[0].jdot_u
    assert 0 < cdd[0] < 4.0
    assert lim["task_cost"] > 0
    with pytest.raises(ValueError, match="1 task weights for 2 tasks"):
        ctrl.limit_support([1.0])
