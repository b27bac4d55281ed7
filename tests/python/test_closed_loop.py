"""Closed-loop simulation from Python: a Python controller through the pybind11 trampoline
(same numbers as the C++ JointPDController), a controller returning NaN stops the run with a
status naming it, and the 19-DoF gait2392 model standing on ten Hunt-Crossley spheres under a
torque PD posture controller, platform still and then translating 6 cm at 40 cm/s."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import neuromech as nm

PLANAR = """<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="planar">
<gravity>0 -9.80665 0</gravity><BodySet><objects><Body name="body"><mass>2</mass>
<mass_center>0 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PlanarJoint name="planar"><socket_parent_frame>g</socket_parent_frame>
<socket_child_frame>b</socket_child_frame><coordinates>
<Coordinate name="rz"><default_value>0</default_value></Coordinate>
<Coordinate name="tx"><default_value>0</default_value></Coordinate>
<Coordinate name="ty"><default_value>0.3</default_value></Coordinate></coordinates><frames>
<PhysicalOffsetFrame name="g"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="b"><socket_parent>/bodyset/body</socket_parent></PhysicalOffsetFrame>
</frames></PlanarJoint></objects></JointSet></Model></OpenSimDocument>"""


@pytest.fixture(scope="module")
def planar() -> nm.Model:
    return nm.Model(nm.read_osim_string(PLANAR))


class PythonPD(nm.Controller):
    def __init__(self, q_ref, kp, kd):
        super().__init__()
        self.q_ref, self.kp, self.kd = np.asarray(q_ref), np.asarray(kp), np.asarray(kd)
        self.calls = 0

    def compute(self, t, q, u):
        self.calls += 1
        return self.kp * (self.q_ref - q) - self.kd * u


class BrokenController(nm.Controller):
    def compute(self, t, q, u):
        tau = np.zeros(len(q))
        if t >= 0.05:
            tau[1] = np.nan
        return tau


def test_python_controller_matches_cpp(planar: nm.Model) -> None:
    q_ref = np.array([0.3, -0.1, 0.5])
    kp, kd = np.array([5.0, 40.0, 60.0]), np.array([0.5, 4.0, 3.0])
    py = PythonPD(q_ref, kp, kd)
    a = nm.simulate(planar, py, duration=0.5, control_rate=200)
    b = nm.simulate(planar, nm.JointPDController(q_ref, kp, kd), duration=0.5, control_rate=200)
    assert a.completed and b.completed
    assert py.calls == 101  # t = 0, 5 ms, ..., 0.5 s
    np.testing.assert_allclose(a.data.to_numpy(), b.data.to_numpy(), rtol=0, atol=1e-13)
    # Zero-order hold: the recorded torque is the controller's output at that tick.
    row = a.data.iloc[37]
    q = row[["rz", "tx", "ty"]].to_numpy()
    u = row[["rz_u", "tx_u", "ty_u"]].to_numpy()
    np.testing.assert_allclose(
        row[["rz_tau", "tx_tau", "ty_tau"]].to_numpy(), kp * (q_ref - q) - kd * u, rtol=1e-14
    )


def test_controller_nan_stops_with_its_name(planar: nm.Model) -> None:
    r = nm.simulate(planar, BrokenController(), duration=1.0, control_rate=100)
    assert r.status == "controller_failed"
    assert "BrokenController" in r.message and "'tx'" in r.message, r.message
    assert r.end_time == pytest.approx(0.05)
    assert len(r.data) == 5 and r.data["time"].iloc[-1] == pytest.approx(0.04)
    with pytest.raises(ValueError, match="control rate must be > 0"):
        nm.simulate(planar, BrokenController(), duration=1.0, control_rate=0.0)


@pytest.mark.parametrize("integrator", ["dormand_prince45", "rosenbrock2"])
def test_a_step_budget_per_tick_ends_the_run(planar: nm.Model, integrator: str) -> None:
    """max_steps_per_tick: a run that needs more steps between two ticks than allowed ends
    "integration_failed" at that tick, saying so; a budget the run stays within changes nothing
    (the same record to the bit); a budget < 1 is a ValueError."""
    kp, kd = np.array([5.0, 40.0, 60.0]), np.array([0.5, 4.0, 3.0])  # as the test above
    pd_ = nm.JointPDController(np.array([0.3, -0.1, 0.5]), kp, kd)
    kw = dict(duration=0.2, control_rate=200, integrator=integrator)
    free = nm.simulate(planar, pd_, **kw)
    assert free.completed
    bounded = nm.simulate(planar, pd_, max_steps_per_tick=10_000, **kw)
    np.testing.assert_array_equal(bounded.data.to_numpy(), free.data.to_numpy())
    tight = nm.simulate(planar, pd_, max_steps_per_tick=2, **kw)
    assert tight.status == "integration_failed" and tight.end_time == 0.0
    assert "after 2 steps (maxSteps)" in tight.message, tight.message
    with pytest.raises(ValueError, match="max_steps_per_tick: expected >= 1, got 0"):
        nm.simulate(planar, pd_, max_steps_per_tick=0, **kw)


def test_the_default_step_budget_is_the_tick_over_a_tenth_of_a_microsecond(
    planar: nm.Model,
) -> None:
    """simulate's default budget: the tick's length over MIN_MEAN_STEP, at least 1000 steps. A
    run whose steps must be smaller than that ends "integration_failed" at once instead of
    creeping on (here max_step 1e-8 s at 1 kHz needs 100 000 steps per tick); the healthy run is
    the same to the bit as with an explicit budget of that size."""
    assert nm.default_step_budget(1000.0) == 10_000
    assert nm.default_step_budget(1.0) == 10_000_000
    assert nm.default_step_budget(1e5) == 1000
    with pytest.raises(ValueError, match="control rate must be > 0, got -1.0"):
        nm.default_step_budget(-1.0)
    pd_ = nm.JointPDController(np.array([0.3, -0.1, 0.5]), np.full(3, 5.0), np.full(3, 1.0))
    creep = nm.simulate(planar, pd_, duration=0.01, control_rate=1000, max_step=1e-8)
    assert creep.status == "integration_failed" and creep.end_time == 0.0
    assert "after 10000 steps (maxSteps)" in creep.message, creep.message
    kw = dict(duration=0.05, control_rate=500)
    a = nm.simulate(planar, pd_, **kw)
    b = nm.simulate(planar, pd_, max_steps_per_tick=nm.default_step_budget(500), **kw)
    assert a.completed
    np.testing.assert_array_equal(a.data.to_numpy(), b.data.to_numpy())


def test_delay_line_from_python() -> None:
    d = nm.DelayLine.from_duration(1, 0.06, 500.0)
    out = [d.push(np.array([float(k)]))[0] for k in range(40)]
    assert d.delay_samples == 30
    assert out[:30] == [0.0] * 30 and out[30:] == [float(k) for k in range(10)]
    with pytest.raises(ValueError, match="whole number of control periods"):
        nm.DelayLine.from_duration(1, 0.06, 333.0)


# --------------------------------------------------------------------------------------------
# gait2392, 19 DoF (hip rotation and mtp locked), standing on ten spheres.

LOCK = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]
#: PD posture gains (documented in the README of the test): stiffness [N m/rad] and damping
#: [N m s/rad] per joint group; the pelvis is unactuated. The damping is ~0.2 I_eff / dt of
#: each joint (I_eff = 1/(M^-1)_ii: 0.08 hip, 0.085 knee, 0.011 ankle, 0.005 subtalar,
#: 0.12 lumbar kg m^2), below the 2 I_eff / dt where a 1 kHz zero-order hold goes unstable.
GAINS = {
    "hip": (1500.0, 15.0),
    "knee": (1500.0, 15.0),
    "ankle": (1500.0, 2.0),
    "subtalar": (300.0, 1.0),
    "lumbar": (1500.0, 20.0),
}
LEAN = 0.07  # rad: pelvis tilted forward, ankles dorsiflexed: the mass center over the midfoot


def standing_pose(model: nm.Model, contact: nm.ContactSet, depth: float = 0.002) -> np.ndarray:
    names = list(model.coordinate_names)
    q = np.array(model.default_q)
    q[names.index("pelvis_tilt")] = -LEAN
    q[names.index("ankle_angle_r")] = q[names.index("ankle_angle_l")] = LEAN
    d = contact.compute(model, q, np.zeros(model.nu))["depth"]
    q[names.index("pelvis_ty")] += d.max() - depth
    return q


def posture_controller(model: nm.Model, q_ref: np.ndarray) -> nm.JointPDController:
    kp, kd = np.zeros(model.nu), np.zeros(model.nu)
    for j, name in enumerate(model.coordinate_names):
        for group, (p, d) in GAINS.items():
            if name.startswith(group):
                kp[j], kd[j] = p, d
    return nm.JointPDController(q_ref, kp, kd, "posture_pd")


def test_gait2392_stands_and_rides_the_platform(opensim_data: Path) -> None:
    model = nm.load_model(opensim_data / "gait2392" / "gait2392_thelen2003muscle.osim", lock=LOCK)
    assert model.nq == 19
    onset = 1.5
    surface = nm.SupportSurface(
        nm.TrapezoidalTranslation(0.06, 0.4, 5.0, np.array([1.0, 0, 0]), onset)
    )
    contact = nm.contact.foot_contact_set(model, surface)
    assert contact.group_names == ["foot_r", "foot_l"] and contact.num_forces == 10
    q0 = standing_pose(model, contact)
    # Feet nearly flat (the oblique ankle axis tilts them a little with the lean).
    depth = contact.compute(model, q0, np.zeros(model.nu))["depth"]
    assert depth.max() == pytest.approx(0.002) and np.ptp(depth) < 5e-4
    r = nm.simulate(
        model,
        posture_controller(model, q0),
        duration=3.0,
        q0=q0,
        contact=contact,
        control_rate=1000.0,
        record_every=10,
        fall_body="pelvis",
        fall_height=0.8,
    )
    assert r.status == "completed", r.message
    d = r.data
    weight = model.total_mass * 9.80665
    still = d[(d.time > 0.5) & (d.time < onset)]
    # Standing still: the feet carry the weight, the pelvis stays within 5 mm of its start.
    np.testing.assert_allclose(still.foot_r_force_y + still.foot_l_force_y, weight, rtol=0.02)
    assert (still.pelvis_ty - q0[4]).abs().max() < 0.005
    assert (still.com_x - still.com_x.iloc[0]).abs().max() < 0.02
    # Through the translation: upright (pelvis height within 1.5 cm, trunk lean < 0.1 rad
    # from the start), the feet carried 6 cm by friction, the weight still on the feet.
    assert (d.pelvis_ty - q0[4]).abs().max() < 0.015
    assert (d.pelvis_tilt - q0[0]).abs().max() < 0.1
    assert d.surface_position_x.iloc[-1] == pytest.approx(0.06, abs=1e-15)
    moved = [
        np.asarray(model.body_transform(r.final_q, f"calcn_{s}"))[0, 3]
        - np.asarray(model.body_transform(q0, f"calcn_{s}"))[0, 3]
        for s in "rl"
    ]
    np.testing.assert_allclose(moved, 0.06, atol=0.003)
    late = d[d.time > 2.5]
    np.testing.assert_allclose(late.foot_r_force_y + late.foot_l_force_y, weight, rtol=0.05)


def test_gait2392_passive_drop_matches_opensim(opensim_data: Path) -> None:
    """The 19-DoF model with its ten foot spheres dropped from 2 cm, no control: neuromech's
    run against OpenSim's Manager on the same model (its coordinates locked, the same spheres
    and Hunt-Crossley forces), mass center RMS difference over 0.5 s (it lands at ~0.06 s and collapses)."""
    from opensim_oracle import run_manager_oracle

    path = opensim_data / "gait2392" / "gait2392_thelen2003muscle.osim"
    model = nm.load_model(path, lock=LOCK)
    spec = nm.contact.foot_contact_spec(model, on_support_surface=False)
    contact = nm.ContactSet(model, spec)
    q0 = standing_pose(model, contact, depth=-0.02)
    r = nm.simulate(
        model,
        None,
        duration=0.5,
        q0=q0,
        contact=contact,
        control_rate=100.0,
        accuracy=1e-8,
        absolute_tolerance=1e-10,
    )
    assert r.completed, r.message
    extra = {
        "spheres": [
            {"name": s.name, "body": s.body, "location": list(s.location), "radius": s.radius}
            for s in spec.spheres
        ],
        "material": {
            "stiffness": 1.0e7,
            "dissipation": 3.0,
            "static_friction": 0.8,
            "dynamic_friction": 0.6,
            "viscous_friction": 0.0,
            "transition_velocity": 0.01,
        },
        "lock": LOCK,
    }
    times = r.data.time.to_numpy()
    ref = run_manager_oracle(
        path, list(model.coordinate_names), q0, np.zeros(model.nu), times, 1e-8, contact=extra
    )
    com = r.data[["com_x", "com_y", "com_z"]].to_numpy()
    rms = np.sqrt(np.mean(np.sum((com - ref["com"]) ** 2, axis=1)))
    print(f"passive drop: CoM RMS difference {rms:.2e} m, CoM fell {com[0, 1] - com[-1, 1]:.3f} m")
    assert (r.data.foot_r_force_y > 0).any()  # it landed
    assert rms < 1e-3


def test_measured_loads_and_spring_damper_enter_the_dynamics(opensim_data: Path) -> None:
    """Over a 1 us step from rest, (u(T) - u0) / T is the forward dynamics with the measured
    ground reactions and a spring-damper on the pelvis (Model.forward_dynamics with the same
    body forces), and differs clearly from the dynamics without them."""
    from neuromech import _core

    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    spec = _core.read_external_loads(str(d / "subject01_walk1_grf.xml"))
    table = _core.read_storage(spec.resolved_data_file)
    q0 = np.array(model.default_q)
    pelvis = model.body_index("pelvis")
    p0 = np.asarray(model.body_transform(q0, pelvis))[:3, 3]
    target = p0 + np.array([0.05, -0.02, 0.01])
    spring = nm.PointTrackingSpringDamper(
        model, "pelvis_hold", "pelvis", np.zeros(3), 5000.0, 300.0, np.array([0.0]), target[None, :]
    )
    loads = _core.ExternalLoads(model, spec, table)
    T = 1e-6
    r = nm.simulate(
        model,
        None,
        duration=T,
        q0=q0,
        control_rate=1.0 / T,
        accuracy=1e-12,
        absolute_tolerance=1e-14,
        loads=[spring],
        external_loads=(spec, table),
    )
    assert r.completed, r.message
    bf = np.asarray(loads.body_forces(model, q0, 0.0))
    f = 5000.0 * (target - p0)  # at rest: no damping force
    bf[pelvis, 3:] += f  # applied at the pelvis origin: no moment
    qdd = np.asarray(model.forward_dynamics(q0, np.zeros(model.nu), np.zeros(model.nu), bf))
    np.testing.assert_allclose(r.final_u / T, qdd, rtol=1e-3, atol=1e-3)
    free = np.asarray(model.forward_dynamics(q0, np.zeros(model.nu), np.zeros(model.nu)))
    assert np.abs(free - qdd).max() > 1.0


def test_rosenbrock2_follows_dormand_prince_on_gait2392_riding_the_platform(
    opensim_data: Path,
) -> None:
    """gait2392 (19 DoF, ten Hunt-Crossley spheres) standing under a posture PD through a 6 cm
    translation: ROS2, linearly implicit in the contacts, at 1e-3 follows the explicit
    Dormand-Prince run at 1e-6 (whose steps the stick friction limits) with far fewer
    evaluations; an unknown integrator name is a ValueError naming the choices."""
    model = nm.load_model(opensim_data / "gait2392" / "gait2392_thelen2003muscle.osim", lock=LOCK)
    surface = nm.SupportSurface(
        nm.TrapezoidalTranslation(0.06, 0.4, 5.0, np.array([1.0, 0, 0]), 0.2)
    )
    contact = nm.contact.foot_contact_set(model, surface)
    q0 = standing_pose(model, contact)
    runs = {}
    for name, tol in (("dormand_prince45", (1e-6, 1e-8)), ("rosenbrock2", (1e-3, 1e-3))):
        runs[name] = nm.simulate(
            model,
            posture_controller(model, q0),
            duration=0.8,
            q0=q0,
            contact=contact,
            record_every=10,
            integrator=name,
            accuracy=tol[0],
            absolute_tolerance=tol[1],
        )
        assert runs[name].status == "completed", runs[name].message
    e, i = runs["dormand_prince45"], runs["rosenbrock2"]
    q = list(model.coordinate_names)
    dq = np.abs(e.data[q].to_numpy() - i.data[q].to_numpy()).max()
    dcom = np.abs(
        e.data[["com_x", "com_y", "com_z"]].to_numpy()
        - i.data[["com_x", "com_y", "com_z"]].to_numpy()
    ).max()
    print(
        f"gait2392 platform: DP45 {e.evaluations} evaluations, ROS2 {i.evaluations}; max |dq| {dq:.1e}, max |dCoM| {dcom:.1e} m"
    )
    assert dcom < 1e-4 and dq < 1e-3
    assert 10 * i.evaluations < e.evaluations
    with pytest.raises(
        ValueError, match="expected 'dormand_prince45' or 'rosenbrock2', got 'euler'"
    ):
        nm.simulate(model, None, duration=0.01, q0=q0, integrator="euler")
