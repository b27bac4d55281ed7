"""Quadratic response surfaces (eq. 1): exact recovery, noise bounds from the LS covariance, I/O, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from neuromech import surrogate as sg

OUTS = sg.DEFAULT_OUTPUTS


def trial_like(n: int = 600, seed: int = 0) -> pd.DataFrame:
    """A CoM ground projection wandering a few cm around (0.08, -0.02) m, as after a perturbation."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 3, n)
    X = 0.08 + 0.03 * np.sin(2.1 * t) * np.exp(-0.3 * t) + 0.004 * rng.standard_normal(n)
    Y = -0.02 + 0.012 * np.sin(3.3 * t + 0.4) + 0.004 * rng.standard_normal(n)
    return pd.DataFrame({"com_x": X, "com_z": Y}, index=pd.Index(t, name="time"))


TRUE = np.array(
    [
        [0.10, 1.2, -0.3, 4.0, -2.0, 1.5],  # swing foot x
        [0.15, 0.2, 0.1, -3.0, 1.0, 0.5],  # swing foot y (lifted)
        [-0.12, -0.1, 0.9, 0.7, 2.5, -1.0],  # swing foot z
        [0.02, 0.8, 0.05, -1.0, 0.3, 0.2],  # torso x
        [1.30, 0.05, -0.02, -0.4, 0.1, 0.3],  # torso y
        [0.00, 0.1, 0.95, 0.2, -0.5, 2.0],  # torso z
    ]
)


def with_outputs(df: pd.DataFrame, noise: float = 0.0, seed: int = 1) -> pd.DataFrame:
    A = sg.design_matrix(df["com_x"], df["com_z"])
    Z = A @ TRUE.T + noise * np.random.default_rng(seed).standard_normal((len(df), len(OUTS)))
    return df.assign(**{name: Z[:, i] for i, name in enumerate(OUTS)})


def test_recovers_coefficients_exactly_without_noise() -> None:
    trial = with_outputs(trial_like())
    s = sg.fit_surrogate(trial)
    assert s.outputs == OUTS and s.n_samples == 600
    np.testing.assert_allclose(s.coefficients, TRUE, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(s.r2, 1.0, atol=1e-12)
    assert np.all(s.rms < 1e-12)
    pred = s.predict(trial)
    np.testing.assert_allclose(pred.to_numpy(), trial[list(OUTS)].to_numpy(), atol=1e-13)


def test_noisy_fit_within_least_squares_covariance() -> None:
    sigma = 0.002  # 2 mm
    trial = with_outputs(trial_like(seed=3), noise=sigma, seed=4)
    s = sg.fit_surrogate(trial)
    A = sg.design_matrix(trial["com_x"], trial["com_z"])
    se = sigma * np.sqrt(np.diag(np.linalg.inv(A.T @ A)))  # Cov(b) = sigma^2 (A^T A)^-1
    z = (s.coefficients - TRUE) / se
    assert np.all(np.abs(z) < 4.5), z  # 36 coefficients, P(any |z| > 4.5) ~ 2e-4
    # Residual RMS: E[SS_res] = sigma^2 (n - 6); SD of the chi-square relative error ~ sqrt(2/(n-6)).
    n = len(trial)
    expected = sigma * np.sqrt((n - 6) / n)
    np.testing.assert_allclose(s.rms, expected, rtol=5 * np.sqrt(0.5 / (n - 6)))
    Z = trial[list(OUTS)].to_numpy()
    r2 = 1 - ((Z - s.predict(trial).to_numpy()) ** 2).sum(0) / ((Z - Z.mean(0)) ** 2).sum(0)
    np.testing.assert_allclose(s.r2, r2, rtol=1e-12)


def test_evaluate_is_vectorised_and_matches_equation() -> None:
    s = sg.fit_surrogate(with_outputs(trial_like()))
    X, Y = np.meshgrid(np.linspace(0.05, 0.1, 7), np.linspace(-0.03, 0.0, 5))
    Z = s.evaluate(X, Y)
    assert Z.shape == (5, 7, 6)
    direct = (sg.design_matrix(X, Y) @ TRUE.T).reshape(5, 7, 6)
    np.testing.assert_allclose(Z, direct, rtol=1e-10, atol=1e-12)
    assert s.evaluate(0.07, -0.01).shape == (6,)


def test_json_round_trip(tmp_path: Path) -> None:
    s = sg.fit_surrogate(with_outputs(trial_like(), noise=0.001), metadata={"subject": 1})
    s.save(tmp_path / "s.json")
    back = sg.load_surrogate(tmp_path / "s.json")
    np.testing.assert_array_equal(back.coefficients, s.coefficients)
    np.testing.assert_array_equal(back.r2, s.r2)
    assert back.outputs == s.outputs and back.inputs == s.inputs and back.metadata == {"subject": 1}
    (tmp_path / "bad.json").write_text('{"format": "other"}')
    with pytest.raises(ValueError, match="not a neuromech surrogate"):
        sg.load_surrogate(tmp_path / "bad.json")


def test_trial_table_from_model(opensim_data: Path) -> None:
    import neuromech as nm
    from neuromech import io

    d = opensim_data / "gait2392"
    model = nm.load_model(d / "subject01_simbody.osim")
    q = io.coordinates_to_model_units(io.read_storage(d / "subject01_walk1_ik.mot"), model).iloc[
        :40
    ]
    tab = sg.trial_table(model, q)
    assert list(tab.columns) == ["com_x", "com_z", *OUTS]
    i = 11
    qi = q.iloc[i].to_numpy()
    com = np.ravel(model.center_of_mass(qi))
    np.testing.assert_allclose(tab[["com_x", "com_z"]].iloc[i], com[[0, 2]], rtol=1e-14)
    T = model.body_transform(qi, "calcn_l")
    foot = T[:3, :3] @ np.ravel(model.body_mass_center("calcn_l")) + T[:3, 3]
    np.testing.assert_allclose(
        tab[["swing_foot_x", "swing_foot_y", "swing_foot_z"]].iloc[i], foot, atol=1e-12
    )
    s = sg.fit_surrogate(tab)
    assert s.outputs == OUTS and np.all(s.r2 <= 1.0)


def test_reexported_from_package() -> None:
    import neuromech as nm

    assert nm.fit_surrogate is sg.fit_surrogate and nm.Surrogate is sg.Surrogate
    for name in nm.__all__:
        assert getattr(nm, name) is not None


def test_errors() -> None:
    trial = with_outputs(trial_like())
    with pytest.raises(ValueError, match="at least 7"):
        sg.fit_surrogate(trial.iloc[:6], min_span=0.0)
    line = trial.assign(com_z=2.0 * trial["com_x"] - 0.1)  # samples on a line
    with pytest.raises(ValueError, match="rank-deficient"):
        sg.fit_surrogate(line)
    # Neither input moves: each output is its mean (b0 only).
    still = sg.fit_surrogate(trial.assign(com_x=0.08, com_z=0.0))
    assert still.dropped_terms == sg.TERMS[1:]
    np.testing.assert_allclose(still.coefficients[:, 0], trial[list(OUTS)].mean(), rtol=1e-12)
    np.testing.assert_array_equal(still.coefficients[:, 1:], 0.0)
    with pytest.raises(ValueError, match="min_span must be >= 0"):
        sg.fit_surrogate(trial, min_span=-1.0)
    nan = trial.copy()
    nan.iloc[10, nan.columns.get_loc("torso_y")] = np.nan
    with pytest.raises(ValueError, match="'torso_y' is not finite at row 10"):
        sg.fit_surrogate(nan)
    with pytest.raises(ValueError, match="not in the table"):
        sg.fit_surrogate(trial, outputs=["pelvis_x"])
    s = sg.fit_surrogate(trial, time_window=(0.0, 1.0))
    assert s.n_samples == int((trial.index <= 1.0).sum())


def test_terms_of_an_input_that_hardly_moves_are_not_fitted(tmp_path: Path) -> None:
    """The lateral CoM of an anterior-posterior trial spans ~1 mm: its terms (Y, XY, Y^2) are
    dropped and the X-only surfaces are recovered; fitting all six on that span instead yields
    coefficients orders of magnitude off, which the closed loop then extrapolates."""
    rng = np.random.default_rng(7)
    df = trial_like()
    df["com_z"] = -0.02 + 0.0005 * rng.standard_normal(len(df))  # 4 mm span at most
    assert np.ptp(df["com_z"]) < 0.005 < np.ptp(df["com_x"])
    # Outputs that depend on X only, plus 0.2 mm of measurement noise.
    truth = TRUE.copy()
    truth[:, [2, 4, 5]] = 0.0
    A = sg.design_matrix(df["com_x"], df["com_z"])
    Z = A @ truth.T + 2e-4 * rng.standard_normal((len(df), len(OUTS)))
    trial = df.assign(**{name: Z[:, i] for i, name in enumerate(OUTS)})
    s = sg.fit_surrogate(trial)
    assert s.dropped_terms == ("Y", "XY", "Y^2")
    np.testing.assert_array_equal(s.coefficients[:, [2, 4, 5]], 0.0)
    # X-only least squares on [1, X, X^2] is the independent reference.
    B = np.column_stack([np.ones(len(df)), df["com_x"], df["com_x"] ** 2])
    ref, *_ = np.linalg.lstsq(B, Z, rcond=None)
    np.testing.assert_allclose(s.coefficients[:, [0, 1, 3]], ref.T, rtol=1e-8, atol=1e-10)
    # All six on the 1 mm span: the Y^2 coefficients blow up (the failure the rule prevents).
    full = sg.fit_surrogate(trial, min_span=0.0)
    assert full.dropped_terms == ()
    assert np.abs(full.coefficients[:, 5]).max() > 100 * np.abs(truth[:, 5]).max() + 10
    # The dropped terms survive the JSON round trip.
    s.save(tmp_path / "s.json")
    assert sg.load_surrogate(tmp_path / "s.json").dropped_terms == ("Y", "XY", "Y^2")


def test_domain_distance_is_the_distance_to_the_nearest_segment() -> None:
    # An L-shaped path (0,0) -> (1,0) -> (1,1): distances by hand.
    dom = sg.SurrogateDomain(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    X = np.array([0.5, 1.4, -0.3, 0.7, 1.0, 2.0])
    Y = np.array([0.3, 0.5, -0.4, 0.2, 0.5, 2.0])
    want = [0.3, 0.4, 0.5, 0.2, 0.0, np.hypot(1.0, 1.0)]
    np.testing.assert_allclose(dom.distance(X, Y), want, atol=1e-15)
    assert dom.distance(0.5, 0.3).shape == ()
    # One point: the Euclidean distance.
    np.testing.assert_allclose(sg.SurrogateDomain([[0.1, 0.2]]).distance(0.4, 0.6), 0.5)


def test_domain_distance_matches_a_brute_force_over_densely_sampled_segments() -> None:
    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(0, 0.01, (12, 2)), axis=0)
    dom = sg.SurrogateDomain(path)
    f = np.linspace(0, 1, 20001)[:, None]
    dense = np.concatenate([a + f * (b - a) for a, b in zip(path[:-1], path[1:])])
    pts = rng.normal(path.mean(axis=0), 0.03, (200, 2))
    brute = np.sqrt(((pts[:, None, :] - dense[None]) ** 2).sum(axis=-1)).min(axis=1)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1).max()
    got = dom.distance(pts[:, 0], pts[:, 1])
    assert np.all(got <= brute + 1e-15) and np.all(brute - got <= seg / 20000)
    # Many points go through in chunks with the same result; shapes broadcast.
    many = np.tile(pts, (1000, 1))
    np.testing.assert_array_equal(dom.distance(many[:, 0], many[:, 1]), np.tile(got, 1000))
    assert dom.distance(pts[:, 0].reshape(20, 10), 0.0).shape == (20, 10)


def test_domain_of_samples_thins_the_path_and_stays_within_a_step_of_every_sample() -> None:
    t = np.linspace(0, 2.5, 2000)
    X, Y = 0.05 * np.cos(t), 0.02 * np.sin(t)  # an arc about 9 cm long
    step = 0.001
    dom = sg.SurrogateDomain.of_samples(X, Y, step=step)
    P = dom.path
    assert 60 < len(P) < 120  # about one point per millimetre of path
    np.testing.assert_array_equal(P[0], [X[0], Y[0]])
    np.testing.assert_array_equal(P[-1], [X[-1], Y[-1]])
    gaps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    assert gaps[:-1].min() >= step
    assert dom.distance(X, Y).max() <= step
    with pytest.raises(ValueError, match="step must be finite and > 0"):
        sg.SurrogateDomain.of_samples(X, Y, step=0.0)
    with pytest.raises(ValueError, match="no samples"):
        sg.SurrogateDomain.of_samples([], [])
    with pytest.raises(ValueError, match=r"path must be \(n >= 1, 2\)"):
        sg.SurrogateDomain(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="not finite"):
        sg.SurrogateDomain([[0.0, np.nan]])


def test_fit_keeps_the_domain_of_its_samples_and_saves_it(tmp_path: Path) -> None:
    df = with_outputs(trial_like())
    s = sg.fit_surrogate(df, time_window=(0.5, 3.0))
    used = df[df.index >= 0.5]
    # Every fitted sample lies within a millimetre of the path; the samples outside the window
    # are not part of it (the path starts at the window's first sample).
    assert s.domain.distance(used.com_x, used.com_z).max() <= 0.001
    np.testing.assert_array_equal(s.domain.path[0], used[["com_x", "com_z"]].iloc[0])
    s.save(tmp_path / "s.json")
    back = sg.load_surrogate(tmp_path / "s.json")
    np.testing.assert_array_equal(back.domain.path, s.domain.path)
    # A surrogate saved without a domain (older files) loads with none.
    d = s.to_dict()
    del d["domain"]
    assert sg.Surrogate.from_dict(d).domain is None
    d["domain"] = {"points": []}
    with pytest.raises(ValueError, match="lacks entry 'path'"):
        sg.Surrogate.from_dict(d, source="f.json")


def test_principal_axes_fit_equals_the_inputs_fit_when_nothing_is_dropped() -> None:
    """A full quadratic in rotated coordinates spans the same functions as one in (X, Y): with no
    term dropped the principal-axis fit is the same least-squares fit (analytic identity)."""
    trial = with_outputs(trial_like(seed=5), noise=0.001, seed=6)
    a = sg.fit_surrogate(trial)
    p = sg.fit_surrogate(trial, axes="principal")
    assert a.axes == "inputs" and p.axes == "principal" and p.dropped_terms == ()
    np.testing.assert_allclose(p.coefficients, a.coefficients, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(p.rms, a.rms, rtol=1e-9)
    np.testing.assert_allclose(p.r2, a.r2, rtol=1e-9)


def test_principal_axes_fit_is_constant_across_a_near_line_path(tmp_path: Path) -> None:
    """A CoM path along a slanted near-line (3 mm wide, 8 cm long, as after a 12 cm translation)
    whose small wobble across it comes with a 4 mm wobble of the outputs (in a trial both follow
    the same dynamics), on top of a quadratic in the along-path coordinate. The principal-axis fit
    drops the terms across the path (V, UV, V^2), equals the least-squares quadratic in the
    along-path coordinate (independent reference: lstsq on [1, u, u^2]) and is constant across
    it; the inputs fit uses all six terms and reads the wobble as a slope across the path, so 1
    cm off it its outputs move by centimetres (the closed loop's failure at 12 cm)."""
    rng = np.random.default_rng(11)
    n = 500
    t = np.linspace(0.0, 1.0, n)
    axis = np.array([np.cos(0.3), -np.sin(0.3)])  # slanted 17 deg in the (X, Y) plane
    across = np.array([-axis[1], axis[0]])
    s_along = 0.08 * t
    wobble = np.sin(2 * np.pi * 6 * t)
    s_across = 0.0015 * wobble
    P = np.array([0.02, -0.01]) + np.outer(s_along, axis) + np.outer(s_across, across)
    coef = np.array([[0.1, 0.6, -3.0], [1.3, -0.2, 1.5]])  # two outputs: c0 + c1 s + c2 s^2
    Z = coef[:, 0] + np.outer(s_along, coef[:, 1]) + np.outer(s_along**2, coef[:, 2])
    Z = Z + 0.004 * wobble[:, None] + 2e-4 * rng.standard_normal(Z.shape)
    df = pd.DataFrame({"com_x": P[:, 0], "com_z": P[:, 1], "a": Z[:, 0], "b": Z[:, 1]})
    p = sg.fit_surrogate(df, outputs=["a", "b"], axes="principal", min_span=0.01)
    assert p.dropped_terms == ("V", "UV", "V^2")
    # The reference: least squares on the samples' own principal coordinate.
    centred = P - P.mean(axis=0)
    _, vec = np.linalg.eigh(np.cov(centred.T))
    u = centred @ vec[:, -1]
    B = np.column_stack([np.ones(n), u, u * u])
    ref, *_ = np.linalg.lstsq(B, Z, rcond=None)
    np.testing.assert_allclose(p.evaluate(P[:, 0], P[:, 1]), B @ ref, atol=1e-12)
    # Constant across the path: 1 cm to either side of a point on it.
    mid = P.mean(axis=0)
    side = vec[:, 0] * 0.01
    at = [p.evaluate(*(mid + k * side)) for k in (-1, 0, 1)]
    np.testing.assert_allclose(at[0], at[1], atol=1e-12)
    np.testing.assert_allclose(at[2], at[1], atol=1e-12)
    # The inputs fit (both inputs span > 5 mm) fits all six and extrapolates across the path.
    a = sg.fit_surrogate(df, outputs=["a", "b"])
    assert a.dropped_terms == ()
    jump = np.abs(a.evaluate(*(mid + side)) - a.evaluate(*mid))
    assert np.all(jump > 0.01), jump  # measured 2.6-2.7 cm where the along-path quadratic: 0
    # axes survives the JSON round trip; a file without it is an inputs fit.
    p.save(tmp_path / "p.json")
    back = sg.load_surrogate(tmp_path / "p.json")
    assert back.axes == "principal" and back.dropped_terms == ("V", "UV", "V^2")
    d = p.to_dict()
    del d["axes"]
    assert sg.Surrogate.from_dict(d).axes == "inputs"
    d["axes"] = "polar"
    with pytest.raises(ValueError, match=r"p\.json: axes must be one of \['inputs', 'principal'\]"):
        sg.Surrogate.from_dict(d, source="p.json")
    with pytest.raises(ValueError, match="fit_surrogate: axes must be one of"):
        sg.fit_surrogate(df, outputs=["a", "b"], axes="pca")


def test_linear_outputs_are_the_least_squares_planes_and_the_others_unchanged(
    tmp_path: Path,
) -> None:
    """``linear_outputs`` fits the named outputs by [1, X, Y] only (independent reference: lstsq
    on that design), leaves the other outputs' fit as it was (same coefficients, R^2, RMS), and
    recovers a plane exactly; it survives the JSON round trip (a file without it: none)."""
    trial = with_outputs(trial_like(seed=7), noise=0.001, seed=8)
    plane = np.array([0.05, 0.7, -0.4])
    X, Y = trial["com_x"].to_numpy(), trial["com_z"].to_numpy()
    trial["torso_z"] = plane[0] + plane[1] * X + plane[2] * Y
    full = sg.fit_surrogate(trial)
    lin = sg.fit_surrogate(trial, linear_outputs=["swing_foot_z", "torso_z"])
    assert lin.linear_outputs == ("swing_foot_z", "torso_z") and full.linear_outputs == ()
    i, j = OUTS.index("swing_foot_z"), OUTS.index("torso_z")
    A = np.column_stack([np.ones_like(X), X, Y])
    ref, *_ = np.linalg.lstsq(A, trial["swing_foot_z"].to_numpy(), rcond=None)
    np.testing.assert_allclose(lin.coefficients[i], [*ref, 0, 0, 0], rtol=1e-8, atol=1e-12)
    resid = trial["swing_foot_z"].to_numpy() - A @ ref
    assert lin.rms[i] == pytest.approx(np.sqrt(np.mean(resid**2)), rel=1e-9)
    assert lin.r2[i] < full.r2[i]  # the quadratic terms explained some of it
    np.testing.assert_allclose(lin.coefficients[j], [*plane, 0, 0, 0], rtol=1e-9, atol=1e-12)
    assert lin.rms[j] < 1e-12
    others = [k for k in range(len(OUTS)) if k not in (i, j)]
    np.testing.assert_allclose(lin.coefficients[others], full.coefficients[others], rtol=1e-9)
    np.testing.assert_allclose(lin.r2[others], full.r2[others], rtol=1e-9)
    # With principal axes on a near-line path: the line along the path (lstsq on [1, u]).
    n = 400
    t = np.linspace(0.0, 1.0, n)
    axis = np.array([np.cos(0.4), np.sin(0.4)])
    P = np.outer(0.1 * t, axis) + np.outer(0.001 * np.sin(40 * t), [-axis[1], axis[0]])
    z = 0.02 * np.sin(3 * t)  # a hump along the path
    df = pd.DataFrame({"com_x": P[:, 0], "com_z": P[:, 1], "torso_z": z, "torso_x": z})
    p = sg.fit_surrogate(
        df,
        outputs=["torso_x", "torso_z"],
        axes="principal",
        min_span=0.01,
        linear_outputs=["torso_z"],
    )
    centred = P - P.mean(axis=0)
    u = centred @ np.linalg.eigh(np.cov(centred.T))[1][:, -1]
    for terms, k in (([np.ones(n), u], 1), ([np.ones(n), u, u * u], 0)):
        B = np.column_stack(terms)
        ref, *_ = np.linalg.lstsq(B, z, rcond=None)
        np.testing.assert_allclose(p.evaluate(P[:, 0], P[:, 1])[:, k], B @ ref, atol=1e-12)
    np.testing.assert_allclose(p.coefficients[1, 3:], 0.0, atol=1e-12)
    # JSON.
    lin.save(tmp_path / "lin.json")
    assert sg.load_surrogate(tmp_path / "lin.json").linear_outputs == ("swing_foot_z", "torso_z")
    d = lin.to_dict()
    del d["linear_outputs"]
    assert sg.Surrogate.from_dict(d).linear_outputs == ()
    # Errors name the option and the outputs.
    with pytest.raises(ValueError, match=r"linear_outputs \['pelvis_z'\] are not outputs"):
        sg.fit_surrogate(trial, linear_outputs=["pelvis_z"])
    with pytest.raises(ValueError, match="linear_outputs must be a sequence of output names"):
        sg.fit_surrogate(trial, linear_outputs="torso_z")
