"""Muscle-driven closed loop (issues 7 and 8): the 19-DoF default model (subject 1; hip rotation
and mtp locked) standing on both feet on ten Hunt-Crossley spheres with its 92 Thelen muscles
driven by the excitations of a static-optimization allocation (rigid-tendon physiology, 1 N m
reserves) of a PD posture torque with the standing torques as feed-forward, control at 1 kHz
(zero-order hold), activation dynamics and fiber lengths integrated with q and u. Also: a
Python controller returning (tau, excitations) gives the C++ controller's numbers, and the
muscle-driven derivative of the 19-DoF model equals the torque-driven forward dynamics with
tau = R^T F_T computed separately from the PathSet and MuscleSet."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest

import neuromech as nm
from neuromech import _core, balance, default_model

G = 9.80665
DURATION = 0.4


@pytest.fixture(scope="module")
def standing():
    s = balance.SUBJECT_1
    model = default_model.build_model(
        s.height, s.mass, foot_length=s.foot_length, lock=default_model.LOCK_19DOF
    )
    spec = nm.contact.foot_contact_spec(model, foot_length=s.foot_length)
    contact = nm.ContactSet(model, spec, nm.SupportSurface())
    # The static-equilibrium pose (as tests/python/test_default_model_standing.py).
    q0 = balance.double_stance_pose(model, contact, spec, depth=None)
    return model, contact, q0


def standing_controller(model: nm.Model, contact: nm.ContactSet, q0: np.ndarray):
    """PD posture torques toward q0 plus the static standing torques (inverse dynamics at q0
    at rest with the contact forces there), as a PD law whose reference is shifted by
    tau_ff / kp, then static optimization to the 92 activations."""
    q_ref, kp, kd, tau_ff = balance.standing_pd(model, contact, q0)
    pd = nm.JointPDController(q_ref, kp, kd, "posture_pd")
    allocation = balance.muscle_allocation(model)
    return nm.AllocatedController(pd, allocation), allocation, tau_ff


def test_muscle_driven_derivative_is_torque_driven_dynamics_of_muscle_forces(standing) -> None:
    model, _, q0 = standing
    md = nm.MuscleDrivenModel(model)
    assert md.num_muscles == 92 and md.nq == 19
    rng = np.random.default_rng(19)
    x = np.asarray(md.default_state())
    x[: md.nq] = q0 + rng.uniform(-0.05, 0.05, md.nq)
    x[md.nq : md.nq + md.nu] = rng.uniform(-0.3, 0.3, md.nu)
    e = rng.uniform(0.05, 0.6, md.num_muscles)
    x[md.nq + md.nu : md.nq + md.nu + md.num_muscles] = e
    x = np.asarray(md.equilibrate(x, e))
    xdot = np.asarray(md.derivative(0.0, x, e))
    q, u = x[: md.nq], x[md.nq : md.nq + md.nu]
    # Separately: moment arms of the PathSet, tendon forces of the MuscleSet at the MTU lengths
    # and speeds, then the rigid-body forward dynamics with tau = R^T F_T.
    paths, mset = _core.PathSet(model), _core.MuscleSet(model)
    assert list(paths.names) == list(md.muscle_names) == list(mset.names)
    R = np.asarray(paths.moment_arms(model, q))
    lmt = np.asarray(paths.lengths(model, q))
    v = -R @ u
    fibers = x[md.nq + md.nu + md.num_muscles :]
    acts = x[md.nq + md.nu : md.nq + md.nu + md.num_muscles]
    f = np.asarray(mset.state(lmt, v, acts, fibers)["tendon_force"])
    qdd = np.asarray(model.forward_dynamics(q, u, R.T @ f))
    np.testing.assert_allclose(xdot[: md.nq], u, rtol=0, atol=0)
    np.testing.assert_allclose(xdot[md.nq : md.nq + md.nu], qdd, rtol=1e-9, atol=1e-9)


class Replay(nm.Controller):
    """Returns the recorded torques and excitations of the tick at time t."""

    def __init__(self, times: np.ndarray, tau: np.ndarray, excitations: np.ndarray) -> None:
        super().__init__()
        self.times, self.tau, self.excitations = times, tau, excitations

    def compute(self, t, q, u):
        k = int(np.argmin(np.abs(self.times - t)))
        return self.tau[k], self.excitations[k]


def test_default_model_stands_muscle_driven(standing) -> None:
    model, contact, q0 = standing
    ctrl, allocation, _ = standing_controller(model, contact, q0)
    kwargs = dict(
        q0=q0,
        contact=contact,
        control_rate=1000.0,
        fall_body="pelvis",
        fall_height=0.6,
        muscles=True,
    )
    t0 = time.perf_counter()
    r = nm.simulate(model, ctrl, duration=DURATION, **kwargs)
    seconds = time.perf_counter() - t0
    assert r.status == "completed", r.message
    d = r.data
    names = list(model.coordinate_names)
    muscles = list(nm.MuscleDrivenModel(model).muscle_names)
    assert list(_core.PathSet(model).names) == muscles  # the allocation's order
    excitations = d[[f"{m}.excitation" for m in muscles]].to_numpy()
    activations = d[[f"{m}.activation" for m in muscles]].to_numpy()
    assert len(d) == 401 and r.final_state.shape == (19 + 19 + 92 + 92,)
    weight = model.total_mass * G
    end = d[d.time > DURATION - 0.1]
    grf = end.foot_r_force_y + end.foot_l_force_y
    ty = names.index("pelvis_ty")
    pelvis_drift = float((d.pelvis_ty - q0[ty]).abs().max())
    com = d[["com_x", "com_z"]].to_numpy()
    com_drift = float(np.linalg.norm(com - com[0], axis=1).max())
    print(
        f"muscle-driven standing {DURATION} s in {seconds:.1f} s ({r.steps} steps, "
        f"{r.evaluations} evaluations): pelvis drift {pelvis_drift * 1e3:.2f} mm, CoM drift "
        f"{com_drift * 1e3:.1f} mm, GRF/weight {grf.mean() / weight:.4f}, max excitation "
        f"{excitations.max():.3f}, max reserve {allocation.max_reserve:.3f} N m"
    )
    # Measured (subject 1, static-equilibrium pose): pelvis drift 2.27 mm, CoM drift 12.7 mm (no
    # CoM feedback; from the pose -4.5 cm off equilibrium it was 0.75 mm and 38 mm), GRF/weight
    # 1.007 over the last 0.1 s.
    assert pelvis_drift < 0.004
    assert com_drift < 0.03
    np.testing.assert_allclose(grf.mean(), weight, rtol=0.02)
    assert end.foot_r_force_y.min() > weight / 3 and end.foot_l_force_y.min() > weight / 3
    # Static optimization feasible at every tick, excitations in [0, 1], reserves small.
    assert allocation.steps == 401 and allocation.failures == 0
    assert allocation.max_residual < 1e-6 and allocation.max_reserve < 1.0
    assert excitations.min() >= 0.0 and excitations.max() <= 1.0
    assert activations.max() <= 1.0 and activations.max() > 0.2
    # Zero-order hold: replaying the recorded controls from Python (the (tau, excitations)
    # form of Controller.compute) reproduces the run.
    head = d[d.time <= 0.1 + 1e-9]
    replay = Replay(
        head.time.to_numpy(),
        head[[f"{n}_tau" for n in names]].to_numpy(),
        head[[f"{m}.excitation" for m in muscles]].to_numpy(),
    )
    r2 = nm.simulate(model, replay, duration=0.1, **kwargs)
    assert r2.status == "completed", r2.message
    np.testing.assert_allclose(r2.data.to_numpy(), head.to_numpy(), rtol=0, atol=1e-12)


def test_locked_default_model_derivative_matches_opensim(tmp_path) -> None:
    """The default model with the 19-DoF coordinates locked through <locked>true</locked>
    (kept in q, held) against OpenSim on the same file (its coordinate locking constraints):
    state derivatives at seeded states; and the same derivative as the welded 19-DoF model."""
    import re

    from opensim_oracle import run_muscle_derivative_oracle

    s = balance.SUBJECT_1
    path = default_model.write_model(
        tmp_path / "locked.osim", s.height, s.mass, foot_length=s.foot_length
    )
    text = path.read_text()
    for name in default_model.LOCK_19DOF:
        text, n = re.subn(
            rf'(<Coordinate name="{name}">.*?)<locked>false</locked>',
            r"\1<locked>true</locked>",
            text,
            count=1,
        )
        assert n == 1, name
    path.write_text(text)
    flagged = nm.load_model(path)
    md = nm.MuscleDrivenModel(flagged)
    assert md.nq == 23
    nq, nu, nm_ = md.nq, md.nu, md.num_muscles
    names = list(flagged.coordinate_names)
    locked = [names.index(n) for n in default_model.LOCK_19DOF]
    free = [i for i in range(nq) if i not in locked]
    rng = np.random.default_rng(23)
    e = rng.uniform(0.05, 0.5, nm_)
    states, xdots = [], []
    for _ in range(3):
        x = np.asarray(md.default_state())
        x[free] += rng.uniform(-0.1, 0.1, len(free))
        x[[nq + i for i in free]] = rng.uniform(-0.5, 0.5, len(free))
        x[nq + nu : nq + nu + nm_] = rng.uniform(0.05, 0.5, nm_)
        x = np.asarray(md.equilibrate(x, e))
        states.append(x)
        xdots.append(np.asarray(md.derivative(0.0, x, e)))
    states, xdots = np.array(states), np.array(xdots)
    osim = run_muscle_derivative_oracle(
        path, list(md.state_names), states, dict(zip(md.muscle_names, e, strict=True))
    )
    ref = osim["derivatives"]
    np.testing.assert_array_equal(xdots[:, [nq + i for i in locked]], 0.0)
    np.testing.assert_allclose(ref[:, [nq + i for i in locked]], 0.0, atol=1e-9)
    udot, udot_ref = xdots[:, nq : nq + nu], ref[:, nq : nq + nu]
    err_u = np.abs(udot - udot_ref).max() / np.abs(udot_ref).max()
    fibers = slice(nq + nu + nm_, None)
    err_f = np.abs(xdots[:, fibers] - ref[:, fibers]).max()
    err_a = np.abs(xdots[:, nq + nu : nq + nu + nm_] - ref[:, nq + nu : nq + nu + nm_]).max()
    print(f"vs OpenSim: udot {err_u:.2e} rel, fiber velocity {err_f:.2e} m/s, adot {err_a:.2e}")
    np.testing.assert_allclose(xdots[:, :nq], ref[:, :nq], rtol=0, atol=1e-12)
    assert err_u < 1e-6
    assert err_f < 1e-6
    assert err_a < 1e-9
    # The welded 19-DoF model (lock=LOCK_19DOF, as the balance platform uses) gives the same.
    welded = nm.load_model(path, lock=default_model.LOCK_19DOF)
    mw = nm.MuscleDrivenModel(welded)
    wnames = list(welded.coordinate_names)
    cols = [names.index(n) for n in wnames]
    for x, xdot in zip(states, xdots, strict=True):
        xw = np.concatenate([x[cols], x[[nq + i for i in cols]], x[nq + nu :]])
        dw = np.asarray(mw.derivative(0.0, xw, e))
        np.testing.assert_allclose(dw[19:38], xdot[[nq + i for i in cols]], rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(dw[38:], xdot[nq + nu :], rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("forward", [False, True])
def test_rigid_tendon_allocation_makes_the_desired_torque_with_the_passive_forces(
    standing, forward
) -> None:
    """Rigid tendons, activation = excitation, and static optimization that counts the muscles'
    forces at zero activation (passive + the minimum activation's force): at rest the muscles'
    generalized force with the allocation's excitations, plus its reserves, equals the desired
    torque (the standing torques from inverse dynamics) to round-off, with OpenSim's force per
    unit activation and with the forward muscles' own forces; with the former the allocation's
    passive torque equals the muscle-driven dynamics' generalized force at the minimum
    activation (with the latter it is the linearization's force there)."""
    model, contact, q0 = standing
    q_ref, kp, kd, tau_ff = balance.standing_pd(model, contact, q0)
    pd = nm.JointPDController(q_ref, kp, kd, "posture_pd")
    allocation = balance.muscle_allocation(model, passive=True, forward_forces=forward)
    assert allocation.forward_forces is forward
    ctrl = nm.AllocatedController(pd, allocation)
    kw = dict(muscles=True, rigid_tendon=True, activation_dynamics=False)
    r = nm.simulate(model, ctrl, duration=0.001, q0=q0, contact=contact, **kw)
    md = nm.MuscleDrivenModel(model, rigid_tendon=True, activation_dynamics=False)
    assert md.num_states == md.nq + md.nu  # no muscle states
    muscles = list(md.muscle_names)
    row = r.data.iloc[0]
    e = row[[f"{m}.excitation" for m in muscles]].to_numpy()
    names = list(model.coordinate_names)
    reserves = row[[f"{n}_tau" for n in names]].to_numpy()
    x = np.concatenate([q0, np.zeros(md.nu)])

    def muscle_force(excitations, x=x):
        """The muscles' generalized force: inverse dynamics of the muscle-driven accelerations
        without contact (M udot + bias = R^T F)."""
        q, u = x[: md.nq], x[md.nq :]
        udot = np.asarray(md.derivative(0.0, x, excitations))[md.nq :]
        return np.asarray(model.inverse_dynamics(q, u, udot))

    mset = _core.MuscleSet(model)
    a_min = np.array([mset.parameters(i)["minimum_activation"] for i in range(len(muscles))])
    # The passive torque is the last tick's (t = 1 ms, the recorded last row).
    last = r.data.iloc[-1]
    x_last = last[names + [f"{n}_u" for n in names]].to_numpy(dtype=float)
    if not forward:
        np.testing.assert_allclose(
            muscle_force(a_min, x_last), allocation.passive_torque, rtol=0, atol=1e-9
        )
    assert np.abs(allocation.passive_torque).max() > 5.0  # passive forces are not negligible
    assert e.min() >= a_min.min() - 1e-15 and e.max() <= 1.0
    act = kp > 0
    total = muscle_force(e) + reserves
    print(
        f"rigid-tendon allocation at rest: max |R^T F + reserves - tau| "
        f"{np.abs(total - tau_ff)[act].max():.2e} N m, max |passive| "
        f"{np.abs(allocation.passive_torque).max():.1f} N m, max reserve "
        f"{np.abs(reserves).max():.3f} N m"
    )
    np.testing.assert_allclose(total[act], tau_ff[act], rtol=0, atol=1e-6)
    assert allocation.failures == 0


@pytest.mark.parametrize("direction", ["anterior", "posterior"])
def test_muscle_driven_single_leg_balance_recovers_from_a_6cm_translation(direction) -> None:
    """Issue 8's end-to-end test (short configuration): the 19-DoF default model (subject 1) on
    its right foot, the task-level balance controller's static optimization of the 92 muscles at
    every control step, the activations driving the muscles (rigid tendons, activation =
    excitation; experiment.MUSCLE_DRIVEN), a 6 cm / 0.4 m/s translation at 0.3 s: no fall, every
    step feasible, activations in [0, 1], reserves below 1 N m, no pelvis forces; and the CoM
    moves as in the torque-driven closed loop of the same controller (independent run)."""
    from neuromech import experiment

    onset, duration = 0.3, 1.3
    setup = balance.single_leg_setup(
        balance.SUBJECT_1, translation=experiment.DIRECTIONS[direction], onset=onset
    )
    alloc = balance.muscle_allocation(setup.model, passive=True)
    ctrl = balance.make_controller(setup, experiment.EXPERIMENT_CONFIG, allocation=alloc)
    t0 = time.perf_counter()
    r = balance.run(setup, ctrl, duration=duration, **experiment.MUSCLE_DRIVEN)
    seconds = time.perf_counter() - t0
    assert r.status == "completed", r.message
    d = r.data
    names = list(setup.model.coordinate_names)
    muscles = list(_core.PathSet(setup.model).names)
    e = d[[f"{m}.excitation" for m in muscles]].to_numpy()
    assert e.min() >= 0.0 and e.max() <= 1.0
    assert alloc.failures == 0 and alloc.steps == 1301
    assert np.isnan(alloc.first_failure_time)
    assert alloc.first_failure_status == _core.QPStatus.optimal
    assert alloc.max_reserve < 1.0
    pelvis = [f"{n}_tau" for n in names if n.startswith("pelvis")]
    assert np.abs(d[pelvis].to_numpy()).max() == 0.0
    ex = balance.com_excursion(r, setup)
    # The same static optimization with the passive forces, re-solved after the run for the
    # torques the loop made (the recorded reserves plus the muscles' generalized forces at the
    # recorded states and excitations): the excitations the loop recorded (a strictly convex QP
    # has one optimum; the loop's is warm-started and stops at its tolerance).
    driven = _core.MuscleDrivenModel(setup.model, rigid_tendon=True, activation_dynamics=False)
    made = d.copy()
    tau_cols = [f"{n}_tau" for n in names]
    order = [muscles.index(m) for m in _core.MuscleSet(setup.model).names]
    for k in range(len(d)):
        x = np.concatenate([d[names].to_numpy()[k], d[[f"{n}_u" for n in names]].to_numpy()[k]])
        driven.compute_muscles(x, e[k, order])
        made.loc[made.index[k], tau_cols] += np.asarray(driven.muscle_generalized_forces())
    post, resid = balance.posthoc_activations(setup.model, made, passive=True)
    assert resid < 1e-6
    # In quiet stance within 2e-3; during the response the optimum is nearly flat along
    # redundant muscles (measured: 0.039 apart at t = 0.396 s, where the two solutions'
    # sums of squares differ by 3e-4 relative), so there within 0.05.
    diff = np.abs(post[muscles].to_numpy() - e)
    assert diff[d.time.to_numpy() < onset].max() < 2e-3
    assert diff.max() < 0.05
    # The torque-driven loop of the same controller (the allocation's muscle torques applied).
    alloc_t = balance.muscle_allocation(setup.model)
    ctrl_t = balance.make_controller(setup, experiment.EXPERIMENT_CONFIG, allocation=alloc_t)
    rt = balance.run(setup, ctrl_t, duration=duration)
    assert rt.status == "completed", rt.message
    com = d[["com_x", "com_z"]].to_numpy()
    com_t = rt.data[["com_x", "com_z"]].to_numpy()
    diff = float(np.linalg.norm(com - com_t, axis=1).max())
    print(
        f"muscle-driven {direction}: {duration} s in {seconds:.1f} s, CoM relative to the "
        f"support max {ex['max'] * 100:.2f} cm, max reserve {alloc.max_reserve:.3f} N m, max "
        f"activation {e.max():.3f}; CoM vs torque-driven max {diff * 1e3:.2f} mm"
    )
    assert diff < 0.005
    assert 0.04 < ex["max"] < 0.08  # the support moved 6 cm under a CoM that follows it
    assert ex["height_drop"] < 0.01


def test_muscle_driven_balance_with_activation_dynamics() -> None:
    """The same loop with the muscles' first-order activation dynamics: the allocation's
    computed-muscle-control excitations (5 ms lead) keep the model up through a 6 cm anterior
    translation; its own activation estimate (held excitations through the activation ODE, RK4)
    equals the simulation's activations (error-controlled integration of the whole state).
    The run starts from the activations of the controller's first torque (starting_activations;
    from the default 0.05 the start-up transient, overlapping the translation at 0.3 s, made
    202 N m of reserve at the stance ankle, measured), which the muscles make: the first tick's
    excitations are those activations (their rate toward a* is zero)."""
    from neuromech import experiment

    onset, duration = 0.3, 1.3
    cfg = experiment.EXPERIMENT_CONFIG
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=onset)
    a0 = balance.starting_activations(setup, cfg)
    alloc = balance.muscle_allocation(
        setup.model, passive=True, activation_lead=experiment.ACTIVATION_LEAD
    )
    alloc.set_initial_activations(a0)
    ctrl = balance.make_controller(setup, cfg, allocation=alloc)
    # Tight explicit integration: the estimate is checked against the integrated activations.
    r = balance.run(
        setup,
        ctrl,
        duration=duration,
        activations0=a0,
        **balance.REFERENCE_INTEGRATION,
        **experiment.MUSCLE_DRIVEN_ACTIVATION,
    )
    muscles = list(_core.PathSet(setup.model).names)
    first = r.data.iloc[0]
    np.testing.assert_allclose(
        first[[f"{m}.excitation" for m in muscles]].to_numpy(dtype=float), a0, rtol=0, atol=1e-9
    )
    assert r.status == "completed", r.message
    last = r.data.iloc[-1]
    assert last.time == pytest.approx(duration)
    sim = last[[f"{m}.activation" for m in muscles]].to_numpy(dtype=float)
    err = float(np.abs(np.asarray(alloc.activation_estimate) - sim).max())
    ex = balance.com_excursion(r, setup)
    print(
        f"muscle-driven with activation dynamics: CoM relative to the support max "
        f"{ex['max'] * 100:.2f} cm, max reserve {alloc.max_reserve:.2f} N m, activation "
        f"estimate error {err:.1e}"
    )
    assert err < 1e-5
    assert alloc.failures == 0 and alloc.max_reserve < 1.0
    assert 0.04 < ex["max"] < 0.08 and ex["height_drop"] < 0.02
    with pytest.raises(ValueError, match="lead must be >= 0"):
        alloc.set_activation_lead(-1.0)
    with pytest.raises(ValueError, match="passive"):
        balance.muscle_allocation(setup.model, activation_lead=0.01)


def test_a_controller_run_twice_gives_the_same_run() -> None:
    """Each run's start (BalanceController.initialize) re-initializes the controller's static
    optimization: the activation estimate of its activation lead starts again from the initial
    activations, so a second run of the same controller object equals the first (to rounding: the
    static optimization's QP starts from its last solution). Before, the second run started
    from the first run's final estimate and its pelvis tilt was 0.09 rad off after 0.15 s."""
    from neuromech import experiment

    cfg = experiment.EXPERIMENT_CONFIG
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=0.05)
    a0 = balance.starting_activations(setup, cfg)
    alloc = balance.muscle_allocation(
        setup.model, passive=True, activation_lead=experiment.ACTIVATION_LEAD
    )
    alloc.set_initial_activations(a0)
    ctrl = balance.make_controller(setup, cfg, allocation=alloc)
    runs, estimates = [], []
    for _ in range(2):
        r = balance.run(
            setup, ctrl, duration=0.15, activations0=a0, **experiment.MUSCLE_DRIVEN_ACTIVATION
        )
        assert r.status == "completed", r.message
        runs.append(r.data)
        estimates.append(np.array(alloc.activation_estimate))
    # The run moved the activations (the estimate's end differs from its start).
    assert np.abs(estimates[0] - a0).max() > 1e-4
    pd.testing.assert_frame_equal(runs[0], runs[1], check_exact=False, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(estimates[0], estimates[1], rtol=0, atol=1e-10)


def test_implicit_integration_of_the_balance_loop_equals_the_explicit_one() -> None:
    """The muscle-driven loops' integrator (balance.MUSCLE_DRIVEN_INTEGRATION: ROS2, linearly
    implicit in the foot contacts, 1e-4) through a 6 cm translation follows the explicit
    Dormand-Prince run at 1e-6, whose steps the stance foot's stick friction limits, with far
    fewer evaluations (at balance.INTEGRATION's 1e-3 the swing ankle drifted 1.1e-2 rad)."""
    from neuromech import experiment

    onset, duration = 0.3, 0.6
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=onset)
    runs = {}
    for name, kw in [
        ("rosenbrock2", balance.MUSCLE_DRIVEN_INTEGRATION),
        (
            "dormand_prince45",
            balance.REFERENCE_INTEGRATION,
        ),
    ]:
        alloc = balance.muscle_allocation(setup.model, passive=True)
        ctrl = balance.make_controller(setup, experiment.EXPERIMENT_CONFIG, allocation=alloc)
        t0 = time.perf_counter()
        r = balance.run(setup, ctrl, duration=duration, **kw, **experiment.MUSCLE_DRIVEN)
        runs[name] = (r, time.perf_counter() - t0)
        assert r.status == "completed", r.message
    (ri, si), (re, se) = runs["rosenbrock2"], runs["dormand_prince45"]
    q = list(setup.model.coordinate_names)
    dq = float(np.abs(ri.data[q].to_numpy() - re.data[q].to_numpy()).max())
    com = ["com_x", "com_y", "com_z"]
    dcom = float(np.abs(ri.data[com].to_numpy() - re.data[com].to_numpy()).max())
    print(
        f"ROS2 {ri.evaluations} evaluations in {si:.2f} s, Dormand-Prince {re.evaluations} in "
        f"{se:.2f} s; max |dq| {dq:.2e}, max |dCoM| {dcom * 1e6:.1f} um"
    )
    assert dcom < 1e-4 and dq < 1e-3
    assert 10 * ri.evaluations < re.evaluations
