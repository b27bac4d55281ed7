"""The default model (``neuromech.default_model``): structure, OpenSim equality on the exported file,
scaling and the seed-003 variations, and plausibility against gait2392 at the same height and mass.

* OpenSim 4.6 (PyPI, in a subprocess) loads the exported ``.osim`` (format 40600) and gives the same
  mass matrix, mass centre, markers and body origins (``opensim_oracle``), and the same muscle-tendon
  lengths, speeds and moment arms (``path_oracle``) at seeded random poses.
* Scaling: masses follow body mass, lengths stature, inertias mass x length^2; each variation changes
  exactly what it names and keeps the total mass where the seed-003 experiment does.
* Plausibility against gait2392 (1.80 m, its own total mass): segment masses, each muscle's moment arm
  about its main coordinate over the common range, and maximal isometric joint moments. The table is
  written to ``default_model_vs_gait2392.md`` in the pytest tmp dir (and to
  ``$NEUROMECH_DEFAULT_MODEL_TABLE`` when set) and printed; the assertions are the figures measured
  when the model was built (see the README), so that a regression shows.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import numpy as np
import pytest
from opensim_oracle import run_oracle
from path_oracle import run_path_oracle
from test_multibody_opensim import M_TOL, POS_TOL, _neuromech, _rel, _sample

import neuromech as nm
from neuromech import _core
from neuromech import default_model as dm
from neuromech.tools.static_optimization import max_isometric_forces

GAIT2392 = "gait2392/gait2392_thelen2003muscle.osim"
GAIT2392_HEIGHT = 1.80  # m (OpenSim's documentation of the generic gait2392 subject)
NPOSE = 8
LENGTH_TOL = 1e-9  # m
MOMENT_ARM_TOL = 1e-7  # m


def _opensim_or_skip() -> None:
    if importlib.util.find_spec("opensim") is None:
        msg = "the opensim package is not installed (pip install opensim==4.6)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)


@pytest.fixture(scope="module")
def subject(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, nm.Model]:
    """The exported model of a 1.72 m, 68 kg subject and neuromech's model of it."""
    path = dm.write_model(tmp_path_factory.mktemp("default_model") / "subject.osim", 1.72, 68.0)
    return path, nm.load_model(path)


@pytest.fixture(scope="module")
def fourbar_subject(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, nm.Model]:
    """The same subject with the four-bar knee (tibia translation splines in the knee joint)."""
    path = dm.write_model(
        tmp_path_factory.mktemp("default_model") / "fourbar.osim", 1.72, 68.0, knee="fourbar"
    )
    return path, nm.load_model(path)


# ---------------------------------------------------------------------------------------------
# Structure.


def test_structure_follows_gait2392(subject, opensim_data: Path) -> None:
    _, model = subject
    ref = nm.load_model(opensim_data / GAIT2392)
    assert list(model.coordinate_names) == list(ref.coordinate_names)
    assert sorted(model.body_names) == sorted(ref.body_names)
    ours, theirs = _core.MuscleSet(model), _core.MuscleSet(ref)
    assert len(ours) == 92
    assert sorted(ours.names) == sorted(theirs.names)
    assert set(ours.types) == {"Thelen2003Muscle"}
    assert model.total_mass == pytest.approx(68.0, rel=1e-12)
    locked = dm.build_model(1.72, 68.0, lock=dm.LOCK_19DOF)
    assert locked.nq == 19 and "hip_rotation_r" not in locked.coordinate_names
    spheres = [c for c in model.spec.contact_geometry if c.type == "ContactSphere"]
    assert len(spheres) == 10
    assert sum(f.type == "HuntCrossleyForce" for f in model.spec.forces) == 2


def test_built_model_names_its_source_and_equals_the_file(subject) -> None:
    """build_model reads the document from memory: its source is "<neuromech default model ...>"
    (not a deleted temporary file), and it is the model load_model reads from write_model's file
    (same coordinates, masses, mass matrix and markers at seeded random poses)."""
    path, from_file = subject
    built = dm.build_model(1.72, 68.0)
    src = built.spec.source_file
    assert (
        src
        == f"<neuromech default model 1.72 m, 68 kg; {dm.DEFAULT_SEGMENT_TABLE} segments, hinge knee>"
    )
    assert not Path(src).exists() and src in str(built)
    assert from_file.spec.source_file == str(path)
    assert list(built.coordinate_names) == list(from_file.coordinate_names)
    rng = np.random.default_rng(7)
    lo, hi = np.asarray(built.range_min), np.asarray(built.range_max)
    for _ in range(3):
        q = rng.uniform(np.maximum(lo, -1.0), np.minimum(hi, 1.0))
        np.testing.assert_array_equal(built.mass_matrix(q), from_file.mass_matrix(q))
        np.testing.assert_array_equal(built.marker_positions(q), from_file.marker_positions(q))
    locked = dm.build_model(1.72, 68.0, lock=dm.LOCK_19DOF, knee="fourbar")
    assert locked.nq == 19 and "fourbar knee" in locked.spec.source_file


def test_contact_spheres_and_sole_touch_the_floor(subject) -> None:
    """In the default pose (pelvis at the standing height) every sphere touches y = 0."""
    _, model = subject
    p = dm.make_parameters(1.72, 68.0)
    q = np.array(model.default_q)
    for name, body, centre, radius in dm.contact_spheres(p):
        c = model.station_position(q, body, centre)
        assert c[1] == pytest.approx(radius, abs=1e-12), name
    heel, tip = (model.marker_positions(q)[model.marker_index(m)] for m in ("R.Heel", "R.Toe.Tip"))
    assert tip[0] - heel[0] == pytest.approx(
        dm.make_parameters(1.72, 68.0).ref["foot_length"] * 1.72 / 1.741, rel=0.05
    )


# ---------------------------------------------------------------------------------------------
# OpenSim on the exported file.


@pytest.mark.parametrize("variant", ["subject", "fourbar_subject"])
def test_opensim_equality_multibody(variant: str, request: pytest.FixtureRequest) -> None:
    _opensim_or_skip()
    path, model = request.getfixturevalue(variant)
    q, u, udot = _sample(model, "default model", NPOSE)
    ours = _neuromech(model, q, u, udot)
    ref = run_oracle(
        {
            "model": str(path),
            "coordinates": list(model.coordinate_names),
            "q": q,
            "u": u,
            "udot": udot,
        }
    )
    assert [str(n) for n in ref["marker_names"]] == list(model.marker_names)
    assert [str(n) for n in ref["body_names"]] == list(model.body_names[1:])
    err_m = np.abs(ours["markers"] - ref["markers"]).max()
    err_b = np.abs(ours["body_origins"] - ref["body_origins"]).max()
    err_c = np.abs(ours["com"] - ref["com"]).max()
    err_M = _rel(ours["M"], ref["M"], (1, 2)).max()
    err_tau = _rel(ours["tau"], ref["tau"], 1).max()
    print(
        f"default model vs OpenSim: markers {err_m:.1e} m, origins {err_b:.1e} m, CoM {err_c:.1e} m, "
        f"M {err_M:.1e} rel, ID {err_tau:.1e} rel"
    )
    assert err_m <= POS_TOL and err_b <= POS_TOL and err_c <= POS_TOL
    assert err_M <= M_TOL
    assert err_tau <= 1e-10


@pytest.mark.parametrize("variant", ["subject", "fourbar_subject"])
def test_opensim_equality_paths(variant: str, request: pytest.FixtureRequest) -> None:
    _opensim_or_skip()
    path, model = request.getfixturevalue(variant)
    paths = _core.PathSet(model)
    q, u, _ = _sample(model, "default model paths", NPOSE)
    length = np.array([paths.lengths(model, qq) for qq in q])
    speed = np.array([paths.speeds(model, qq, uu) for qq, uu in zip(q, u)])
    moment = np.array([paths.moment_arms(model, qq) for qq in q])
    ref = run_path_oracle(
        {"model": str(path), "coordinates": list(model.coordinate_names), "q": q, "u": u}
    )
    names = [str(n) for n in ref["path_names"]]
    assert sorted(names) == sorted(paths.names)
    idx = [names.index(n) for n in paths.names]
    e_l = np.abs(length - ref["length"][:, idx]).max()
    e_s = np.abs(speed - ref["speed"][:, idx]).max()
    e_r = np.abs(moment - ref["moment_arm"][:, idx]).max()
    print(
        f"default model paths vs OpenSim: length {e_l:.1e} m, speed {e_s:.1e} m/s, moment arm {e_r:.1e} m"
    )
    assert e_l < LENGTH_TOL and e_s < LENGTH_TOL and e_r < MOMENT_ARM_TOL


def test_path_lengths_are_continuous(subject) -> None:
    """Every muscle-tendon length is a continuous function of each coordinate over its range (the
    other coordinates at the default pose and at two seeded random poses): over 241 steps per
    coordinate, each length change equals -(moment arm) x step by the trapezoid rule to 0.5 mm. A
    path that leaves a wrap surface or jumps around it shows as a step of a millimetre or more (the
    hip cylinder iliacus and psoas had: 24 cm at 48 deg hip abduction); a kink where a path turns
    sharply at a via point stays well inside (largest: vas_med as the patella passes its femoral
    point in knee hyperextension, 0.13 mm)."""
    _, model = subject
    paths = _core.PathSet(model)
    lo, hi = np.asarray(model.range_min), np.asarray(model.range_max)
    names = list(model.coordinate_names)
    joints = [i for i, c in enumerate(names) if not c.startswith("pelvis")]
    rng = np.random.default_rng(11)
    starts = [np.array(model.default_q)]
    for _ in range(2):
        q = np.array(model.default_q)
        q[joints] = rng.uniform(lo[joints], hi[joints])
        starts.append(q)
    worst = 0.0
    for q0 in starts:
        for j in joints:
            grid = np.linspace(lo[j], hi[j], 242)
            L, R = [], []
            for v in grid:
                q = q0.copy()
                q[j] = v
                L.append(paths.lengths(model, q))
                R.append(paths.moment_arms(model, q)[:, j])
            L, R = np.array(L), np.array(R)
            predicted = -0.5 * (R[1:] + R[:-1]) * np.diff(grid)[:, None]
            worst = max(worst, float(np.abs(np.diff(L, axis=0) - predicted).max()))
    print(f"default model path lengths: max |dL + r dq| per step {worst:.1e} m")
    assert worst < 5e-4


def test_fourbar_knee_keeps_the_cruciate_lengths(fourbar_subject) -> None:
    """Four-bar knee: over the knee's range the distance between each cruciate ligament's femoral
    and tibial attachment, from the loaded model's body transforms (the exported translation
    splines), stays at its length at full extension (the linkage's constraint; spline error
    < 1 um); the tibia translates (the femoral roll-back), and not at full extension."""
    _, model = fourbar_subject
    p = dm.make_parameters(1.72, 68.0, knee="fourbar", tendon_slack="delp1990")
    pts = dm.knee.fourbar_points()
    j = model.coordinate_index("knee_angle_r")
    q0 = np.array(model.default_q)
    sc = p.scale["femur_r"]
    knee = p.ref["knee"] * sc

    def lengths(angle: float) -> tuple[np.ndarray, np.ndarray]:
        q = q0.copy()
        q[j] = angle
        X = np.linalg.inv(model.body_transform(q, "femur_r")) @ model.body_transform(q, "tibia_r")
        out = []
        for lig in ("acl", "pcl"):
            a_t = np.r_[pts[f"{lig}_tibia"] * sc[:2], 0.0]
            a_f = np.r_[pts[f"{lig}_femur"] * sc[:2], 0.0] + knee
            out.append(np.linalg.norm(X[:3, :3] @ a_t + X[:3, 3] - a_f))
        return np.array(out), X[:3, 3] - knee

    L0, t0 = lengths(0.0)
    np.testing.assert_allclose(t0, 0.0, atol=1e-15)
    rng = np.random.default_rng(4)
    lo, hi = model.range_min[j], model.range_max[j]
    for angle in rng.uniform(lo, hi, 12):
        L, _ = lengths(angle)
        np.testing.assert_allclose(L, L0, atol=1e-6)
    _, t90 = lengths(np.radians(-90.0))
    assert np.linalg.norm(t90) > 5e-3
    with pytest.raises(ValueError, match="knee"):
        dm.make_parameters(1.72, 68.0, knee="ball")


# ---------------------------------------------------------------------------------------------
# Scaling and variations (on the parameters and on the loaded models).


def _bodies(model: nm.Model) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    return {
        b.name: (b.mass, np.array(b.mass_center), np.array(b.inertia)) for b in model.spec.bodies
    }


def _neutral_markers(model: nm.Model) -> np.ndarray:
    """Markers relative to the pelvis origin in the default pose [m]."""
    q = np.array(model.default_q)
    return model.marker_positions(q) - model.body_transform(q, "pelvis")[:3, 3]


def test_scaling_with_height_and_mass() -> None:
    a = dm.build_model(1.72, 68.0, tendon_slack="delp1990")
    b = dm.build_model(1.72 * 1.1, 68.0 * 1.3, tendon_slack="delp1990")
    ba, bb = _bodies(a), _bodies(b)
    for name in ba:
        assert bb[name][0] == pytest.approx(1.3 * ba[name][0], rel=1e-12)
        np.testing.assert_allclose(bb[name][1], 1.1 * ba[name][1], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(bb[name][2], 1.3 * 1.1**2 * ba[name][2], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(
        _neutral_markers(b), 1.1 * _neutral_markers(a), rtol=1e-12, atol=1e-14
    )
    pa, pb = _core.PathSet(a), _core.PathSet(b)
    np.testing.assert_allclose(
        pb.lengths(b, b.default_q), 1.1 * pa.lengths(a, a.default_q), rtol=1e-12
    )
    # The foot length sets the foot's antero-posterior geometry only.
    c = dm.build_model(1.72, 68.0, foot_length=0.30, tendon_slack="delp1990")
    heel, tip = c.marker_index("R.Heel"), c.marker_index("R.Toe.Tip")
    ratio = 0.30 / dm.make_parameters(1.72, 68.0).ref["foot_length"] / (1.72 / 1.741)
    d_a = _neutral_markers(a)[tip] - _neutral_markers(a)[heel]
    d_c = _neutral_markers(c)[tip] - _neutral_markers(c)[heel]
    assert d_c[0] == pytest.approx(ratio * d_a[0], rel=1e-12)
    assert d_c[1] == pytest.approx(d_a[1], abs=1e-12) and d_c[2] == pytest.approx(d_a[2], abs=1e-12)
    assert c.total_mass == pytest.approx(68.0, rel=1e-12)


@pytest.fixture(scope="module")
def base() -> dm.DefaultModelParameters:
    return dm.make_parameters(1.79, 84.5, tendon_slack="delp1990")


def _legs(side: str) -> list[str]:
    return [f"{b}_{side}" for b in ("femur", "tibia", "talus", "calcn", "toes")]


def _check_only(p, q, *, mass=(), inertia=(), scale=()) -> None:
    """q differs from p exactly in the named bodies' masses / inertias / scales."""
    for b in dm.BODIES:
        same_m = p.body_mass[b] == q.body_mass[b]
        same_i = np.array_equal(p.inertia(b), q.inertia(b))
        same_s = np.array_equal(p.scale[b], q.scale[b])
        assert same_m != (b in mass), f"{b} mass"
        assert same_i != (b in inertia), f"{b} inertia"
        assert same_s != (b in scale), f"{b} scale"
        np.testing.assert_array_equal(p.body_com[b], q.body_com[b])


def test_variation_masses(base) -> None:
    q = dm.vary_masses(base, 0.2)
    _check_only(base, q, mass=dm.BODIES, inertia=dm.BODIES)
    assert q.total_mass == pytest.approx(1.2 * base.total_mass, rel=1e-12)
    for b in dm.BODIES:
        np.testing.assert_allclose(
            q.inertia(b) / q.body_mass[b], base.inertia(b) / base.body_mass[b], rtol=1e-12
        )


def test_variation_inertias(base) -> None:
    q = dm.vary_inertias(base, -0.3)
    _check_only(base, q, inertia=dm.BODIES)
    for b in dm.BODIES:
        np.testing.assert_allclose(q.inertia(b), 0.7 * base.inertia(b), rtol=1e-12)
    model = dm.build_model(q)
    assert model.total_mass == pytest.approx(84.5, rel=1e-12)


def test_variation_lengths(base) -> None:
    q = dm.vary_lengths(base, 0.1)
    _check_only(base, q, scale=dm.BODIES)
    a, b = dm.build_model(base), dm.build_model(q)
    np.testing.assert_allclose(
        _neutral_markers(b), 1.1 * _neutral_markers(a), rtol=1e-12, atol=1e-14
    )
    assert b.total_mass == pytest.approx(a.total_mass, rel=1e-12)
    ma, mb = _core.MuscleSet(a), _core.MuscleSet(b)
    for n in ("vas_lat_r", "soleus_l", "ercspn_r"):
        for k in ("optimal_fiber_length", "tendon_slack_length"):
            assert mb.parameters(n)[k] == pytest.approx(1.1 * ma.parameters(n)[k], rel=1e-12)


def test_variation_upper_body_to_legs(base) -> None:
    q = dm.redistribute_upper_to_legs(base, 0.1)
    legs = _legs("r") + _legs("l")
    _check_only(base, q, mass=["torso", "pelvis", *legs], inertia=["torso", "pelvis", *legs])
    assert q.total_mass == pytest.approx(base.total_mass, rel=1e-12)
    upper = base.body_mass["torso"] + base.body_mass["pelvis"]
    assert q.body_mass["torso"] + q.body_mass["pelvis"] == pytest.approx(0.9 * upper, rel=1e-12)
    gain = sum(q.body_mass[b] - base.body_mass[b] for b in legs)
    assert gain == pytest.approx(0.1 * upper, rel=1e-12)


def test_variation_right_to_left(base) -> None:
    q = dm.redistribute_right_to_left(base, 0.15)
    _check_only(base, q, mass=_legs("r") + _legs("l"), inertia=_legs("r") + _legs("l"))
    assert q.total_mass == pytest.approx(base.total_mass, rel=1e-12)
    right = sum(base.body_mass[b] for b in _legs("r"))
    assert sum(q.body_mass[b] for b in _legs("r")) == pytest.approx(0.85 * right, rel=1e-12)
    assert sum(q.body_mass[b] for b in _legs("l")) == pytest.approx(1.15 * right, rel=1e-12)


def test_variation_thigh_shank(base) -> None:
    q = dm.vary_thigh_shank(base, 0.1)
    _check_only(base, q, scale=["femur_r", "femur_l", "tibia_r", "tibia_l"])
    a, b = dm.build_model(base), dm.build_model(q)
    qa, qb = np.array(a.default_q), np.array(b.default_q)

    def seg(m, qq, p, d):
        return np.linalg.norm(m.body_transform(qq, p)[:3, 3] - m.body_transform(qq, d)[:3, 3])

    for s in "rl":
        assert seg(b, qb, f"femur_{s}", f"tibia_{s}") == pytest.approx(
            1.1 * seg(a, qa, f"femur_{s}", f"tibia_{s}"), rel=1e-12
        )
        assert seg(b, qb, f"tibia_{s}", f"talus_{s}") == pytest.approx(
            0.9 * seg(a, qa, f"tibia_{s}", f"talus_{s}"), rel=1e-12
        )
    assert b.total_mass == pytest.approx(a.total_mass, rel=1e-12)


def test_variation_pelvis_width(base) -> None:
    q = dm.vary_pelvis_width(base, 0.2)
    _check_only(base, q, scale=["pelvis"])
    a, b = dm.build_model(base), dm.build_model(q)

    def width(m):
        qq = np.array(m.default_q)
        return m.body_transform(qq, "femur_r")[2, 3] - m.body_transform(qq, "femur_l")[2, 3]

    assert width(b) == pytest.approx(1.2 * width(a), rel=1e-12)
    for c in ("R.ASIS", "L.ASIS"):
        i = a.marker_index(c)
        assert _neutral_markers(b)[i][2] == pytest.approx(
            1.2 * _neutral_markers(a)[i][2], rel=1e-12
        )
        assert _neutral_markers(b)[i][1] == pytest.approx(_neutral_markers(a)[i][1], rel=1e-12)


def test_overrides_and_bad_input() -> None:
    p = dm.make_parameters(
        1.72,
        68.0,
        overrides={"body_mass": {"torso": 30.0}, "variations": {"masses": 0.1}},
        tendon_slack="delp1990",
    )
    assert p.body_mass["torso"] == pytest.approx(33.0, rel=1e-12)
    with pytest.raises(ValueError, match="unknown bodies"):
        dm.make_parameters(1.72, 68.0, overrides={"body_mass": {"head": 5.0}})
    with pytest.raises(ValueError, match="unknown variation"):
        dm.make_parameters(1.72, 68.0, overrides={"variations": {"arms": 0.1}})
    with pytest.raises(ValueError, match="positive"):
        dm.make_parameters(-1.0, 68.0)
    with pytest.raises(ValueError, match="tendon_slack"):
        dm.make_parameters(1.72, 68.0, tendon_slack="guess")
    with pytest.raises(ValueError, match="segment_table"):
        dm.make_parameters(1.72, 68.0, segment_table="winter2009")


def test_tendon_slack_rules() -> None:
    """tendon_slack="mid_range": the muscles whose slack_rule is "published" (the obliques) keep the
    table's slack length x stature / 1.8 m; the others get the mid-range value of their own path,
    at which the fiber is at its optimal length at mid-range of the muscle-tendon length."""
    height = 1.72
    mid = dm.make_parameters(height, 68.0)
    table = dm.make_parameters(height, 68.0, tendon_slack="delp1990")
    rows = {r["muscle"]: r for r in dm.parameters.read_table("muscles_delp1990.csv")}
    assert {m for m, r in rows.items() if r["slack_rule"] == "published"} == {"intobl", "extobl"}
    a, b = dm.muscle_table(mid), dm.muscle_table(table)
    for m, r in rows.items():
        for side in "rl":
            n = f"{m}_{side}"
            lts = float(r["tendon_slack_length_cm"]) / 100.0 * height / 1.80
            assert b[n]["tendon_slack_length"] == pytest.approx(lts, rel=1e-12)
            if r["slack_rule"] == "published":
                assert a[n]["tendon_slack_length"] == pytest.approx(lts, rel=1e-12), n
            else:
                assert a[n]["tendon_slack_length"] != pytest.approx(lts, rel=1e-6), n


def test_tendon_slack_fitted_after_variations() -> None:
    """tendon_slack="mid_range_varied": the mid-range rule on the varied bones. With thigh +20%
    and shank -20% the vastus lateralis (knee only) gets lts = mid-range of its own muscle-tendon
    length over the knee's range on the varied model - l0 cos(pennation); the erector spinae
    (pelvis to torso) keeps its tendon; "mid_range" keeps the subject's (the variation changes
    what it names only); a muscle override still wins."""
    from neuromech import _core

    ov = {"variations": {"thigh_shank": 0.2}}
    keep = dm.muscle_table(dm.make_parameters(1.72, 68.0, overrides=ov))
    subject = dm.muscle_table(dm.make_parameters(1.72, 68.0))
    pv = dm.make_parameters(1.72, 68.0, overrides=ov, tendon_slack="mid_range_varied")
    fit = dm.muscle_table(pv)
    assert keep["vas_lat_r"]["tendon_slack_length"] == subject["vas_lat_r"]["tendon_slack_length"]
    model = dm.build_model(pv)
    paths = _core.PathSet(model)
    j = model.coordinate_index("knee_angle_r")
    lengths = []
    for v in np.linspace(model.range_min[j], model.range_max[j], 13):
        q = np.array(model.default_q)
        q[j] = v
        lengths.append(np.asarray(paths.lengths(model, q))[list(paths.names).index("vas_lat_r")])
    mid = 0.5 * (min(lengths) + max(lengths))
    m = fit["vas_lat_r"]
    want = mid - m["optimal_fiber_length"] * np.cos(m["pennation_angle_at_optimal"])
    assert m["tendon_slack_length"] == pytest.approx(want, rel=1e-12)
    assert abs(m["tendon_slack_length"] / keep["vas_lat_r"]["tendon_slack_length"] - 1) > 0.02
    assert fit["ercspn_r"]["tendon_slack_length"] == pytest.approx(
        keep["ercspn_r"]["tendon_slack_length"], rel=1e-12
    )
    over = dm.muscle_table(
        dm.make_parameters(
            1.72,
            68.0,
            overrides={**ov, "muscles": {"vas_lat_r": {"tendon_slack_length": 0.2}}},
            tendon_slack="mid_range_varied",
        )
    )
    assert over["vas_lat_r"]["tendon_slack_length"] == 0.2


def test_handsfield_strength() -> None:
    """strength="handsfield2014": F0 = sigma V / l0 with V = slope h m + intercept (Handsfield et
    al. 2014, Suppl. Table 3) and the subject's optimal fiber length; a volume shared by several
    model muscles keeps its total (sum of F0 l0 = sigma V) and Delp's F0 l0 shares; the muscles
    the study lacks keep Delp's F0; the exported file carries the forces."""
    h, m, sigma = 1.72, 68.0, dm.HANDSFIELD_SPECIFIC_TENSION
    assert sigma == 3.0e5  # 30 N/cm^2, Erskine et al. 2009
    rows = {r["muscle"]: r for r in dm.parameters.read_table("muscles_delp1990.csv")}
    delp = dm.muscle_table(dm.make_parameters(h, m))
    hf = dm.muscle_table(dm.make_parameters(h, m, strength="handsfield2014"))

    def l0(n: str) -> float:
        return float(rows[n]["optimal_fiber_length_cm"]) / 100.0 * h / 1.80

    # Single muscles: the supplement's soleus (2.57, 120) and psoas (2.43, -26.3) rows.
    for n, a, b in (("soleus", 2.57, 120.0), ("psoas", 2.43, -26.3)):
        want = sigma * (a * h * m + b) * 1e-6 / l0(n)
        for side in "rl":
            assert hf[f"{n}_{side}"]["max_isometric_force"] == pytest.approx(want, rel=1e-12)
    # Gluteus maximus (6.01, 105) over its three parts, in Delp's F0 l0 shares.
    parts = ["glut_max1", "glut_max2", "glut_max3"]
    f0l0 = np.array([hf[f"{n}_r"]["max_isometric_force"] * l0(n) for n in parts])
    assert f0l0.sum() == pytest.approx(sigma * (6.01 * h * m + 105.0) * 1e-6, rel=1e-12)
    delp_share = np.array([float(rows[n]["max_isometric_force"]) * l0(n) for n in parts])
    np.testing.assert_allclose(f0l0 / f0l0.sum(), delp_share / delp_share.sum(), rtol=1e-12)
    # Not in the study: Delp's (Anderson & Pandy's for the trunk) forces.
    for n in ("pect", "quad_fem", "gem", "per_tert", "ercspn", "intobl", "extobl"):
        assert hf[f"{n}_r"]["max_isometric_force"] == float(rows[n]["max_isometric_force"])
    covered = [n for n in delp if hf[n]["max_isometric_force"] != delp[n]["max_isometric_force"]]
    assert len(covered) == 2 * 39  # 29 volumes over 39 model muscles per side
    # Only the forces change; sigma scales them; the forces grow with the subject.
    for n in delp:
        assert {k: v for k, v in hf[n].items() if k != "max_isometric_force"} == {
            k: v for k, v in delp[n].items() if k != "max_isometric_force"
        }
    half = dm.muscle_table(
        dm.make_parameters(h, m, strength="handsfield2014", specific_tension=1.5e5)
    )
    for n in covered:
        assert half[n]["max_isometric_force"] == pytest.approx(
            0.5 * hf[n]["max_isometric_force"], rel=1e-12
        )
    big = dm.muscle_table(dm.make_parameters(1.79, 84.5, strength="handsfield2014"))
    assert all(big[n]["max_isometric_force"] > hf[n]["max_isometric_force"] for n in covered)
    # The built model and its source name.
    model = dm.build_model(h, m, strength="handsfield2014")
    assert model.spec.source_file.endswith("hinge knee; handsfield2014 strength (30 N/cm^2)>")
    got = max_isometric_forces(model)
    for n in delp:
        assert got[n] == pytest.approx(hf[n]["max_isometric_force"], rel=1e-9), n
    # Bad input.
    with pytest.raises(ValueError, match="strength must be one of"):
        dm.make_parameters(h, m, strength="ward2009")
    with pytest.raises(ValueError, match="specific_tension must be finite and > 0 Pa; got 0"):
        dm.make_parameters(h, m, strength="handsfield2014", specific_tension=0.0)
    # psoas's negative intercept: no volume for a 1 m, 10 kg "subject".
    with pytest.raises(ValueError, match="psoas has volume .* at 1.0 m x 10.0 kg"):
        dm.make_parameters(1.0, 10.0, strength="handsfield2014")


def test_dumas_segment_table() -> None:
    """segment_table="dumas2007": the masses are Dumas et al. 2007's male fractions (Table 2,
    normalised from their sum 100.2% to 100%), the thigh's mass centre and radii of gyration are
    the table's fractions of the model's hip-knee length."""
    mass = 75.0
    p = dm.make_parameters(1.80, mass, segment_table="dumas2007", tendon_slack="delp1990")
    assert p.segment_table == "dumas2007"
    assert p.total_mass == pytest.approx(mass, rel=1e-12)
    f = mass / 100.2
    assert p.body_mass["pelvis"] == pytest.approx(14.2 * f, rel=1e-12)
    assert p.body_mass["torso"] == pytest.approx(
        (33.3 + 6.7 + 2 * (2.4 + 1.7 + 0.6)) * f, rel=1e-12
    )
    for s in "rl":
        assert p.body_mass[f"femur_{s}"] == pytest.approx(12.3 * f, rel=1e-12)
        assert p.body_mass[f"tibia_{s}"] == pytest.approx(4.8 * f, rel=1e-12)
        foot = sum(p.body_mass[f"{b}_{s}"] for b in ("talus", "calcn", "toes"))
        assert foot == pytest.approx(1.2 * f, rel=1e-12)
    length = p.ref["thigh_length"]
    np.testing.assert_allclose(
        p.body_com["femur_r"], np.array([-4.1, -42.9, 3.3]) / 100 * length, rtol=1e-12
    )
    np.testing.assert_allclose(
        p.body_com["femur_l"], np.array([-4.1, -42.9, -3.3]) / 100 * length, rtol=1e-12
    )
    # Subject inertia: m (r L_subject)^2 about the segment axes (x: 29%, y: 15%, z: 30%).
    ls = length * p.scale["femur_r"][1]
    m = p.body_mass["femur_r"]
    np.testing.assert_allclose(
        p.inertia("femur_r"), m * (np.array([0.29, 0.15, 0.30]) * ls) ** 2, rtol=1e-12
    )
    female = dm.make_parameters(
        1.80, mass, segment_table="dumas2007_female", tendon_slack="delp1990"
    )
    assert female.body_mass["femur_r"] == pytest.approx(14.6 / 100.0 * mass, rel=1e-12)
    assert female.total_mass == pytest.approx(mass, rel=1e-12)
    # The geometry does not depend on the table.
    d = dm.make_parameters(1.80, mass, segment_table="deleva1996", tendon_slack="delp1990")
    assert d.ref["knee"] == pytest.approx(p.ref["knee"]) and d.ref["hip_r"] == pytest.approx(
        p.ref["hip_r"]
    )


# ---------------------------------------------------------------------------------------------
# Plausibility against gait2392.

SEGMENT_BODIES = {
    "pelvis": ["pelvis"],
    "torso": ["torso"],
    "thigh": ["femur_r"],
    "shank": ["tibia_r"],
    "foot": ["talus_r", "calcn_r", "toes_r"],
}
ISOMETRIC_DOFS = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
    "subtalar_angle_r",
    "lumbar_extension",
    "lumbar_bending",
    "lumbar_rotation",
]


def _moment_arm_curve(model, paths, muscle: int, j: int, grid) -> np.ndarray:
    out = []
    for v in grid:
        q = np.array(model.default_q)
        q[j] = v
        out.append(paths.moment_arms(model, q)[muscle, j])
    return np.array(out)


def _isometric(model, j: int, grid) -> tuple[np.ndarray, np.ndarray]:
    """Maximal isometric moments (positive, negative) about coordinate j at full activation:
    sum of r F over the muscles whose moment has that sign (tendon force at equilibrium, zero speed)."""
    paths, muscles = _core.PathSet(model), _core.MuscleSet(model)
    idx = [list(paths.names).index(n) for n in muscles.names]
    pos, neg = [], []
    for v in grid:
        q = np.array(model.default_q)
        q[j] = v
        lengths = np.asarray(paths.lengths(model, q))[idx]
        r = np.asarray(paths.moment_arms(model, q))[idx, j]
        f = muscles.equilibrium(lengths, np.zeros(len(idx)), np.ones(len(idx)))["tendon_force"]
        tau = r * f
        pos.append(tau[tau > 0].sum())
        neg.append(tau[tau < 0].sum())
    return np.array(pos), np.array(neg)


def _common_grid(a, b, coord: str, n: int) -> np.ndarray:
    ia, ib = a.coordinate_index(coord), b.coordinate_index(coord)
    lo = max(a.range_min[ia], b.range_min[ib])
    hi = min(a.range_max[ia], b.range_max[ib])
    return np.linspace(lo, hi, n)


def _path_plausibility(ref, ours, main: dict[str, str]) -> dict[str, tuple]:
    """Per muscle: (max |r_ours - r_gait2392| / peak |r_gait2392|, same sign where |r| > 10% of the
    peak, coordinate, gait2392 mean, our mean) of the moment arm about its main coordinate over the
    common range."""
    pr, pd = _core.PathSet(ref), _core.PathSet(ours)
    out = {}
    for m, c in main.items():
        for side in "rl":
            name = f"{m}_{side}"
            coord = c if c.startswith("lumbar") else f"{c}_{side}"
            grid = _common_grid(ref, ours, coord, 15)
            rg = _moment_arm_curve(
                ref, pr, list(pr.names).index(name), ref.coordinate_index(coord), grid
            )
            rd = _moment_arm_curve(
                ours, pd, list(pd.names).index(name), ours.coordinate_index(coord), grid
            )
            peak = np.abs(rg).max()
            err = float(np.abs(rd - rg).max() / peak)
            big = np.abs(rg) > 0.1 * peak
            same = bool(np.all(np.sign(rd[big]) == np.sign(rg[big])))
            out[name] = (err, same, coord, rg.mean(), rd.mean())
    return out


def _isometric_plausibility(ref, ours) -> dict[tuple[str, str], tuple[float, float, float]]:
    """Per (coordinate, direction): (relative difference, gait2392 peak, our peak) of the maximal
    isometric moment over the common range."""
    out = {}
    for c in ISOMETRIC_DOFS:
        grid = _common_grid(ref, ours, c, 9)
        pg, ng = _isometric(ref, ref.coordinate_index(c), grid)
        p_d, n_d = _isometric(ours, ours.coordinate_index(c), grid)
        for sign, g, d in (("+", pg.max(), p_d.max()), ("-", -ng.min(), -n_d.min())):
            out[(c, sign)] = (d / g - 1.0, g, d)
    return out


@pytest.fixture(scope="module")
def plausibility(opensim_data: Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    ref = nm.load_model(opensim_data / GAIT2392)
    ours = dm.build_model(GAIT2392_HEIGHT, ref.total_mass)
    lines = [f"# Default model vs gait2392 at {GAIT2392_HEIGHT} m, {ref.total_mass:.4g} kg", ""]
    # Segment masses: the default table and the others (only the masses, mass centres and inertias
    # depend on the table; the paths, hence moment arms and isometric moments, do not).
    others = [t for t in dm.SEGMENT_TABLES if t != dm.DEFAULT_SEGMENT_TABLE]
    models = {dm.DEFAULT_SEGMENT_TABLE: ours}
    models.update(
        (t, dm.build_model(GAIT2392_HEIGHT, ref.total_mass, segment_table=t)) for t in others
    )
    head = " | ".join(f"{t} [kg] | difference" for t in models)
    lines += [f"| segment | gait2392 [kg] | {head} |", "|---" * (2 + 2 * len(models)) + "|"]
    seg, seg_all = {}, {t: {} for t in models}
    for s, bodies in SEGMENT_BODIES.items():
        g = sum(ref.body_mass(b) for b in bodies)
        cells = []
        for t, m in models.items():
            d = sum(m.body_mass(b) for b in bodies)
            seg_all[t][s] = d / g - 1.0
            cells.append(f"{d:.3f} | {seg_all[t][s]:+.1%}")
        seg[s] = seg_all[dm.DEFAULT_SEGMENT_TABLE][s]
        lines.append(f"| {s} | {g:.3f} | {' | '.join(cells)} |")
    lines.append(f"(default segment table: {dm.DEFAULT_SEGMENT_TABLE})")
    # Moment arms about the main coordinate.
    main = {
        r["muscle"]: r["main_coordinate"] for r in dm.parameters.read_table("muscles_delp1990.csv")
    }
    fourbar = dm.build_model(GAIT2392_HEIGHT, ref.total_mass, knee="fourbar")
    arms, iso = _path_plausibility(ref, ours, main), _isometric_plausibility(ref, ours)
    arms4, iso4 = _path_plausibility(ref, fourbar, main), _isometric_plausibility(ref, fourbar)
    # Handsfield 2014's volumes for the strengths (only F0 differ: same paths and moment arms).
    strong = dm.build_model(GAIT2392_HEIGHT, ref.total_mass, strength="handsfield2014")
    iso_h = _isometric_plausibility(ref, strong)
    lines += [
        "",
        "| muscle | coordinate | gait2392 mean [cm] | default mean [cm] | max error / peak | same sign "
        "| within 30% | four-bar knee: max error / peak | within 30% |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, (err, same, coord, mg, md) in arms.items():
        err4, same4 = arms4[name][:2]
        lines.append(
            f"| {name} | {coord} | {100 * mg:+.2f} | {100 * md:+.2f} | {err:.2f} | "
            f"{'yes' if same else 'NO'} | {'yes' if err <= 0.3 and same else 'no'} | {err4:.2f} | "
            f"{'yes' if err4 <= 0.3 and same4 else 'no'} |"
        )
    lines += [
        "",
        "| coordinate | direction | gait2392 peak [N m] | default peak [N m] | difference "
        "| four-bar knee peak [N m] | difference | handsfield2014 strength peak [N m] | difference |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (c, sign), (v, g, d) in iso.items():
        v4, _, d4 = iso4[(c, sign)]
        vh, _, dh = iso_h[(c, sign)]
        lines.append(
            f"| {c} | {sign} | {g:.1f} | {d:.1f} | {v:+.0%} | {d4:.1f} | {v4:+.0%} | {dh:.1f} "
            f"| {vh:+.0%} |"
        )

    def counts(arms, iso):
        return (
            sum(e <= 0.3 and s for e, s, *_ in arms.values()),
            sum(s for _, s, *_ in arms.values()),
            sum(abs(v) <= 0.3 for v, *_ in iso.values()),
        )

    n_ok, n_sign, n_iso = counts(arms, iso)
    n_ok4, n_sign4, n_iso4 = counts(arms4, iso4)
    lines += [
        "",
        f"moment arms within 30% and same sign: {n_ok}/{len(arms)}; same sign: {n_sign}/{len(arms)}; "
        f"isometric moments within 30%: {n_iso}/{len(iso)}",
        f"four-bar knee: moment arms within 30% and same sign: {n_ok4}/{len(arms)}; same sign: "
        f"{n_sign4}/{len(arms)}; isometric moments within 30%: {n_iso4}/{len(iso)}",
        f"handsfield2014 strength ({dm.HANDSFIELD_SPECIFIC_TENSION / 1e4:g} N/cm^2): isometric "
        f"moments within 30%: {sum(abs(v) <= 0.3 for v, *_ in iso_h.values())}/{len(iso_h)}",
    ]
    text = "\n".join(lines) + "\n"
    out = tmp_path_factory.mktemp("plausibility") / "default_model_vs_gait2392.md"
    out.write_text(text)
    if os.environ.get("NEUROMECH_DEFAULT_MODEL_TABLE"):
        Path(os.environ["NEUROMECH_DEFAULT_MODEL_TABLE"]).write_text(text)
    print(f"\n{text}(written to {out})")
    return {
        "ref": ref,
        "ours": ours,
        "segments": seg,
        "segments_by_table": seg_all,
        "arms": {n: v[:2] for n, v in arms.items()},
        "iso": {k: v[0] for k, v in iso.items()},
        "n_ok": n_ok,
        "n_sign": n_sign,
        "n_iso": n_iso,
        "fourbar": {"n_ok": n_ok4, "n_sign": n_sign4, "n_iso": n_iso4},
        "iso_handsfield": {k: v[0] for k, v in iso_h.items()},
    }


def test_plausibility_total_and_segment_masses(plausibility) -> None:
    assert plausibility["ours"].total_mass == pytest.approx(
        plausibility["ref"].total_mass, rel=1e-12
    )
    by_table = plausibility["segments_by_table"]
    for table, (n_min, within) in MIN_SEGMENTS_WITHIN_10.items():
        seg = by_table[table]
        assert sum(abs(v) <= 0.10 for v in seg.values()) >= n_min, table
        for s in within:
            assert abs(seg[s]) <= 0.10, (table, s)
        assert all(abs(v) <= 0.55 for v in seg.values()), table
    # Dumas et al. 2007 (males) is closer to gait2392 than de Leva 1996 on every segment but the
    # foot (measured, 1.80 m / 75.16 kg: Dumas pelvis -9.6%, torso +8.2%, thigh -0.8%, shank -2.9%,
    # foot -42.5%; de Leva -28.7%, +7.8%, +14.4%, -12.2%, -34.3%). No cited table reaches
    # gait2392's foot (2.1% of body mass; Dumas 1.2%, de Leva 1.37%).
    dumas, deleva = by_table["dumas2007"], by_table["deleva1996"]
    for s in ("pelvis", "thigh", "shank"):
        assert abs(dumas[s]) < abs(deleva[s]), s


def test_plausibility_moment_arms(plausibility) -> None:
    arms = plausibility["arms"]
    # Left and right legs mirror each other: the same verdict per muscle.
    for n, v in arms.items():
        if n.endswith("_r"):
            assert v == pytest.approx(arms[n[:-2] + "_l"], abs=1e-9), n
    assert plausibility["n_ok"] >= MIN_ARMS_WITHIN_30
    assert plausibility["n_sign"] >= MIN_ARMS_SAME_SIGN


def test_plausibility_fourbar_knee(plausibility) -> None:
    """The four-bar knee (measured at 1.80 m): fewer knee moment arms like gait2392's than the hinge
    (semimem 0.18 -> 0.51 of the peak, biceps femoris long / short head 0.19 / 0.16 -> 0.63 / 0.56;
    the quadriceps follow the femur's patella path and do not change). Its instantaneous flexion centre moves 10 mm posterior and 9 mm
    proximal by 90 deg of flexion, gait2392's 5 mm posterior and 6 mm distal; so the four-bar is not
    the default. Lower bounds: its own measured figures (same-sign bound as for the hinge)."""
    f = plausibility["fourbar"]
    assert f["n_ok"] >= MIN_FOURBAR_ARMS_WITHIN_30
    assert f["n_sign"] >= MIN_ARMS_SAME_SIGN
    assert f["n_iso"] >= MIN_FOURBAR_ISOMETRIC_WITHIN_30


def test_plausibility_isometric_moments(plausibility) -> None:
    assert plausibility["n_iso"] >= MIN_ISOMETRIC_WITHIN_30
    for v in plausibility["iso"].values():
        assert -0.7 <= v <= 3.5


def test_plausibility_isometric_moments_handsfield_strength(plausibility) -> None:
    """strength="handsfield2014" (30 N/cm^2): the hip flexion and internal rotation moments that
    Delp's forces leave 39% and 41% short come within 30% of gait2392's (measured -22% and -27%);
    the ankle dorsiflexion moment does not (measured -46%: Handsfield's tibialis anterior volume
    gives 442 N at 1.80 m, against Delp's 603 N)."""
    iso, delp = plausibility["iso_handsfield"], plausibility["iso"]
    assert sum(abs(v) <= 0.3 for v in iso.values()) >= MIN_HANDSFIELD_ISOMETRIC_WITHIN_30
    for key in (("hip_flexion_r", "+"), ("hip_rotation_r", "+")):
        assert delp[key] < -0.3 and abs(iso[key]) <= 0.3, key
    assert iso[("ankle_angle_r", "+")] < -0.3


# Figures measured when the model was built (README, "The default model"); lower bounds so that a
# change that makes the model less like gait2392 fails here.
#: Per segment table: (segments within 10% of gait2392, the segments that must be among them).
MIN_SEGMENTS_WITHIN_10 = {
    "dumas2007": (4, ("pelvis", "torso", "thigh", "shank")),
    "deleva1996": (1, ("torso",)),
    "dumas2007_female": (3, ("pelvis", "torso", "shank")),
}
MIN_ARMS_WITHIN_30 = 92
MIN_ARMS_SAME_SIGN = 92
MIN_ISOMETRIC_WITHIN_30 = 16
MIN_HANDSFIELD_ISOMETRIC_WITHIN_30 = 17
MIN_FOURBAR_ARMS_WITHIN_30 = 86
MIN_FOURBAR_ISOMETRIC_WITHIN_30 = 15


def test_cli_export_and_model_demo_use_the_default_model(tmp_path: Path) -> None:
    """`neuromech default-model OUT` writes the default model (format 40600) at the given height
    and mass; `neuromech demo OUT` loads it and runs the model demo (without a model, `demo` runs
    the balance experiment: tests/python/test_experiment.py)."""
    import subprocess
    import sys

    def cli(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "neuromech", *args], capture_output=True, text=True
        )

    small = tmp_path / "s1.osim"
    out = cli("default-model", str(small), "--height", "1.72", "--mass", "68")
    assert out.returncode == 0, out.stderr
    assert "1.72 m, 68 kg" in out.stdout
    out = cli("demo", str(small), "--poses", "3")
    assert out.returncode == 0, out.stderr
    assert "total mass 68 kg" in out.stdout and "[3/3] done: 3 poses" in out.stdout
    path = tmp_path / "subject.osim"
    out = cli("default-model", str(path), "--height", "1.79", "--mass", "84.5")
    assert out.returncode == 0, out.stderr
    model = nm.load_model(path)
    assert model.total_mass == pytest.approx(84.5, rel=1e-12) and model.nq == 23
    other = "deleva1996" if dm.DEFAULT_SEGMENT_TABLE != "deleva1996" else "dumas2007"
    dumas = tmp_path / "other.osim"
    out = cli(
        "default-model", str(dumas), "--height", "1.79", "--mass", "84.5",
        "--segment-table", other, "--knee", "fourbar",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert f"{other} segments, fourbar knee" in out.stdout
    d = nm.load_model(dumas)
    ref = dm.build_model(1.79, 84.5, segment_table=other, knee="fourbar")
    assert d.body_mass("femur_r") == ref.body_mass("femur_r") != model.body_mass("femur_r")
    q = np.array(d.default_q)
    q[d.coordinate_index("knee_angle_r")] = -1.0
    np.testing.assert_array_equal(d.marker_positions(q), ref.marker_positions(q))
    assert path.read_text().startswith(
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40600">'
    )
    # --strength handsfield2014: the file carries the subject-scaled forces.
    strong = tmp_path / "strong.osim"
    out = cli("default-model", str(strong), "--height", "1.79", "--mass", "84.5",
              "--strength", "handsfield2014")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "hinge knee, handsfield2014 strength" in out.stdout
    want = dm.muscle_table(dm.make_parameters(1.79, 84.5, strength="handsfield2014"))
    got = max_isometric_forces(nm.load_model(strong))
    assert got["soleus_r"] == pytest.approx(want["soleus_r"]["max_isometric_force"], rel=1e-12)
    assert got["soleus_r"] != max_isometric_forces(model)["soleus_r"]
    out = cli("default-model", str(strong), "--strength", "ward2009")
    assert out.returncode == 2 and "invalid choice: 'ward2009'" in out.stderr


def test_static_optimization_finds_standing_activations() -> None:
    """19-DoF model in a slightly crouched stance, half the body weight under each foot at the point
    below the mass centre (so the pelvis residuals vanish): the joint moments of inverse dynamics are
    met by muscle activations in [0.01, 1] (static optimisation, min sum a^2, the Thelen muscles at
    fiber-tendon equilibrium, solved by Newton steps on the bounded least-norm QP)."""
    model = dm.build_model(1.72, 68.0, lock=dm.LOCK_19DOF)
    pose = {"hip_flexion": 15, "knee_angle": -25, "ankle_angle": 10}
    q = nm.pose_from_dict(
        model,
        {**{f"{k}_{s}": v for k, v in pose.items() for s in "rl"}, "lumbar_extension": -5},
        degrees=True,
    )
    weight = model.total_mass * 9.80665
    com = model.center_of_mass(q)
    forces = np.zeros((model.num_bodies, 6))
    for s in "rl":
        origin = model.body_transform(q, f"calcn_{s}")[:3, 3]
        f = np.array([0.0, weight / 2, 0.0])
        forces[model.body_index(f"calcn_{s}"), :3] = np.cross(
            np.array([com[0], 0.0, origin[2]]) - origin, f
        )
        forces[model.body_index(f"calcn_{s}"), 3:] = f
    tau = model.inverse_dynamics(q, np.zeros(model.nu), np.zeros(model.nu), forces)
    names = list(model.coordinate_names)
    pelvis = [i for i, c in enumerate(names) if c.startswith("pelvis")]
    rows = [i for i in range(model.nu) if i not in pelvis]
    assert np.abs(tau[pelvis]).max() < 1e-9 * weight
    assert np.abs(tau[rows]).max() > 10.0  # the knees and the back carry real moments

    paths, muscles = _core.PathSet(model), _core.MuscleSet(model)
    idx = [list(paths.names).index(n) for n in muscles.names]
    lengths = np.asarray(paths.lengths(model, q))[idx]
    R = np.asarray(paths.moment_arms(model, q))[idx][:, rows].T
    n, zero = len(idx), np.zeros(len(idx))

    def force(a):
        return muscles.equilibrium(lengths, zero, a)["tendon_force"]

    a = np.full(n, 0.01)
    qp = _core.BoundedQP(len(rows), n)
    for _ in range(8):
        f0, f1 = force(a), force(np.minimum(a + 1e-3, 1.0))
        A = R * ((f1 - f0) / (np.minimum(a + 1e-3, 1.0) - a))
        a, res = qp.solve(A, tau[rows] - R @ f0 + A @ a, np.ones(n), np.full(n, 0.01), np.ones(n))
        assert res.status == _core.QPStatus.optimal
    err = np.abs(R @ force(a) - tau[rows]).max()
    print(
        f"standing static optimisation: max |R F(a) - tau| = {err:.1e} N m, max activation {a.max():.3f}"
    )
    assert err < 1e-6
    assert a.min() >= 0.01 - 1e-12 and a.max() < 1.0
