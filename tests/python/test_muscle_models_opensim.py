"""Hill-type muscle models against OpenSim (PyPI ``opensim`` 4.6).

For each reference model (gait2392: 92 Thelen2003Muscle; arm26: 6 Thelen2003Muscle with
wrapping paths; gait10dof18musc: 18 Millard2012EquilibriumMuscle; 2D_gait: 18
DeGrooteFregly2016Muscle with rigid tendons) and for variants written to a temporary folder
(Millard with a rigid tendon and without damping, De Groote with a compliant tendon), >= 50
seeded random poses, speeds, activations and excitations are evaluated

* by OpenSim, in a subprocess (this file run as a script; the PyPI package bundles Simbody 3.9,
  neuromech links Debian's 3.7, and the two must not share a process): set q, u, each muscle's
  activation and an initial fiber length, ``Muscle.computeEquilibrium`` per muscle (what
  ``Model.equilibrateMuscles`` does), set the excitations as the model's controls, realize to
  Acceleration, read the muscle's getters and its activation state derivative;
* by neuromech: ``MuscleSet.equilibrium`` at the MTU lengths and speeds, from neuromech's own
  ``PathSet`` where the paths do not wrap (and checked against OpenSim's ``getLength``), from
  OpenSim's ``getLength``/``getLengtheningSpeed`` for arm26; ``MuscleSet.activation_derivative``.

Set ``NEUROMECH_MUSCLE_ERROR_TABLE=path.md`` to write the maximum errors as a table.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from opensim_oracle import call_script

pytestmark = pytest.mark.opensim

NPOSE = 50
FORCE_TOL = 1e-6  # relative (floored at 1e-6 F_max): tendon, active and passive fiber force
LENGTH_TOL = 1e-9  # relative to the optimal fiber length: fiber length; absolute [rad]: pennation
VELOCITY_TOL = 1e-6  # relative (floored at 1e-4 v_max l_opt): fiber velocity
ADOT_TOL = 1e-9  # relative (floored at 1 /s): activation derivative
PATH_TOL = 1e-12  # m, m/s: neuromech's path lengths and speeds vs OpenSim's
TIMEOUT = 600.0

QUANTITIES = {
    "tendon_force": "getTendonForce",
    "active_fiber_force": "getActiveFiberForce",
    "passive_fiber_force": "getPassiveFiberForce",
    "fiber_length": "getFiberLength",
    "pennation_angle": "getPennationAngle",
    "fiber_velocity": "getFiberVelocity",
    "activation": "getActivation",
}

# Max errors measured, by (model, quantity), for the optional table.
ERRORS: dict[tuple[str, str], float] = {}


# ---------------------------------------------------------------------------------------------
# The subprocess side: imports opensim, never neuromech.


def _oracle_main(req_path: str, out_path: str) -> None:
    import opensim as osim

    osim.Logger.setLevelString("error")
    payload = json.loads(Path(req_path).read_text())
    model = osim.Model(payload["model"])
    model.updControllerSet().clearAndDestroy()
    cset = model.getCoordinateSet()
    for i in range(cset.getSize()):
        c = cset.get(i)
        c.setDefaultLocked(False)
        c.setDefaultClamped(False)
        c.setDefaultIsPrescribed(False)
    state = model.initSystem()
    # Every muscle of the model: the ForceSet's and those listed under <components>.
    by_name = {}
    for comp in model.getComponentsList():
        mu = osim.Muscle.safeDownCast(comp)
        if mu is not None:
            by_name[mu.getName()] = mu
    names = list(payload["muscles"])
    if sorted(by_name) != sorted(names):
        raise RuntimeError(f"muscle names differ: {sorted(by_name)} vs {sorted(names)}")
    muscles, concrete = [], []
    for n in names:
        mu = by_name[n]
        cls = getattr(osim, mu.getConcreteClassName())
        muscles.append(mu)
        concrete.append(cls.safeDownCast(mu))
    # Where each muscle's control sits in the model's control vector.
    probe = osim.State(state)
    model.realizeVelocity(probe)
    controls = model.updControls(probe)
    ctrl_index = []
    for mu in muscles:
        v = osim.Vector(controls.size(), 0.0)
        mu.setControls(osim.Vector(1, 1.0), v)
        ctrl_index.append(int(np.flatnonzero(v.to_numpy())[0]))

    coords = list(payload["coordinates"])
    q_all, u_all = np.asarray(payload["q"]), np.asarray(payload["u"])
    act, exc = np.asarray(payload["activation"]), np.asarray(payload["excitation"])
    npose, nm_ = act.shape
    out = {k: np.full((npose, nm_), np.nan) for k in [*QUANTITIES, "length", "speed", "adot", "ok"]}
    messages = []
    for k in range(npose):
        s = osim.State(state)
        for j, name in enumerate(coords):
            c = cset.get(name)
            c.setValue(s, float(q_all[k, j]), False)
            c.setSpeedValue(s, float(u_all[k, j]))
        for i, (mu, cm) in enumerate(zip(muscles, concrete)):
            if not mu.get_ignore_activation_dynamics():
                cm.setActivation(s, float(act[k, i]))
            if mu.getConcreteClassName() == "DeGrooteFregly2016Muscle":
                if not mu.get_ignore_tendon_compliance():
                    cm.setNormalizedTendonForce(s, 0.5)
            elif not mu.get_ignore_tendon_compliance():
                cm.setFiberLength(s, mu.getOptimalFiberLength())
        model.realizeVelocity(s)
        ok = np.ones(nm_)
        for i, mu in enumerate(muscles):
            try:
                if payload.get("millard_solve_for_velocity") and concrete[
                    i
                ].getConcreteClassName() == ("Millard2012EquilibriumMuscle"):
                    concrete[i].computeFiberEquilibrium(s, True)
                else:
                    mu.computeEquilibrium(s)
            except Exception as e:  # MuscleCannotEquilibrate and friends
                ok[i] = 0.0
                messages.append(f"pose {k} {names[i]}: {str(e)[:300]}")
        model.realizeVelocity(s)
        ctrl = model.updControls(s)
        for i in range(nm_):
            ctrl.set(ctrl_index[i], float(exc[k, i]))
        model.setControls(s, ctrl)
        try:
            model.realizeAcceleration(s)
        except Exception as e:
            messages.append(f"pose {k}: realizeAcceleration failed: {str(e)[:300]}")
            out["ok"][k] = 0.0
            continue
        out["ok"][k] = ok
        for i, mu in enumerate(muscles):
            out["length"][k, i] = mu.getLength(s)
            out["speed"][k, i] = mu.getLengtheningSpeed(s)
            if not ok[i]:
                continue
            for key, getter in QUANTITIES.items():
                out[key][k, i] = getattr(mu, getter)(s)
            if not mu.get_ignore_activation_dynamics():
                out["adot"][k, i] = mu.getStateVariableDerivativeValue(s, "activation")
    out["messages"] = np.array(messages if messages else [""], dtype=str)
    np.savez(out_path, **out)


def run_muscle_oracle(request: dict[str, Any]) -> dict[str, np.ndarray]:
    """Runs :func:`_oracle_main` (this file as a script, without PYTHONPATH) through
    :func:`opensim_oracle.call_script`."""
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return call_script(
        Path(__file__),
        request,
        "OpenSim muscle oracle",
        TIMEOUT,
        prefix="nm_muscle_oracle_",
        env=env,
    )


if __name__ == "__main__":
    _oracle_main(sys.argv[1], sys.argv[2])
    sys.exit(0)


# ---------------------------------------------------------------------------------------------
# The test side: imports neuromech, never opensim.

import neuromech as nm  # noqa: E402
from neuromech import _core  # noqa: E402


def _variant(src: Path, dst: Path, edit) -> Path:
    dst.write_text(edit(src.read_text()))
    return dst


def _millard_rigid(text: str) -> str:
    return re.sub(
        r'(<Millard2012EquilibriumMuscle name="[^"]*">)',
        r"\1<ignore_tendon_compliance>true</ignore_tendon_compliance>",
        text,
    )


def _millard_undamped(text: str) -> str:
    return re.sub(
        r'(<Millard2012EquilibriumMuscle name="[^"]*">)',
        r"\1<fiber_damping>0</fiber_damping>",
        text,
    )


def _degroote_compliant(text: str) -> str:
    return text.replace(
        "<ignore_tendon_compliance>true</ignore_tendon_compliance>",
        "<ignore_tendon_compliance>false</ignore_tendon_compliance>",
    )


# label: (reference file, variant edit or None, whether the paths wrap, whether OpenSim solves with
# Millard's computeFiberEquilibrium(s, solveForVelocity=True) instead of equilibrateMuscles).
# OpenSim 4.6 passes solveForVelocity on as estimateMuscleFiberState's `staticSolution`, so both
# calls give the static solution; neuromech's default (millard_solve_for_velocity=False) matches
# both, and this case guards that reading of OpenSim.
CASES: dict[str, tuple[str, Any, bool, bool]] = {
    "gait2392_thelen": ("gait2392/gait2392_thelen2003muscle.osim", None, False, False),
    "arm26_thelen": ("arm26/arm26_v40000.osim", None, True, False),
    "gait10dof_millard": ("gait10dof18musc/subject01.osim", None, False, False),
    "gait10dof_millard_solveForVelocity": ("gait10dof18musc/subject01.osim", None, False, True),
    "gait10dof_millard_rigid": ("gait10dof18musc/subject01.osim", _millard_rigid, False, False),
    "gait10dof_millard_undamped": (
        "gait10dof18musc/subject01.osim",
        _millard_undamped,
        False,
        False,
    ),
    "2D_gait_degroote_rigid": ("gait2d/2D_gait.osim", None, False, False),
    "2D_gait_degroote_compliant": ("gait2d/2D_gait.osim", _degroote_compliant, False, False),
}


def _sample(model: nm.Model, nmus: int, seed_text: str, npose: int = NPOSE):
    """Seeded q, u [npose x nu] (rotations within +-0.8 rad of the range, speeds +-2 rad/s),
    activations in [0, 1] and excitations in [0, 1] [npose x nmus]."""
    rng = np.random.default_rng(zlib.crc32(seed_text.encode()))
    rot = np.asarray(model.coordinate_is_rotational, dtype=bool)
    limit = np.where(rot, 0.8, 0.3)
    lo = np.maximum(np.asarray(model.range_min), -limit)
    hi = np.minimum(np.asarray(model.range_max), limit)
    d = np.asarray(model.default_q)
    bad = lo > hi
    lo, hi = np.where(bad, d, lo), np.where(bad, d, hi)
    q = lo + (hi - lo) * rng.random((npose, model.nq))
    u = rng.uniform(-2.0, 2.0, (npose, model.nu))
    a = rng.uniform(0.0, 1.0, (npose, nmus))
    e = rng.uniform(0.0, 1.0, (npose, nmus))
    return q, u, a, e


class Case:
    def __init__(self, label: str, path: Path, wraps: bool, millard_velocity: bool = False):
        self.label = label
        self.model = nm.load_model(path)
        self.muscles = _core.MuscleSet(self.model)
        names = list(self.muscles.names)
        self.q, self.u, self.a, self.e = _sample(self.model, len(names), label)
        self.oracle = run_muscle_oracle(
            {
                "model": str(path.resolve()),
                "coordinates": list(self.model.coordinate_names),
                "q": self.q.tolist(),
                "u": self.u.tolist(),
                "muscles": names,
                "activation": self.a.tolist(),
                "excitation": self.e.tolist(),
                "millard_solve_for_velocity": millard_velocity,
            }
        )
        if wraps:
            self.lengths, self.speeds = self.oracle["length"], self.oracle["speed"]
        else:
            paths = _core.PathSet(self.model)
            idx = [list(paths.names).index(n) for n in names]
            self.lengths = np.array([paths.lengths(self.model, q)[idx] for q in self.q])
            self.speeds = np.array(
                [paths.speeds(self.model, q, u)[idx] for q, u in zip(self.q, self.u)]
            )
        self.ours = self.muscles.equilibrium(self.lengths, self.speeds, self.a)
        self.adot = self.muscles.activation_derivative(self.e, self.a)
        self.fmax = np.array(
            [self.muscles.parameters(i)["max_isometric_force"] for i in range(len(names))]
        )
        self.lopt = np.array(
            [self.muscles.parameters(i)["optimal_fiber_length"] for i in range(len(names))]
        )
        self.vmax = np.array(
            [self.muscles.parameters(i)["max_contraction_velocity"] for i in range(len(names))]
        )

    def record(self, quantity: str, err: float) -> float:
        ERRORS[(self.label, quantity)] = max(err, ERRORS.get((self.label, quantity), 0.0))
        return err


@pytest.fixture(scope="module", autouse=True)
def _opensim_installed() -> None:
    if importlib.util.find_spec("opensim") is None:
        msg = "the PyPI opensim package is not installed in this environment"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)


@pytest.fixture(scope="module", autouse=True)
def _error_table():
    yield
    path = os.environ.get("NEUROMECH_MUSCLE_ERROR_TABLE")
    if not path or not ERRORS:
        return
    labels = list(dict.fromkeys(m for m, _ in ERRORS))
    quantities = list(dict.fromkeys(q for _, q in ERRORS))
    lines = ["| model | " + " | ".join(quantities) + " |", "|---" * (len(quantities) + 1) + "|"]
    for m in labels:
        cells = [f"{ERRORS[(m, q)]:.1e}" if (m, q) in ERRORS else "-" for q in quantities]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    Path(path).write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def case(
    request: pytest.FixtureRequest, opensim_data: Path, tmp_path_factory: pytest.TempPathFactory
) -> Case:
    rel, edit, wraps, millard_velocity = CASES[request.param]
    src = opensim_data / rel
    if not src.is_file():
        pytest.skip(f"missing reference model {src}")
    path = (
        src if edit is None else _variant(src, tmp_path_factory.mktemp("variant") / src.name, edit)
    )
    return Case(request.param, path, wraps, millard_velocity)


def _both_ok(c: Case) -> np.ndarray:
    return (c.oracle["ok"] > 0.5) & (c.ours["status"] != 3)


def test_opensim_stays_out_of_this_process(case: Case) -> None:
    assert "opensim" not in sys.modules


def test_muscle_counts_and_types(case: Case) -> None:
    expected = {
        "gait2392": (92, "Thelen2003Muscle"),
        "arm26": (6, "Thelen2003Muscle"),
        "gait10dof": (18, "Millard2012EquilibriumMuscle"),
        "2D_gait": (18, "DeGrooteFregly2016Muscle"),
    }
    n, t = next(v for k, v in expected.items() if case.label.startswith(k))
    assert len(case.muscles) == n
    assert set(case.muscles.types) == {t}


def test_path_lengths_match_opensim(case: Case) -> None:
    ok = np.isfinite(case.oracle["length"])
    assert ok.all()
    dl = case.record("path_length", float(np.abs(case.lengths - case.oracle["length"]).max()))
    dv = case.record("path_speed", float(np.abs(case.speeds - case.oracle["speed"]).max()))
    assert dl < PATH_TOL and dv < PATH_TOL


def test_equilibrium_succeeds_where_opensim_does(case: Case) -> None:
    theirs = case.oracle["ok"] > 0.5
    ours = case.ours["status"] != 3
    assert theirs.mean() > 0.9, f"OpenSim failed too often: {case.oracle['messages'][:5]}"
    bad = np.argwhere(theirs != ours)
    assert bad.size == 0, (
        f"{len(bad)} (pose, muscle) pairs differ in success, e.g. "
        f"{[(int(k), case.muscles.names[i], bool(theirs[k, i])) for k, i in bad[:5]]}; "
        f"ours: {case.ours['failures'][:3]}, OpenSim: {case.oracle['messages'][:3]}"
    )


@pytest.mark.parametrize("key", ["tendon_force", "active_fiber_force", "passive_fiber_force"])
def test_forces_at_equilibrium(case: Case, key: str) -> None:
    ok = _both_ok(case)
    ref, got = case.oracle[key][ok], case.ours[key][ok]
    floor = np.broadcast_to(1e-6 * case.fmax, ok.shape)[ok]
    rel = np.abs(got - ref) / np.maximum(np.abs(ref), floor)
    err = case.record(key, float(rel.max()))
    worst = np.argmax(rel)
    assert err < FORCE_TOL, (
        f"{key}: relative error {err:.2e} (ours {got[worst]}, OpenSim {ref[worst]})"
    )


def test_fiber_length_and_pennation(case: Case) -> None:
    ok = _both_ok(case)
    lopt = np.broadcast_to(case.lopt, ok.shape)[ok]
    rl = np.abs(case.ours["fiber_length"][ok] - case.oracle["fiber_length"][ok]) / lopt
    rp = np.abs(case.ours["pennation_angle"][ok] - case.oracle["pennation_angle"][ok])
    assert case.record("fiber_length", float(rl.max())) < LENGTH_TOL
    assert case.record("pennation_angle", float(rp.max())) < LENGTH_TOL


def test_fiber_velocity(case: Case) -> None:
    ok = _both_ok(case)
    ref, got = case.oracle["fiber_velocity"][ok], case.ours["fiber_velocity"][ok]
    floor = np.broadcast_to(1e-4 * case.vmax * case.lopt, ok.shape)[ok]
    rel = np.abs(got - ref) / np.maximum(np.abs(ref), floor)
    assert case.record("fiber_velocity", float(rel.max())) < VELOCITY_TOL


def test_activation_derivative(case: Case) -> None:
    ok = np.isfinite(case.oracle["adot"])
    if not ok.any():
        pytest.skip("no muscle has activation dynamics")
    ref, got = case.oracle["adot"][ok], case.adot[ok]
    rel = np.abs(got - ref) / np.maximum(np.abs(ref), 1.0)
    assert case.record("activation_derivative", float(rel.max())) < ADOT_TOL


def test_activation_as_used(case: Case) -> None:
    ok = _both_ok(case)
    assert (
        case.record(
            "activation",
            float(np.abs(case.ours["activation"][ok] - case.oracle["activation"][ok]).max()),
        )
        < 1e-15
    )


# ---------------------------------------------------------------------------------------------
# Errors and the Python API (no OpenSim needed, but the reference files are).


def _one_muscle_broken(
    opensim_data: Path, tmp_path: Path, rel: str, tag: str, value: str, muscle: str
) -> Path:
    text = (opensim_data / rel).read_text()
    start = text.index(f'name="{muscle}"')
    i = text.index(f"<{tag}>", start)
    j = text.index(f"</{tag}>", i)
    path = tmp_path / Path(rel).name
    path.write_text(text[: i + len(tag) + 2] + value + text[j:])
    return path


@pytest.mark.parametrize(
    "rel, tag, value, muscle, words",
    [
        (
            "gait2392/gait2392_thelen2003muscle.osim",
            "optimal_fiber_length",
            "-0.1",
            "glut_med1_r",
            ["glut_med1_r", "optimal_fiber_length", "> 0", "-0.1"],
        ),
        (
            "gait2392/gait2392_thelen2003muscle.osim",
            "Flen",
            "0.9",
            "soleus_l",
            ["soleus_l", "Flen", "> 1"],
        ),
        (
            "gait10dof18musc/subject01.osim",
            "max_eccentric_velocity_force_multiplier",
            "0.8",
            "glut_max_r",
            ["glut_max_r", "ForceVelocityCurve", "max_eccentric_velocity_force_multiplier"],
        ),
        (
            "gait10dof18musc/subject01.osim",
            "tendon_slack_length",
            "0",
            "vasti_r",
            ["vasti_r", "tendon_slack_length"],
        ),
        (
            "gait2d/2D_gait.osim",
            "active_force_width_scale",
            "0.5",
            "soleus_r",
            ["soleus_r", "active_force_width_scale", ">= 1"],
        ),
        (
            "gait2d/2D_gait.osim",
            "max_isometric_force",
            "-5",
            "hamstrings_l",
            ["hamstrings_l", "max_isometric_force"],
        ),
    ],
)
def test_bad_parameters_raise_value_error_naming_the_muscle(
    opensim_data: Path, tmp_path: Path, rel, tag, value, muscle, words
) -> None:
    path = _one_muscle_broken(opensim_data, tmp_path, rel, tag, value, muscle)
    model = nm.load_model(path)
    with pytest.raises(ValueError) as info:
        _core.MuscleSet(model)
    msg = str(info.value)
    for w in [path.name, *words]:
        assert w in msg, f"{w!r} not in {msg!r}"
    assert re.search(rf"{re.escape(path.name)}:\d+:", msg), msg


def test_api_shapes_and_docs(opensim_data: Path) -> None:
    model = nm.load_model(opensim_data / "gait10dof18musc/subject01.osim")
    ms = _core.MuscleSet(model)
    assert "Raises ValueError" in _core.MuscleSet.__doc__
    for meth in ("equilibrium", "state", "activation_derivative", "parameters"):
        assert getattr(_core.MuscleSet, meth).__doc__
    n = len(ms)
    paths = _core.PathSet(model)
    idx = [list(paths.names).index(nm_) for nm_ in ms.names]
    q = np.asarray(model.default_q)
    lengths = paths.lengths(model, q)[idx]
    one = ms.equilibrium(lengths, np.zeros(n), np.full(n, 0.2))
    assert one["tendon_force"].shape == (n,) and one["status"].dtype == np.int32
    two = ms.equilibrium(np.vstack([lengths, lengths]), np.zeros((2, n)), np.full((2, n), 0.2))
    assert two["tendon_force"].shape == (2, n)
    np.testing.assert_array_equal(two["tendon_force"][1], one["tendon_force"])
    # The state at the equilibrium fiber length reproduces the equilibrium.
    st = ms.state(lengths, np.zeros(n), np.full(n, 0.2), one["fiber_state"])
    np.testing.assert_allclose(st["tendon_force"], one["tendon_force"], rtol=1e-14)
    assert ms.activation_derivative(np.full(n, 0.5), np.full(n, 0.2)).shape == (n,)
    p = ms.parameters("soleus_r")
    assert p["type"] == "Millard2012EquilibriumMuscle" and p["fiber_damping"] == 0.1
    assert p["TendonForceLengthCurve"]["stiffness_at_one_norm_force"] == pytest.approx(
        1.375 / 0.049
    )
    with pytest.raises(ValueError, match="lengths"):
        ms.equilibrium(lengths[:-1], np.zeros(n), np.full(n, 0.2))
    with pytest.raises(IndexError):
        ms.parameters("no_such_muscle")
