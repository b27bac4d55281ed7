"""Single-leg balance with the task-level controller (Mansouri et al. 2017) on the default model
scaled to subject 1 (1.72 m, 68 kg, 19 DoF, five spheres per foot): a statically consistent
single-leg pose, the closed loop through a 6 cm / 40 cm/s anterior and posterior platform
translation, CoM held in space with the pelvis unactuated."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import scipy.optimize

import neuromech as nm
from neuromech import balance

ONSET = 0.3
DURATION = 1.8


@pytest.fixture(scope="module")
def still() -> balance.BalanceSetup:
    return balance.single_leg_setup(balance.SUBJECT_1, translation=0.0)


def test_single_leg_pose_is_statically_consistent(still: balance.BalanceSetup) -> None:
    model, q0 = still.model, still.q0
    assert model.nq == 19
    assert model.total_mass == pytest.approx(68.0, rel=1e-9)
    c = still.contact.compute(model, q0, np.zeros(model.nu))
    depth = np.asarray(c["depth"])
    nr = len(still.support_points)
    assert nr == 5
    # Right foot flat on the platform (equal depths within 0.1 mm) carrying the weight at rest,
    # left foot lifted >= 10 cm.
    assert np.ptp(depth[:nr]) < 1e-4 and 0.002 < depth[:nr].mean() < 0.006
    weight = model.total_mass * 9.80665
    np.testing.assert_allclose(np.asarray(c["group_force"])[:, 1].sum(), weight, rtol=1e-6)
    assert -depth[nr:].max() >= 0.10
    # CoM over the right foot's spheres: inside their ground-projected bounding box.
    pts = np.array([model.station_position(q0, b, s) for b, s in still.support_points])
    com = np.asarray(model.center_of_mass(q0))
    for a in (0, 2):
        assert pts[:, a].min() < com[a] < pts[:, a].max()


def test_subject_strength_reaches_the_model(still: balance.BalanceSetup) -> None:
    """A Subject's strength model builds the setup's model with it: the same bodies, the
    Handsfield 2014 forces of the default model builder for that stature and mass."""
    import dataclasses

    from neuromech import default_model as dm
    from neuromech.tools.static_optimization import max_isometric_forces

    subj = dataclasses.replace(balance.SUBJECT_1, strength="handsfield2014")
    strong = balance.single_leg_setup(subj)
    want = dm.muscle_table(dm.make_parameters(1.72, 68.0, strength="handsfield2014"))
    got, base = max_isometric_forces(strong.model), max_isometric_forces(still.model)
    for n in ("iliacus_r", "soleus_l", "pect_r"):
        assert got[n] == pytest.approx(want[n]["max_isometric_force"], rel=1e-12), n
    assert got["iliacus_r"] > 1.2 * base["iliacus_r"] and got["pect_r"] == base["pect_r"]
    assert strong.model.total_mass == pytest.approx(still.model.total_mass, rel=1e-12)
    np.testing.assert_allclose(strong.q0, still.q0, atol=1e-9)  # the pose needs no muscle


def test_single_leg_pose_of_a_wider_pelvis(monkeypatch: pytest.MonkeyPatch) -> None:
    """A pelvis 20% wider than subject 1's: the least-squares pose from the default start ended
    with the right foot 1 mm above the platform, carrying nothing (and the closed loop fell at
    0.09 s); the second start (the spheres first at the depth that carries the weight) finds the
    pose: the foot flat, carrying the weight, the CoM over it. A pose that cannot be found is a
    ValueError with what is wrong, not a foot in the air."""
    wide = balance.single_leg_setup(
        balance.SUBJECT_1, overrides={"variations": {"pelvis_width": 0.2}}
    )
    model, q0 = wide.model, wide.q0
    c = wide.contact.compute(model, q0, np.zeros(model.nu))
    depth = np.asarray(c["depth"])[:5]
    assert np.ptp(depth) < 1e-4 and 0.002 < depth.mean() < 0.006
    weight = model.total_mass * 9.80665
    np.testing.assert_allclose(np.asarray(c["group_force"])[:, 1].sum(), weight, rtol=1e-6)
    pts = np.array([model.station_position(q0, b, s) for b, s in wide.support_points])
    com = np.asarray(model.center_of_mass(q0))
    np.testing.assert_allclose(com[[0, 2]], pts.mean(axis=0)[[0, 2]], atol=1e-3)
    # A solver that leaves the foot in the air (here: 5 cm up from every start): the error
    # says so, for both starts.
    iy = list(model.coordinate_names).index("pelvis_ty")
    assert iy == 4  # the pelvis coordinates come first, so also in the pose's free ones

    def stuck(fun, x0, **kwargs):
        x = np.array(x0, dtype=float)
        x[iy] += 0.05
        return SimpleNamespace(x=x)

    monkeypatch.setattr(scipy.optimize, "least_squares", stuck)
    with pytest.raises(ValueError) as e:
        balance.single_leg_pose(model, wide.contact, wide.support_points)
    msg = str(e.value)
    assert msg.startswith("single_leg_pose did not converge: the right foot's spheres at depths")
    assert msg.count("carry 0.0 N of the 666.9 N weight") == 2 and "from a second start" in msg


def test_surrogate_references_follow_the_com(still: balance.BalanceSetup) -> None:
    ctrl = balance.make_controller(still, balance.BalanceConfig())
    assert ctrl.delay_samples == 60
    q0, model = still.q0, still.model
    com = np.asarray(model.center_of_mass(q0))
    swing = np.asarray(model.station_position(q0, "calcn_l", np.zeros(3)))
    y = np.asarray(ctrl.evaluate_surrogate(com[0] + 0.01, com[2] - 0.02))
    np.testing.assert_allclose(y[:3], swing + [0.01, 0.0, -0.02], atol=1e-12)
    # The eq. 1 evaluation in C++ equals the Python surrogate module's on random coefficients.
    from neuromech.surrogate import design_matrix

    b = np.random.default_rng(3).normal(size=(6, 6))
    s = nm._core.BalanceControllerSettings()
    s.surrogate = b
    np.testing.assert_allclose(
        s.surrogate @ design_matrix([0.2], [-0.1])[0], b @ [1, 0.2, -0.1, 0.04, -0.02, 0.01]
    )


def test_make_controller_takes_a_fitted_surrogate(still: balance.BalanceSetup) -> None:
    """A fitted Surrogate gives the controller its eq. 1 surfaces, rows reordered to the
    controller's (swing foot x, y, z, torso x, y, z) whatever the order of its outputs."""
    from neuromech.surrogate import design_matrix, fit_surrogate

    rng = np.random.default_rng(5)
    X, Y = 0.02 + 0.03 * rng.random(300), -0.01 + 0.02 * rng.random(300)
    names = ["torso_z", "swing_foot_x", "torso_x", "swing_foot_z", "torso_y", "swing_foot_y"]
    B = rng.normal(size=(6, 6))
    Z = design_matrix(X, Y) @ B.T
    s = fit_surrogate(pd.DataFrame({"com_x": X, "com_z": Y, **dict(zip(names, Z.T))}))
    ctrl = balance.make_controller(still, balance.BalanceConfig(), s)
    order = [names.index(f"{t}_{a}") for t in ("swing_foot", "torso") for a in "xyz"]
    np.testing.assert_allclose(ctrl.settings.surrogate, B[order], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(
        ctrl.evaluate_surrogate(0.03, 0.0), B[order] @ design_matrix([0.03], [0.0])[0], atol=1e-10
    )


def test_controller_view_puts_the_controllers_model_on_the_plants_pose(
    still: balance.BalanceSetup,
) -> None:
    """A view of the subject's setup through a model with 20% longer bones: the plant's pose,
    contact and translation, the model's own foot spheres as support points (placed on its
    longer foot bones: more than 1 mm from the plant's); a model with other coordinates is
    refused, naming where they differ."""
    from neuromech import contact

    longer = balance.subject_model(balance.SUBJECT_1, overrides={"variations": {"lengths": 0.2}})
    view = balance.controller_view(still, longer)
    assert view.model is longer and view.contact is still.contact
    np.testing.assert_array_equal(view.q0, still.q0)
    spec = contact.foot_contact_spec(longer, foot_length=balance.SUBJECT_1.foot_length)
    own = [(longer.body_index(p.body), np.asarray(p.location)) for p in spec.spheres]
    own = [(b, x) for b, x in own if longer.body_names[b] in ("calcn_r", "toes_r")]
    assert [b for b, _ in view.support_points] == [b for b, _ in own]
    for (_, x), (_, y) in zip(view.support_points, own):
        np.testing.assert_array_equal(x, y)
    # The plant's spheres sit elsewhere on the longer foot.
    far = max(
        np.abs(x - y).max() for (_, x), (_, y) in zip(view.support_points, still.support_points)
    )
    assert far > 1e-3
    from neuromech import default_model

    unlocked = default_model.build_model(1.72, 68.0, foot_length=0.26)
    with pytest.raises(ValueError, match=r"the plant's coordinates in its order; at \d+ the plant"):
        balance.controller_view(still, unlocked)


def _run(translation: float, config: balance.BalanceConfig | None = None):
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=translation, onset=ONSET)
    ctrl = balance.make_controller(setup, config or balance.BalanceConfig())
    return setup, ctrl, balance.run(setup, ctrl, duration=DURATION, record_every=10)


@pytest.mark.parametrize("translation", [0.06, -0.06])
def test_recovers_single_leg_balance_after_translation(translation: float) -> None:
    setup, ctrl, r = _run(translation)
    assert r.status == "completed", r.message
    d = r.data
    model = setup.model
    # The platform moved the full 6 cm and the right foot rode it.
    assert d.surface_position_x.iloc[-1] == pytest.approx(translation, abs=1e-12)
    foot = np.asarray(model.body_transform(r.final_q, "calcn_r"))[0, 3]
    foot0 = np.asarray(model.body_transform(setup.q0, "calcn_r"))[0, 3]
    assert foot - foot0 == pytest.approx(translation, abs=0.01)
    # Single-leg stance kept: the left foot never touches, the right carries the weight.
    weight = model.total_mass * 9.80665
    assert d.foot_l_force_y.abs().max() == 0.0
    late = d[d.time > DURATION - 0.3]
    np.testing.assert_allclose(late.foot_r_force_y.mean(), weight, rtol=0.05)
    # Pelvis unactuated.
    pelvis = [f"{n}_tau" for n in model.coordinate_names if n.startswith("pelvis")]
    assert np.abs(d[pelvis].to_numpy()).max() == 0.0
    # Recorded controller signals: task positions are the model's kinematics at the recorded
    # state, the swing-foot / torso references the surrogate at the recorded CoM projection.
    for k in (0, len(d) // 2, len(d) - 1):
        row = d.iloc[k]
        qk = row[list(model.coordinate_names)].to_numpy(float)
        com = np.asarray(model.center_of_mass(qk))
        np.testing.assert_allclose(row[["task_com_x", "task_com_y", "task_com_z"]], com, atol=1e-12)
        swing = np.asarray(model.station_position(qk, "calcn_l", np.zeros(3)))
        np.testing.assert_allclose(
            row[["task_swing_foot_x", "task_swing_foot_y", "task_swing_foot_z"]], swing, atol=1e-12
        )
        ref = np.asarray(ctrl.evaluate_surrogate(com[0], com[2]))
        names = [f"ref_{t}_{a}" for t in ("swing_foot", "torso") for a in "xyz"]
        np.testing.assert_allclose(row[names], ref, atol=1e-12)
    # Platform acceleration: the trapezoid's +-5 m/s^2 phases, and its integral is the velocity.
    acc, vel, t = d.surface_acceleration_x, d.surface_velocity_x, d.time
    assert set(np.round(acc.unique(), 9)) <= {0.0, 5.0, -5.0}
    first = acc[acc != 0].iloc[0]  # the speed-up phase points along the translation
    assert first == pytest.approx(5.0 * np.sign(translation), rel=1e-12)
    dv = np.diff(vel.to_numpy())
    mean_acc = np.diff(t.to_numpy()) * 0.5 * (acc.to_numpy()[1:] + acc.to_numpy()[:-1])
    steady = acc.to_numpy()[1:] == acc.to_numpy()[:-1]  # both ends of a row pair in one phase
    np.testing.assert_allclose(dv[steady], mean_acc[steady], atol=1e-12)
    # The centre of pressure the controller's rigid-support solution assumes is where the
    # compliant spheres really press (measured: median 0.04-1.5 mm, max 2-9 mm apart), and it
    # stays inside the foot (measured: >= 1.8 cm from the sphere centres' bounding box).
    dx = (d.cop_demand_x - d.foot_r_cop_x).abs()
    dz = (d.cop_demand_z - d.foot_r_cop_z).abs()
    assert dx.median() < 2e-3 and dz.median() < 2e-3, (dx.median(), dz.median())
    assert dx.max() < 0.01 and dz.max() < 0.01, (dx.max(), dz.max())
    sm = balance.support_margin(r)
    assert sm["min_margin"] > 0.01 and np.isnan(sm["exit_time"]), sm
    # centre_of_pressure: the same CoPs relative to the support spheres' centroid, here rebuilt
    # from the foot bodies' 4x4 transforms (R s + o) instead of station positions.
    cp = balance.centre_of_pressure(setup, r)
    for k in (0, len(d) // 2, len(d) - 1):
        row = d.iloc[k]
        qk = row[list(model.coordinate_names)].to_numpy(float)
        pts = []
        for b, st in setup.support_points:
            T = np.asarray(model.body_transform(qk, model.body_names[b]))
            pts.append(T[:3, :3] @ st + T[:3, 3])
        pts = np.array(pts)
        c = pts.mean(axis=0)
        got = cp.iloc[k]
        np.testing.assert_allclose(
            [
                got.demand_x + c[0],
                got.demand_z + c[2],
                got.measured_x + c[0],
                got.measured_z + c[2],
            ],
            [row.cop_demand_x, row.cop_demand_z, row.foot_r_cop_x, row.foot_r_cop_z],
            atol=1e-12,
        )
        np.testing.assert_allclose(
            [got.lo_x, got.hi_x, got.lo_z, got.hi_z],
            [
                pts[:, 0].min() - c[0],
                pts[:, 0].max() - c[0],
                pts[:, 2].min() - c[2],
                pts[:, 2].max() - c[2],
            ],
            atol=1e-12,
        )
    assert cp.index[0] == d.time.iloc[0] and len(cp) == len(d)
    ex = balance.com_excursion(r, setup)
    print(f"translation {translation:+.2f} m: CoM excursion {ex}, support margin {sm}")
    # The CoM held in space (the foot carried under it by the full 6 cm), height kept.
    assert ex["max_ground"] < 0.01
    assert ex["max"] == pytest.approx(0.06, abs=0.01)
    assert ex["height_drop"] < 0.01


def test_muscle_stage_static_optimization_every_step() -> None:
    """Static optimization to the 92 muscles' activations at every control step (rigid-tendon
    physiology, reserves on the actuated coordinates): feasible on every step, activations in
    [0, 1], the muscles' torques equal the desired ones, reserves below 1 N m."""
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=ONSET)
    alloc = balance.muscle_allocation(setup.model)
    ctrl = balance.make_controller(setup, balance.BalanceConfig(), allocation=alloc)
    r = balance.run(setup, ctrl, duration=1.0, record_every=10)
    assert r.status == "completed", r.message
    assert alloc.steps == 1001 and alloc.failures == 0
    a = np.asarray(alloc.activations)
    assert a.size == 92 and a.min() >= 0.0 and a.max() <= 1.0
    assert alloc.max_residual < 1e-6
    assert alloc.max_reserve < 1.0
    pelvis = [f"{n}_tau" for n in setup.model.coordinate_names if n.startswith("pelvis")]
    assert np.abs(r.data[pelvis].to_numpy()).max() < 1e-9
    print(f"SO: max reserve {alloc.max_reserve:.3f} N m, residual {alloc.max_residual:.1e}")


def test_standing_pd_feed_forward_holds_the_double_stance_pose() -> None:
    """standing_pd at the static-equilibrium double-stance pose (depth=None): the PD law's output
    at q0 is the inverse-dynamics standing torque with the contact forces there, the unactuated
    pelvis needs almost none (the contact carries the weight under the CoM), and the forward
    dynamics at q0 at rest with that torque is at rest."""
    import neuromech as nm

    model = balance.single_leg_setup(balance.SUBJECT_1).model
    spec = nm.contact.foot_contact_spec(model, foot_length=balance.SUBJECT_1.foot_length)
    contact = nm.ContactSet(model, spec, nm.SupportSurface())
    q0 = balance.double_stance_pose(model, contact, spec, depth=None)
    q_ref, kp, kd, tau_ff = balance.standing_pd(model, contact, q0)
    names = list(model.coordinate_names)
    pelvis = [i for i, n in enumerate(names) if n.startswith("pelvis")]
    act = [i for i in range(model.nu) if i not in pelvis]
    assert np.all(kp[act] > 0) and np.all(kp[pelvis] == 0)
    # PD law at q0 (u = 0): kp (q_ref - q0) = tau_ff on the actuated coordinates.
    np.testing.assert_allclose(kp[act] * (q_ref - q0)[act], tau_ff[act], rtol=1e-12)
    # Weight carried by the contact under the CoM: the pelvis residual is small against m g.
    weight = model.total_mass * 9.80665
    assert np.abs(tau_ff[pelvis]).max() < 1e-3 * weight
    # tau_ff is the inverse dynamics at rest with those contact forces: forward dynamics with
    # it (pelvis entries included) is at rest.
    zero = np.zeros(model.nu)
    forces = contact.compute(model, q0, zero)["body_forces"]
    udot = np.asarray(model.forward_dynamics(q0, zero, tau_ff, body_forces=forces))
    assert np.abs(udot).max() < 1e-8, udot


def test_a_12cm_translation_ends_when_the_support_foot_leaves_the_ground() -> None:
    """12 cm at 0.4 m/s exceeds what the PID ankle strategy of EXPERIMENT_CONFIG can absorb (the
    CoP reaches the heel, the foot rotates and lifts off; documented in the issue notes): the run
    stops as 'fell' 50 ms after the right foot's last loaded tick, before the pelvis drops."""
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.12, onset=0.3)
    ctrl = balance.make_controller(
        setup, balance.BalanceConfig(com_follows_support=True, com_follow_time=1.0)
    )
    r = balance.run(setup, ctrl, duration=3.0, record_every=1)
    assert r.status == "fell", r.message
    assert "contact group 'foot_r' has carried no load since t = " in r.message
    d = r.data
    last = d[d.time >= r.end_time - 0.05]
    assert (last.foot_r_force_y < 1.0).all()
    assert d.pelvis_ty.iloc[-1] > 0.6  # the pelvis criterion would have fired later
    assert 0.5 < r.end_time < 1.0
    # The controller asked for a centre of pressure outside the foot before the foot lost its
    # load (measured: at 0.603 s; no load from 0.628 s): the fall starts as a demand that the
    # unilateral contact cannot meet.
    sm = balance.support_margin(r)
    unloaded = float(r.message.split("since t = ")[1].split(" s")[0])
    assert 0.3 < sm["exit_time"] < unloaded, (sm, unloaded)
    assert sm["min_margin"] < 0
    with pytest.raises(ValueError, match="cop_margin"):
        balance.support_margin(d.drop(columns=["cop_margin"]))


@pytest.mark.parametrize(
    ("translation", "max_cop_error"),
    [(0.12, 1e-2), (-0.12, 3e-2), (-0.08, 3e-2)],
    ids=["anterior 12 cm", "posterior 12 cm", "posterior 8 cm"],
)
def test_the_large_translation_controller_recovers(translation, max_cop_error) -> None:
    """experiment.LARGE_TRANSLATION_CONFIG (capture-point CoM law, unilateral friction limits on
    the support spheres, the toe margin scheduled from the ideal ankle strategy) recovers the 12
    cm / 0.4 m/s anterior and posterior translations that the PID ankle strategy above falls
    from, and -8 cm, where a zero toe margin fell (0 of 4 trials). Independent references: the
    support limits' solution assumes a CoP that the compliant spheres then really produce (the
    measured CoP, from the contact forces, within a median 1 mm of the demand; max measured 5.9
    mm anterior, 2.4 / 1.9 cm posterior, where the CoP reaches the toe spheres), the demand never
    leaves the foot (measured min margin 9.4 / 3.2 / 9.4 mm), and the CoM ends over the same spot
    of the translated foot (its target: start + the support's displacement; measured 3.0 / 4.5 /
    2.6 mm off) with the foot carrying the body weight."""
    from neuromech import experiment

    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=translation, onset=0.3)
    ctrl = balance.make_controller(setup, experiment.LARGE_TRANSLATION_CONFIG)
    r = balance.run(setup, ctrl, duration=3.0, record_every=1)
    assert r.status == "completed", r.message
    d = r.data
    # The limits acted (measured on 39% / 42% / 21% of the ticks) and were released once recovered.
    assert 0.1 < d.support_limited.mean() < 0.9
    assert d.support_limited[d.time > 2.5].sum() == 0
    sm = balance.support_margin(r)
    assert sm["min_margin"] > 0.002 and np.isnan(sm["exit_time"]), sm
    cop = balance.centre_of_pressure(setup, r)
    err = np.abs(cop.demand_x - cop.measured_x)
    assert np.nanmedian(err) < 1e-3 and np.nanmax(err) < max_cop_error
    last = d.iloc[-1]
    assert abs(last.ref_com_x - last.task_com_x) < 0.01
    assert last.ref_com_x - d.ref_com_x.iloc[0] == pytest.approx(translation, abs=2e-3)
    weight = setup.model.total_mass * 9.80665
    assert last.foot_r_force_y == pytest.approx(weight, rel=0.02)
    assert last.pelvis_ty > 0.85


def test_scheduled_toe_margin_and_its_use_by_make_controller() -> None:
    """The schedule is the documented line through (1.9 cm, 0) and (6.6 cm, 2 cm), clipped to
    [0, 2 cm]; with ``capture_point_toe_margin_auto`` make_controller gives the controller the
    schedule's margin for the setup's own ideal ankle strategy (remembered in ``setup.extra``)."""
    from dataclasses import replace

    from neuromech import experiment

    m0, m1, top = balance.TOE_MARGIN_SCHEDULE
    assert balance.scheduled_toe_margin(m0) == 0.0
    assert balance.scheduled_toe_margin(m1) == pytest.approx(top, abs=1e-15)
    assert balance.scheduled_toe_margin(0.5 * (m0 + m1)) == pytest.approx(0.5 * top, rel=1e-12)
    assert balance.scheduled_toe_margin(-0.01) == 0.0
    assert balance.scheduled_toe_margin(0.2) == top
    with pytest.raises(ValueError, match="finite"):
        balance.scheduled_toe_margin(float("nan"))
    cfg = experiment.LARGE_TRANSLATION_CONFIG
    assert cfg.capture_point_toe_margin_auto
    used = {}
    for translation in (-0.12, -0.08, 0.12):
        setup = balance.single_leg_setup(balance.SUBJECT_1, translation=translation, onset=0.3)
        ideal = balance.ankle_strategy_margin(setup, delay=cfg.delay)["margin"]
        ctrl = balance.make_controller(setup, cfg)
        used[translation] = ctrl.settings.capture_point_toe_margin
        assert used[translation] == balance.scheduled_toe_margin(ideal)
        assert balance.ideal_ankle_margin(setup, cfg.delay) == ideal
        # Without the schedule, the fixed field.
        fixed = balance.make_controller(setup, replace(cfg, capture_point_toe_margin_auto=False))
        assert fixed.settings.capture_point_toe_margin == cfg.capture_point_toe_margin
    # Measured: -12 cm leaves 1.9 cm (margin ~0), -8 cm 5.3 cm (1.45 cm), +12 cm 10.4 cm (2 cm).
    assert used[-0.08] == pytest.approx(0.0145, abs=5e-4)


def test_angular_momentum_against_its_definition(still: balance.BalanceSetup) -> None:
    """balance.angular_momentum against the sum over bodies of R I R^T w + m (c_i - c) x v_i,
    built here from the spec's inertias and the model's body Jacobians (1e-12), and with u
    from central differences of a smooth motion against the exact u (second order in h)."""
    model = still.model
    names = list(model.coordinate_names)
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 0.5, 201)
    amp, w = 0.1 * rng.standard_normal(len(names)), 2 * np.pi * rng.uniform(0.5, 2.0, len(names))
    q = pd.DataFrame(still.q0 + amp * np.sin(np.outer(t, w)), index=t, columns=names)
    u = pd.DataFrame(amp * w * np.cos(np.outer(t, w)), index=t, columns=names)
    L = balance.angular_momentum(model, q, u)
    mass = sum(b.mass for b in model.spec.bodies)
    for k in (0, 77, 200):
        qk, uk = q.iloc[k].to_numpy(), u.iloc[k].to_numpy()
        c = np.asarray(model.center_of_mass(qk)).ravel()
        want = np.zeros(3)
        for b in model.spec.bodies:
            if b.mass == 0:
                continue
            R = np.asarray(model.body_transform(qk, b.name))[:3, :3]
            ixx, iyy, izz, ixy, ixz, iyz = np.asarray(b.inertia)
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            omega = np.asarray(model.frame_jacobian(qk, b.name))[:3] @ uk
            com = np.asarray(b.mass_center, float)
            ci = np.asarray(model.station_position(qk, b.name, com)).ravel()
            vi = np.asarray(model.station_jacobian(qk, b.name, com)) @ uk
            want += R @ inertia @ R.T @ omega + b.mass * np.cross(ci - c, vi)
        assert np.abs(L.iloc[k].to_numpy() - want).max() < 1e-12 * max(1.0, np.abs(want).max())
    assert mass == pytest.approx(model.total_mass, rel=1e-12)
    # u by differences (h = 2.5 ms): second order, within 1e-3 of the peak here.
    Ld = balance.angular_momentum(model, q)
    assert np.abs(Ld - L).to_numpy().max() < 1e-3 * np.abs(L).to_numpy().max()
    # A run's record: its speed columns, exactly; its time column when differentiating.
    rec = q.reset_index(names="time").join(u.add_suffix("_u").reset_index(drop=True))
    pd.testing.assert_frame_equal(
        balance.angular_momentum(model, rec), L.reset_index(drop=True), rtol=0, atol=0
    )
    pd.testing.assert_frame_equal(
        balance.angular_momentum(model, rec[["time", *names]]), Ld.reset_index(drop=True)
    )
    with pytest.raises(ValueError, match="lacks coordinates"):
        balance.angular_momentum(model, q.drop(columns=names[0]))
    with pytest.raises(ValueError, match=">= 3 rows"):
        balance.angular_momentum(model, q.iloc[:2])


def test_ankle_strategy_margin_against_the_pendulum_integrated(still: balance.BalanceSetup) -> None:
    """balance.ankle_strategy_margin's closed form against the linear inverted pendulum
    x'' = w^2 (x - p) - a(t) integrated by RK4 (dt = 1e-5 s) with the platform acceleration taken
    from neuromech's own SupportSurface (TrapezoidalTranslation), the CoP under the CoM's start until
    the delay and at the heel (toe) after, the steps ending on the pieces' boundaries: the final
    capture points agree to 1e-9 m. Without a
    translation xi stays at 0, so the margin is the nearer sphere edge."""
    from neuromech import SupportSurface, TrapezoidalTranslation

    m0 = balance.ankle_strategy_margin(still, translation=0.0)
    assert m0["xi_min"] == m0["xi_max"] == 0.0
    assert m0["margin"] == pytest.approx(min(-m0["heel"], m0["toe"]), abs=1e-15)
    for d in (0.06, -0.12, 0.12):
        got = balance.ankle_strategy_margin(still, translation=d)
        w = got["omega"]
        assert w == pytest.approx(np.sqrt(9.80665 / got["height"]), rel=1e-9)
        onset = 0.2
        surf = SupportSurface(
            TrapezoidalTranslation(abs(d), 0.4, 5.0, np.array([np.sign(d), 0.0, 0.0]), onset)
        )
        for p_after, key in ((got["heel"], "xi_max"), (got["toe"], "xi_min")):

            def f(y, p, a, w=w):
                return np.array([y[1], w**2 * (y[0] - p) - a])

            y, t, dt = np.zeros(2), onset, 1e-5
            end = surf.end_time
            # Steps end on the pieces' boundaries (the speed-up and slow-down phases of 0.08 s).
            breaks = [onset + 0.060, onset + 0.08, end - 0.08, end]
            while t < end - 1e-12:
                nxt = min(b for b in breaks if b > t + 1e-12)
                h = min(dt, nxt - t)
                # CoP and platform acceleration are constant within a step: take them mid-step.
                p = p_after if t + h / 2 >= onset + 0.060 else 0.0
                a = surf.kinematics(t + h / 2)[2][0]
                k1 = f(y, p, a)
                k2 = f(y + h / 2 * k1, p, a)
                k3 = f(y + h / 2 * k2, p, a)
                k4 = f(y + h * k3, p, a)
                y, t = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
            assert y[0] + y[1] / w == pytest.approx(got[key], abs=1e-9), (d, key)
        print(f"{d:+.2f} m: {got}")
    with pytest.raises(ValueError, match="peak_speed"):
        balance.ankle_strategy_margin(still, peak_speed=0.0)


def _foot_roll(setup: balance.BalanceSetup, data: pd.DataFrame) -> np.ndarray:
    """Roll [rad] of the support foot about its long axis: the height difference of its lateral
    and medial support spheres over their distance across the foot (ground z)."""
    m, names = setup.model, setup.model.body_names
    q = data[list(m.coordinate_names)].to_numpy()
    pts = np.array(
        [[m.station_position(qi, names[b], p) for b, p in setup.support_points] for qi in q]
    )
    lat, med = np.argmax(pts[0, :, 2]), np.argmin(pts[0, :, 2])
    return (pts[:, lat, 1] - pts[:, med, 1]) / (pts[0, lat, 2] - pts[0, med, 2])


def test_support_damping_brakes_the_rocking_foot() -> None:
    """6 cm anterior, torque-driven, the experiment's controller: the support-consistent
    projection holds the foot's spheres at their velocity, so the stance foot rocks on its
    compliant contacts (roll range 0.081 rad measured, with the constant references here) and the
    realised swing-foot acceleration is 2.15 x the commanded (an oscillation of period ~0.65 s);
    braking the foot's roll (support_damping 5 1/s about ground x, Baumgarte 1972) damps it
    (0.052 rad, 1.70 x), and the swing foot tracks its reference better (RMS 10.6 -> 5.9 mm)."""
    from dataclasses import replace

    from neuromech.experiment import EXPERIMENT_CONFIG

    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=0.5)
    out = {}
    for roll in (0.0, 5.0):
        damping = (roll, 0.0, 0.0)  # about ground x, the foot's long axis
        ctrl = balance.make_controller(setup, replace(EXPERIMENT_CONFIG, support_damping=damping))
        np.testing.assert_array_equal(ctrl.settings.support_damping, damping)
        run = balance.run(setup, ctrl, duration=2.5, record_every=2)
        assert run.completed, run.message
        d = run.data[run.data.time > 0.6]
        t, z = d.time.to_numpy(), d.task_swing_foot_z.to_numpy()
        realised = np.gradient(np.gradient(z, t), t)
        out[roll] = {
            "roll": float(np.ptp(_foot_roll(setup, d))),
            "ratio": float(np.sqrt(np.mean(realised**2) / np.mean(d.acc_swing_foot_z**2))),
            "swing": float(np.sqrt(np.mean((z - d.ref_swing_foot_z) ** 2))),
        }
    assert out[0.0]["roll"] > 0.07 and out[5.0]["roll"] < 0.75 * out[0.0]["roll"]
    assert out[0.0]["ratio"] > 2.0 and out[5.0]["ratio"] < 0.85 * out[0.0]["ratio"]
    assert out[5.0]["swing"] < 0.65 * out[0.0]["swing"]
