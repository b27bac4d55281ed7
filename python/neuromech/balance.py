"""Task-level single-leg balance (Mansouri et al. 2017, IEEE TNSRE 25(10)).

The platform of the paper: the gait2392-family default model with 19 DoF (hip rotation and mtp
locked) scaled to a subject, five Hunt-Crossley spheres per foot on a translating platform,
standing on the right foot with the left foot lifted, controlled by
:class:`neuromech._core.BalanceController` (C++): surrogate references for the swing foot and the
torso over the CoM ground projection, one PID gain set for the CoM / swing-foot / torso tasks,
a 60 ms delay on the task accelerations, prioritized support-consistent operational-space
torques (CoM > swing foot > torso by default).

Example::

    import neuromech as nm
    from neuromech import balance
    setup = balance.single_leg_setup(balance.SUBJECT_1, translation=0.06, onset=0.3)
    ctrl = balance.make_controller(setup, balance.BalanceConfig())
    r = balance.run(setup, ctrl, duration=1.5)
    print(r.status, balance.com_excursion(r, setup))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from . import contact as _contact
from ._core import (
    BalanceController,
    BalanceControllerSettings,
    ContactSet,
    Model,
    MuscleSet,
    PathSet,
    PidGains,
    StaticOptimizationAllocation,
    SupportSurface,
    TrapezoidalTranslation,
)
from .default_model.strength import HANDSFIELD_SPECIFIC_TENSION
from .simulate import SimulationResult, simulate
from .surrogate import Surrogate

__all__ = [
    "INTEGRATION",
    "MUSCLE_DRIVEN_INTEGRATION",
    "closed_loop_integration",
    "REFERENCE_INTEGRATION",
    "STANDING_GAINS",
    "SUBJECT_1",
    "SUBJECT_2",
    "TASKS",
    "TOE_MARGIN_SCHEDULE",
    "BalanceConfig",
    "BalanceSetup",
    "Subject",
    "angular_momentum",
    "ankle_strategy_margin",
    "centre_of_pressure",
    "com_excursion",
    "controller_view",
    "double_stance_pose",
    "ideal_ankle_margin",
    "make_controller",
    "muscle_allocation",
    "posthoc_activations",
    "run",
    "scheduled_toe_margin",
    "single_leg_pose",
    "single_leg_setup",
    "standing_pd",
    "subject_model",
    "support_exit_note",
    "support_margin",
    "surrogate_matrix",
    "tracking_surrogate",
]

#: How :func:`run` integrates the closed loop unless told otherwise: ROS2, linearly implicit in
#: the foot contacts (their Jacobian and the mass matrix; Verwer et al. 1999), at 1e-3 relative
#: and absolute tolerance. Explicit Dormand-Prince is stability-limited by the stance foot's stick
#: friction (mu N / v_t ~ 7e4 N s/m) to ~29 steps per ms whatever its tolerance; ROS2 takes ~2.8.
#: Measured (subject 1, 6 cm, onset 0.3 s, 3 s, muscle-driven, SO every tick) against
#: Dormand-Prince at 1e-6: CoM within 24 um (anterior) and 29 um (posterior), wall time 1.0 s
#: instead of 23.8 s and 0.9 s instead of 33.2 s. Pass :data:`REFERENCE_INTEGRATION` for the
#: explicit reference. Compliant tendons
#: (``rigid_tendon=False``) need a tighter tolerance: on a 0.5 s muscle-driven collapse ROS2 at
#: 1e-3 drifted 12 mm from Dormand-Prince, at 1e-5 0.51 mm (bench/bench_muscle_standing.py).
INTEGRATION = {"integrator": "rosenbrock2", "accuracy": 1e-3, "absolute_tolerance": 1e-3}

#: How the experiment and the robustness sweep integrate muscle-driven closed loops: ROS2 as
#: :data:`INTEGRATION` at 1e-4. With static optimization of the forward muscles' own forces
#: (``muscle_allocation(passive=True)``, its ``forward_forces``) the muscles' intrinsic
#: force-velocity damping acts only within a control tick, and at 1e-3 the lightly controlled
#: swing ankle drifted from Dormand-Prince at 1e-6: measured (6 cm anterior, onset 0.3 s, 0.6 s)
#: max |dq| 1.1e-2 rad (ankle_angle_l) at 1e-3 with 2470 evaluations, 5.5e-4 rad at 1e-4 with
#: 4348, 1.8e-4 at 5e-5 with 5788; CoM within 13.8, 2.8 and 1.5 um; wall time 0.16, 0.19, 0.26 s.
MUSCLE_DRIVEN_INTEGRATION = {**INTEGRATION, "accuracy": 1e-4, "absolute_tolerance": 1e-4}


def closed_loop_integration(muscle_driven: bool, integration: dict | None = None) -> dict:
    """The :func:`neuromech.simulate` integration keywords of a closed loop: a copy of
    ``integration`` if given, else :data:`MUSCLE_DRIVEN_INTEGRATION` for a muscle-driven loop
    and :data:`INTEGRATION` otherwise."""
    if integration is not None:
        return dict(integration)
    return dict(MUSCLE_DRIVEN_INTEGRATION if muscle_driven else INTEGRATION)


#: The explicit reference the ROS2 figures above are measured against: Dormand-Prince 5(4) at
#: 1e-6 relative and 1e-8 absolute tolerance (``balance.run(..., **REFERENCE_INTEGRATION)``).
REFERENCE_INTEGRATION = {
    "integrator": "dormand_prince45",
    "accuracy": 1e-6,
    "absolute_tolerance": 1e-8,
}

#: Task names in BalanceController index order (priority lists use these or the indices).
TASKS = ("com", "swing_foot", "torso")


@dataclass(frozen=True)
class Subject:
    """Anthropometry of a subject of the paper: height [m], mass [kg], foot length [m]; the
    default model's ``strength`` model (``"delp1990"`` or ``"handsfield2014"``, see
    :func:`neuromech.default_model.make_parameters`) and its ``specific_tension`` [Pa]."""

    height: float
    mass: float
    foot_length: float
    strength: str = "delp1990"
    specific_tension: float = HANDSFIELD_SPECIFIC_TENSION


SUBJECT_1 = Subject(1.72, 68.0, 0.26)
SUBJECT_2 = Subject(1.79, 84.5, 0.255)


@dataclass
class BalanceConfig:
    """Configuration of the balance controller (SI units).

    The one PID gain set shared by the three tasks (kp [1/s^2], ki [1/s^3], kd [1/s]) was tuned
    once on subject 1's single-leg stance with the 60 ms delay and the 6 cm / 40 cm/s anterior
    and posterior translations: kp = 10, kd = 4 (closed-loop poles of s^2 + kd s + kp at
    -2 +- 2.45i, natural frequency 3.2 rad/s, damping 0.63; the 60 ms delay costs ~ 15 degrees
    of phase at crossover), ki = 1 with |integral| <= 0.05 m s. Stiffer sets (kp = 30, kd = 10;
    kp = 60, kd = 12) tipped the foot (the CoP reached the heel edge) or lost the foot's lateral
    balance within 1.3 s in that test. A joint posture PD below the three tasks (``posture_kp``,
    ``posture_kd`` [1/s^2, 1/s] in joint acceleration per rad) takes the 13 - 9 = 4 remaining
    actuated DoF. ``com_follows_support``: False holds the CoM at its start in ground (the
    platform carries the foot under it); True moves the target with the foot (this tipped the
    foot at every gain set tried: it asks for the platform's 0.4 m/s at once). ``com_follow_time``
    [s] > 0 with ``com_follows_support``: the target follows the support through a critically
    damped second-order filter of that time constant instead (the experiment uses 1 s, see
    :data:`neuromech.experiment.EXPERIMENT_CONFIG`). ``capture_point_gain`` > 0: the horizontal
    CoM acceleration comes from the capture-point law instead of the PID (CoP p = xi - (r' + k (r
    - xi)) / w, clamped to the support spheres' box shrunk by ``capture_point_cop_margin`` [m] at
    the heel, ``capture_point_toe_margin`` at the toes and ``capture_point_lateral_margin`` on both
    sides, predicted over the delay; ``capture_point_lateral``: also across the foot;
    ``capture_point_toe_margin_auto``: the toe margin from :func:`scheduled_toe_margin` of the
    setup's :func:`ideal_ankle_margin` instead of ``capture_point_toe_margin``).
    ``support_limits``: when the welded-foot solution asks a support sphere to pull or to slide
    (beyond the pyramid of coefficient ``support_friction``, or below ``support_min_load`` [N]),
    the smallest change of the task accelerations, weighted by ``support_limit_weights`` (the
    priority ranks highest first, then the posture task), that the spheres can carry replaces it
    (C++ ``SupportWrenchLimits``; recorded as the signal ``support_limited``).
    The 12 cm translations use both (:data:`neuromech.experiment.LARGE_TRANSLATION_CONFIG`).
    ``support_damping`` [1/s] >= 0 about ground x, y, z: the support-consistent constraint brakes
    the support foot's rotation (its spheres' angular velocity w, alpha = -D .* w; Baumgarte
    1972) instead of holding the spheres at their velocity, so the controller damps a foot that
    rocks on its compliant contacts (about x, its long axis); a translating platform is not
    resisted (off by default: see the README's robustness section).
    """

    kp: float = 10.0
    ki: float = 1.0
    kd: float = 4.0
    integral_limit: float = 0.05
    delay: float = 0.060
    control_rate: float = 1000.0
    priority: tuple[str, ...] = ("com", "swing_foot", "torso")
    swing_body: str = "calcn_l"
    swing_station: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torso_body: str = "torso"
    torso_station: tuple[float, float, float] = (0.0, 0.3, 0.0)
    posture_kp: float = 100.0
    posture_kd: float = 20.0
    torque_limit: float = 300.0
    com_follows_support: bool = False
    com_follow_time: float = 0.0
    capture_point_gain: float = 0.0
    capture_point_cop_margin: float = 0.02
    capture_point_toe_margin: float = 0.02
    capture_point_toe_margin_auto: bool = False
    capture_point_lateral_margin: float = 0.02
    capture_point_lateral: bool = True
    support_limits: bool = False
    support_friction: float = 0.6
    support_min_load: float = 0.0
    support_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    support_limit_weights: tuple[float, float, float, float] = (1e4, 1e2, 1.0, 1e-2)

    def priority_indices(self) -> list[int]:
        """The priority order as BalanceController task indices."""
        try:
            return [TASKS.index(t) if isinstance(t, str) else int(t) for t in self.priority]
        except ValueError as e:
            raise ValueError(f"priority {self.priority!r}: tasks are {TASKS}") from e


@dataclass
class BalanceSetup:
    """A model standing on one foot on a platform: everything a run needs."""

    model: Model
    contact: ContactSet
    q0: np.ndarray
    support_points: list[tuple[int, np.ndarray]]
    subject: Subject
    translation: float = 0.0
    onset: float = 0.0
    extra: dict = field(default_factory=dict)


def surrogate_matrix(surrogate) -> np.ndarray:
    """The (6, 6) coefficient matrix of BalanceController from a fitted
    :class:`neuromech.surrogate.Surrogate` with outputs ``swing_foot_x..z``, ``torso_x..z`` and
    inputs (com_x, com_z)."""
    names = [f"{t}_{a}" for t in ("swing_foot", "torso") for a in "xyz"]
    out = list(surrogate.outputs)
    missing = [n for n in names if n not in out]
    if missing:
        raise ValueError(f"surrogate lacks outputs {missing}; has {out}")
    if tuple(surrogate.inputs) != ("com_x", "com_z"):
        raise ValueError(f"surrogate inputs must be ('com_x', 'com_z'); got {surrogate.inputs}")
    return np.array([surrogate.coefficients[out.index(n)] for n in names], dtype=float)


def tracking_surrogate(com: np.ndarray, swing: np.ndarray, torso: np.ndarray) -> np.ndarray:
    """A synthetic eq. 1 surface (until a reference trial is fitted): swing foot and torso keep
    their height and follow the CoM ground projection one to one, from their positions
    ``swing`` and ``torso`` [m] at the CoM ``com`` [m] (ground; x anterior, y up, z right)."""
    b = np.zeros((6, 6))
    for r, p in enumerate((swing, torso)):
        b[3 * r + 0, 0], b[3 * r + 0, 1] = p[0] - com[0], 1.0  # x = x0 + (X - X0)
        b[3 * r + 1, 0] = p[1]  # y = y0
        b[3 * r + 2, 0], b[3 * r + 2, 2] = p[2] - com[2], 1.0  # z = z0 + (Y - Y0)
    return b


def _support_points(model: Model, spec, side: str = "r") -> list[tuple[int, np.ndarray]]:
    bodies = {f"calcn_{side}", f"toes_{side}"}
    return [
        (model.body_index(s.body), np.asarray(s.location, dtype=float))
        for s in spec.spheres
        if s.body in bodies
    ]


def single_leg_pose(
    model: Model,
    contact: ContactSet,
    support_points: list[tuple[int, np.ndarray]],
    *,
    depth: float | None = None,
    lift: float = 0.10,
    hip_flexion_l: float = 0.7,
    knee_angle_l: float = -1.5,
    ankle_angle_l: float = 0.0,
    com_offset: float = 0.0,
) -> np.ndarray:
    """A statically consistent single-leg pose: the left leg flexed (hip ``hip_flexion_l``,
    knee ``knee_angle_l``, ankle ``ankle_angle_l`` [rad]; default 40 deg hip and 86 deg knee
    flexion, ankle neutral: the lowest sphere 11 cm up; the earlier 23 deg of swing-ankle
    dorsiflexion stretched the soleus, whose rigid-tendon passive force made 344 N m of
    plantarflexion moment there) so that its lowest sphere is at least ``lift`` above the
    platform, the right foot flat with its spheres ``depth`` [m] into it (``None``: the equal depth
    at which they carry the body weight at rest, as :func:`double_stance_pose`), the CoM ground
    projection over the right foot's spheres (``com_offset`` [m] anterior of their centroid,
    near the forefoot-heel balance point), the torso upright. Solved by least squares over the
    pelvis, right leg and lumbar coordinates with a small pull toward the default pose.
    """
    from scipy.optimize import least_squares

    names = list(model.coordinate_names)
    ix = {n: i for i, n in enumerate(names)}
    q = np.array(model.default_q, dtype=float)
    left = (
        ("hip_flexion_l", hip_flexion_l),
        ("knee_angle_l", knee_angle_l),
        ("ankle_angle_l", ankle_angle_l),
    )
    for n, v in left:
        q[ix[n]] = v
    free = [
        i
        for i, n in enumerate(names)
        if n.startswith("pelvis") or n.endswith("_r") or n.startswith("lumbar")
    ]
    nr = len(support_points)  # the right foot's spheres come first in the contact set
    zero_u = np.zeros(model.nu)
    q_nominal = q.copy()

    weight = model.total_mass * float(np.linalg.norm(model.gravity))

    fixed_depth: list[float | None] = [None]

    def residual(x: np.ndarray) -> np.ndarray:
        qq = q.copy()
        qq[free] = x
        c = contact.compute(model, qq, zero_u)
        d = np.asarray(c["depth"])
        if fixed_depth[0] is not None:  # the second start's first stage
            contact_terms = 10.0 * (d[:nr] - fixed_depth[0])
        elif depth is None:  # equal depths, vertical force = weight (y is up)
            fy = float(np.asarray(c["group_force"])[:, 1].sum())
            contact_terms = np.concatenate(
                [10.0 * (d[:nr] - d[:nr].mean()), [(fy - weight) / weight]]
            )
        else:
            contact_terms = 10.0 * (d[:nr] - depth)
        com = np.asarray(model.center_of_mass(qq))
        pts = np.array([model.station_position(qq, b, s) for b, s in support_points])
        centroid = pts.mean(axis=0)
        torso = np.asarray(model.body_transform(qq, "torso"))[:3, :3]
        pelvis = np.asarray(model.body_transform(qq, "pelvis"))[:3, :3]
        return np.concatenate(
            [
                contact_terms,
                10.0 * (com[[0, 2]] - centroid[[0, 2]] - [com_offset, 0.0]),
                [torso[0, 1], torso[2, 1], 0.3 * pelvis[2, 1]],  # torso upright, pelvis level
                0.03 * (x - q_nominal[free]),
            ]
        )

    def solve(start: np.ndarray) -> tuple[np.ndarray, str]:
        """The pose from ``start`` and "" if it meets its conditions (the pull toward the
        default pose aside), else why not."""
        qq = start.copy()
        qq[free] = least_squares(residual, qq[free], xtol=1e-12, ftol=1e-12, gtol=1e-12).x
        c = contact.compute(model, qq, zero_u)
        d = np.asarray(c["depth"])
        pts = np.array([model.station_position(qq, b, s) for b, s in support_points])
        off = np.asarray(model.center_of_mass(qq))[[0, 2]] - pts.mean(axis=0)[[0, 2]]
        off -= [com_offset, 0.0]
        fy = float(np.asarray(c["group_force"])[:, 1].sum())  # per contact group (foot)
        # Tolerances well above what the pull toward the default pose leaves (0.1 mm, 0.1 N).
        if depth is None:
            bad = abs(fy - weight) > 0.01 * weight or np.ptp(d[:nr]) > 5e-4
        else:
            bad = np.abs(d[:nr] - depth).max() > 5e-4
        if not bad and np.abs(off).max() <= 2e-3:
            return qq, ""
        return qq, (
            f"the right foot's spheres at depths {np.array2string(d[:nr] * 1e3, precision=2)} mm "
            f"carry {fy:.1f} N of the {weight:.1f} N weight, the CoM "
            f"{np.abs(off).max() * 1e3:.1f} mm off its place over the foot"
        )

    q, why = solve(q)
    if why and depth is None:
        # The solver can leave the foot in the air, where the weight term has no gradient (seen:
        # a pelvis 20% wider than the subject's). Second start: first the pose with the spheres
        # at the depth that carries the weight with the foot flat (found by lowering the
        # default pose), which has a gradient everywhere, then the full problem from there.
        start = q_nominal.copy()

        def excess(dy: float) -> float:
            qq = start.copy()
            qq[ix["pelvis_ty"]] += dy
            c = contact.compute(model, qq, zero_u)
            return float(np.asarray(c["group_force"])[:, 1].sum()) - weight

        d0 = np.asarray(contact.compute(model, start, zero_u)["depth"])[:nr].mean()
        lo, hi = -d0 - 0.05, -d0  # pelvis offsets [m]: the foot 5 cm deep, just touching
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if excess(mid) < 0 else (mid, hi)
        fixed_depth[0] = d0 - 0.5 * (lo + hi)
        q, _ = solve(start)
        fixed_depth[0] = None
        q, why2 = solve(q)
        if why2:
            raise ValueError(f"single_leg_pose did not converge: {why}; from a second start {why2}")
    elif why:
        raise ValueError(f"single_leg_pose did not converge: {why}")
    d = np.asarray(contact.compute(model, q, zero_u)["depth"])
    if d[nr:].max() > -lift:
        raise ValueError(
            f"left foot only {-d[nr:].max():.4f} m above the platform (< {lift} m): flex it more"
        )
    return q


def double_stance_pose(
    model: Model,
    contact: ContactSet,
    spec,
    *,
    depth: float | None = 0.002,
    com_offset: float = 0.0,
    stance_width: float | None = None,
) -> np.ndarray:
    """A quiet-standing pose on both feet: every contact sphere of both feet ``depth`` [m] into
    the platform (feet flat; ``None``: the equal depth at which the spheres' vertical force at rest
    equals the body weight, so that with com_offset = 0 the pose is in static equilibrium), the
    CoM ground projection over the
    midpoint of the two feet's sphere centroids (``com_offset`` [m] anterior of it), torso
    upright, pelvis level and not rotated, both legs with the same joint angles (``*_r`` =
    ``*_l``), the calcaneus origins ``stance_width`` [m] apart along ground z (None: as in the
    default pose). ``spec``: the :class:`ContactSpec` of ``contact``
    (:func:`neuromech.contact.foot_contact_spec`). Solved by least squares over all
    coordinates with a small pull toward the default pose (as :func:`single_leg_pose`).
    """
    from scipy.optimize import least_squares

    names = list(model.coordinate_names)
    zero_u = np.zeros(model.nu)
    q_nominal = np.array(model.default_q, dtype=float)

    def heel_z(q: np.ndarray, side: str) -> float:
        return float(np.asarray(model.body_transform(q, f"calcn_{side}"))[2, 3])

    if stance_width is None:
        stance_width = heel_z(q_nominal, "r") - heel_z(q_nominal, "l")
    feet = [_support_points(model, spec, side) for side in "rl"]
    pairs = [
        (i, names.index(n[:-2] + "_l"))
        for i, n in enumerate(names)
        if n.endswith("_r") and n[:-2] + "_l" in names
    ]
    level = [names.index(n) for n in ("pelvis_list", "pelvis_rotation") if n in names]

    weight = model.total_mass * float(np.linalg.norm(model.gravity))

    def residual(x: np.ndarray) -> np.ndarray:
        c = contact.compute(model, x, zero_u)
        d = np.asarray(c["depth"])
        if depth is None:  # equal depths, vertical force = weight (y is up)
            fy = float(np.asarray(c["group_force"])[:, 1].sum())
            contact_terms = np.concatenate([10.0 * (d - d.mean()), [(fy - weight) / weight]])
        else:
            contact_terms = 10.0 * (d - depth)
        com = np.asarray(model.center_of_mass(x))
        mid = np.mean(
            [np.mean([model.station_position(x, b, s) for b, s in f], axis=0) for f in feet],
            axis=0,
        )
        torso = np.asarray(model.body_transform(x, "torso"))[:3, :3]
        return np.concatenate(
            [
                contact_terms,
                10.0 * (com[[0, 2]] - mid[[0, 2]] - [com_offset, 0.0]),
                [10.0 * (heel_z(x, "r") - heel_z(x, "l") - stance_width)],
                [torso[0, 1], torso[2, 1]],  # torso upright
                x[level],  # pelvis level, facing +x
                [x[i] - x[j] for i, j in pairs],
                0.03 * (x - q_nominal),
            ]
        )

    sol = least_squares(residual, q_nominal, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return np.asarray(sol.x)


def subject_model(
    subject: Subject = SUBJECT_1,
    *,
    overrides: Mapping[str, Any] | None = None,
    tendon_slack: str = "mid_range",
) -> Model:
    """The paper's 19-DoF default model of ``subject`` (its height, mass, foot length and
    strength model), ``overrides`` and ``tendon_slack`` as :func:`single_leg_setup` says."""
    from . import default_model

    return default_model.build_model(
        subject.height,
        subject.mass,
        foot_length=subject.foot_length,
        overrides=overrides,
        tendon_slack=tendon_slack,
        strength=subject.strength,
        specific_tension=subject.specific_tension,
        lock=default_model.LOCK_19DOF,
    )


def controller_view(setup: BalanceSetup, model: Model) -> BalanceSetup:
    """``setup`` as a controller whose internal model is ``model`` sees it: the same pose
    ``setup.q0``, translation and onset, but ``model``'s bodies, and the support points of
    ``model``'s own foot spheres (for :func:`make_controller` and :func:`muscle_allocation` on a
    plant that is not their model, e.g. the nominal subject's controller on a varied body;
    ``setup.contact`` stays the plant's). ``model`` must have the plant's coordinates and
    muscles, in the same order (ValueError naming the first that differs)."""
    plant = setup.model
    for what, a, b in (
        ("coordinates", list(plant.coordinate_names), list(model.coordinate_names)),
        ("muscles", list(PathSet(plant).names), list(PathSet(model).names)),
    ):
        if a != b:
            i = next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
            raise ValueError(
                f"controller_view: the controller's model must have the plant's {what} in its "
                f"order; at {i} the plant has {a[i] if i < len(a) else '(none)'}, the model "
                f"{b[i] if i < len(b) else '(none)'} ({len(a)} against {len(b)})"
            )
    spec = _contact.foot_contact_spec(model, foot_length=setup.subject.foot_length)
    return BalanceSetup(
        model=model,
        contact=setup.contact,
        q0=setup.q0,
        support_points=_support_points(model, spec),
        subject=setup.subject,
        translation=setup.translation,
        onset=setup.onset,
    )


def single_leg_setup(
    subject: Subject = SUBJECT_1,
    *,
    translation: float = 0.0,
    peak_speed: float = 0.4,
    acceleration: float = 5.0,
    onset: float = 0.5,
    overrides: Mapping[str, Any] | None = None,
    tendon_slack: str = "mid_range",
    **pose_kwargs: float,
) -> BalanceSetup:
    """The paper's configuration for ``subject``: default model, 19 DoF, scaled; ten spheres on
    a platform translating ``translation`` [m] along ground x (> 0 anterior, < 0 posterior) with
    a trapezoidal speed profile (``peak_speed`` [m/s], ``acceleration`` [m/s^2]) from ``onset``
    [s]; the single-leg pose of :func:`single_leg_pose`. ``overrides``: the default model's
    (:func:`neuromech.default_model.make_parameters`), e.g. ``{"variations": {"masses": 0.1}}``
    for a body varied from the subject's, and ``tendon_slack`` its tendon slack rule
    (``"mid_range_varied"`` fits the tendons to the varied bones)."""
    model = subject_model(subject, overrides=overrides, tendon_slack=tendon_slack)
    if translation != 0.0:
        motion = TrapezoidalTranslation(
            abs(translation),
            peak_speed,
            acceleration,
            np.array([np.sign(translation), 0.0, 0.0]),
            onset,
        )
        surface = SupportSurface(motion)
    else:
        surface = SupportSurface()
    spec = _contact.foot_contact_spec(model, foot_length=subject.foot_length)
    contact = ContactSet(model, spec, surface)
    points = _support_points(model, spec)
    q0 = single_leg_pose(model, contact, points, **pose_kwargs)
    return BalanceSetup(
        model=model,
        contact=contact,
        q0=q0,
        support_points=points,
        subject=subject,
        translation=translation,
        onset=onset,
    )


#: PD posture gains through the muscles for quiet standing [N m/rad, N m s/rad] by coordinate-name
#: prefix: a fifth of the torque-driven standing test's kp (the 15-50 ms activation lag sits in the
#: loop), kd as there (tests/python/test_muscle_driven_closed_loop.py, bench_muscle_standing.py).
STANDING_GAINS: dict[str, tuple[float, float]] = {
    "hip": (300.0, 15.0),
    "knee": (300.0, 15.0),
    "ankle": (300.0, 2.0),
    "subtalar": (60.0, 1.0),
    "lumbar": (300.0, 20.0),
}


def standing_pd(
    model: Model,
    contact: ContactSet,
    q0: np.ndarray,
    gains: dict[str, tuple[float, float]] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A joint PD posture law toward ``q0`` with the static standing torques as feed-forward.

    ``gains``: (kp, kd) by coordinate-name prefix (default :data:`STANDING_GAINS`; coordinates
    that match none, e.g. the pelvis, get 0). The feed-forward tau_ff is the inverse dynamics at
    ``q0`` at rest with the contact forces there; it is folded into the reference, q_ref = q0 +
    tau_ff / kp on the actuated coordinates, so that ``JointPDController(q_ref, kp, kd)`` gives
    tau_ff + kp (q0 - q) - kd u. Returns (q_ref, kp, kd, tau_ff) [rad or m, N m/rad, N m s/rad,
    N m or N]."""
    gains = STANDING_GAINS if gains is None else gains
    q0 = np.asarray(q0, dtype=float)
    zero = np.zeros(model.nu)
    forces = contact.compute(model, q0, zero)["body_forces"]
    tau_ff = np.asarray(model.inverse_dynamics(q0, zero, zero, body_forces=forces))
    kp, kd = np.zeros(model.nu), np.zeros(model.nu)
    for j, name in enumerate(model.coordinate_names):
        for group, (p, d) in gains.items():
            if name.startswith(group):
                kp[j], kd[j] = p, d
    q_ref = q0.copy()
    act = kp > 0
    q_ref[act] += tau_ff[act] / kp[act]
    return q_ref, kp, kd, tau_ff


def muscle_allocation(
    model: Model,
    *,
    physiology: bool = True,
    reserve_optimal_force: float = 1.0,
    passive: bool = False,
    activation_lead: float = 0.0,
    forward_forces: bool | None = None,
) -> StaticOptimizationAllocation:
    """The muscle stage: static optimization of all the model's muscles (92 on the default
    model) at each control step, with rigid-tendon physiology (OpenSim's
    use_muscle_physiology) or the maximum isometric forces, and an unbounded reserve
    CoordinateActuator of ``reserve_optimal_force`` [N m] on every actuated coordinate (the
    pelvis gets none: its desired generalized force is zero and muscles make none there).

    ``passive``: the muscles' rigid-tendon passive fiber forces at the current state are
    subtracted from the desired torques first (with the minimum activation's force, the
    activations going on top of it: ``StaticOptimizationAllocation(..., passive=True)``), for a muscle-driven
    loop with rigid tendons (``run(..., muscles=True, rigid_tendon=True)``), whose muscles make
    those forces themselves. ``activation_lead`` [s] (> 0, with ``passive``; for a muscle-driven
    loop with activation dynamics): excitations by computed muscle control's law, e solving
    da/dt(e, a) = (a* - a) / lead with a the allocation's own activation estimate
    (``set_activation_lead``). ``forward_forces`` (with ``passive``; None: ``passive``): each
    step's muscle forces are the rigid-tendon muscles' own, linearized at the last step's
    activations (their tangent; ``StaticOptimizationAllocation.forward_forces``),
    so that the muscle-driven plant makes the torque the optimization asked for, which OpenSim's
    force at full activation misses where Thelen 2003's activation-dependent force-velocity
    relation acts (measured on gait2392 at speeds up to 1.5 rad/s: 8 N m vs 2e-9 N m; without
    it the 12 cm posterior muscle-driven loop ended 25 mm from the trial mean where the
    torque-driven one with the same references ended 0.1 mm from it). It also cancels at every
    tick the force-velocity damping the plant's muscles otherwise add unasked: in the robustness
    sweep (6 cm anterior) 26 of 29 varied bodies held with it, 29 without (a controller on the
    nominal model: 9 and 17 of 29)."""
    from .control import floating_base_dofs
    from .tools.static_optimization import max_isometric_forces

    paths = PathSet(model)
    fmax = max_isometric_forces(model)
    names = [n for n in paths.names if n in fmax]
    rows = [paths.names.index(n) for n in names]
    muscles = MuscleSet(model) if physiology else None
    index = [muscles.index(n) for n in names] if muscles is not None else []
    base = set(floating_base_dofs(model))
    reserves = [i for i in range(model.nu) if i not in base]
    allocation = StaticOptimizationAllocation(
        model,
        paths,
        rows,
        np.array([fmax[n] for n in names]),
        muscles,
        index,
        reserves,
        reserve_optimal_force,
        passive,
    )
    if activation_lead:
        allocation.set_activation_lead(activation_lead)
    if passive if forward_forces is None else forward_forces:
        allocation.forward_forces = True
    return allocation


def starting_activations(
    setup: BalanceSetup,
    config: BalanceConfig,
    surrogate: Surrogate | np.ndarray | None = None,
) -> np.ndarray:
    """The muscles' activations that make the controller's first torque at ``setup.q0`` at rest
    (its static optimization with the passive forces, :func:`muscle_allocation` ``passive=True``),
    in allocation (path) order, for a muscle-driven run with activation dynamics to start from
    (``run(..., activations0=)`` and the allocation's ``set_initial_activations``) instead of
    the default activation, whose start-up transient otherwise overlaps an early perturbation."""
    allocation = muscle_allocation(setup.model, passive=True)
    controller = make_controller(setup, config, surrogate, allocation)
    # The first tick's excitations of the activation = excitation loop (its first record).
    r = simulate(
        setup.model,
        controller,
        duration=1.0 / config.control_rate,
        q0=setup.q0,
        contact=setup.contact,
        control_rate=controller_rate(controller),
        muscles=True,
        rigid_tendon=True,
        activation_dynamics=False,
    )
    names = list(PathSet(setup.model).names)
    return r.data[[f"{n}.excitation" for n in names]].iloc[0].to_numpy(dtype=float)


def make_controller(
    setup: BalanceSetup,
    config: BalanceConfig,
    surrogate: Surrogate | np.ndarray | None = None,
    allocation: StaticOptimizationAllocation | None = None,
) -> BalanceController:
    """A BalanceController for ``setup``: CoM reference = the CoM at ``setup.q0``; ``surrogate``
    a fitted :class:`neuromech.surrogate.Surrogate` or its (6, 6) coefficients
    (:func:`surrogate_matrix`), default :func:`tracking_surrogate` at the initial pose; the
    posture task pulls toward ``setup.q0``; ``allocation``: the muscle stage
    (:func:`muscle_allocation`), None: torque-driven. The controller (and its allocation)
    computes with ``setup.model`` whatever model the simulation runs: on another plant, its own
    kinematics at the plant's state (:func:`controller_view`)."""
    model, q0 = setup.model, setup.q0
    s = BalanceControllerSettings()
    s.control_rate = config.control_rate
    s.delay = config.delay
    s.gains = PidGains(config.kp, config.ki, config.kd, config.integral_limit)
    s.swing_body = model.body_index(config.swing_body)
    s.swing_station = np.asarray(config.swing_station, dtype=float)
    s.torso_body = model.body_index(config.torso_body)
    s.torso_station = np.asarray(config.torso_station, dtype=float)
    com = np.asarray(model.center_of_mass(q0))
    if surrogate is None:
        swing = np.asarray(model.station_position(q0, config.swing_body, s.swing_station))
        torso = np.asarray(model.station_position(q0, config.torso_body, s.torso_station))
        surrogate = tracking_surrogate(com, swing, torso)
    elif isinstance(surrogate, Surrogate):
        surrogate = surrogate_matrix(surrogate)
    s.surrogate = np.asarray(surrogate, dtype=float)
    s.com_reference = com
    s.com_follows_support = config.com_follows_support
    s.com_follow_time = config.com_follow_time
    s.support_points = setup.support_points
    s.priority = config.priority_indices()
    if config.posture_kp > 0 or config.posture_kd > 0:
        s.posture_reference = np.asarray(q0, dtype=float)
        s.posture_kp = config.posture_kp
        s.posture_kd = config.posture_kd
    s.torque_limit = config.torque_limit
    s.capture_point_gain = config.capture_point_gain
    s.capture_point_cop_margin = config.capture_point_cop_margin
    s.capture_point_toe_margin = (
        scheduled_toe_margin(ideal_ankle_margin(setup, config.delay))
        if config.capture_point_toe_margin_auto
        else config.capture_point_toe_margin
    )
    s.capture_point_lateral_margin = config.capture_point_lateral_margin
    s.capture_point_lateral = config.capture_point_lateral
    s.support_limits = config.support_limits
    s.support_friction = config.support_friction
    s.support_min_load = config.support_min_load
    s.support_damping = np.asarray(config.support_damping, dtype=float)
    s.support_limit_weights = [float(w) for w in config.support_limit_weights]
    return BalanceController(model, s, allocation)


def run(
    setup: BalanceSetup,
    controller: BalanceController,
    *,
    duration: float,
    record_every: int = 5,
    fall_height: float = 0.6,
    fall_contact_group: str = "foot_r",
    **kwargs,
) -> SimulationResult:
    """Runs the closed loop from ``setup.q0`` at rest; a fall is the pelvis origin below
    ``fall_height`` [m] or the support foot (contact group ``fall_contact_group``, "" to
    disable) carrying no load for 50 ms. Integrated as :data:`INTEGRATION` says unless ``kwargs`` (passed to
    :func:`neuromech.simulate`) say otherwise."""
    kwargs = {**INTEGRATION, **kwargs}
    return simulate(
        setup.model,
        controller,
        duration=duration,
        q0=setup.q0,
        contact=setup.contact,
        control_rate=controller_rate(controller),
        record_every=record_every,
        fall_body="pelvis",
        fall_height=fall_height,
        fall_contact_group=fall_contact_group,
        **kwargs,
    )


def controller_rate(controller: BalanceController) -> float:
    """The control rate the controller was built for [Hz]."""
    return float(controller.control_rate)


def support_margin(result: SimulationResult | pd.DataFrame) -> dict:
    """How close the controller came to asking more than the support foot can give: of a
    BalanceController run's recorded ``cop_margin`` (the distance of the centre of pressure that
    its operational-space solution assumes inside the support points' ground bounding box [m]),
    ``min_margin`` [m] (negative: that CoP left the foot) and ``exit_time`` [s], the first
    recorded time it was outside (NaN if never); sampled at the run's recording rate. A foot
    held as if welded can be asked for a pull or a moment that its unilateral contact cannot
    give; from then on it tips, as EXPERIMENT_CONFIG's 12 cm runs show (``support_limits``
    keeps the demand inside)."""
    d = result.data if isinstance(result, SimulationResult) else result
    if "cop_margin" not in d.columns:
        raise ValueError("no 'cop_margin' column: not a BalanceController run's record")
    m = d["cop_margin"].to_numpy(dtype=float)
    out = np.flatnonzero(~(m >= 0))  # NaN (no push) counts as outside
    return {
        "min_margin": float(np.nanmin(np.where(np.isfinite(m), m, -np.inf))),
        "exit_time": float(d["time"].iloc[out[0]]) if out.size else float("nan"),
    }


def support_exit_note(result: SimulationResult, margin: dict) -> str:
    """For a run that did not complete and whose demanded CoP left the foot (``margin`` from
    :func:`support_margin`), the sentence saying when, for its report; otherwise ""."""
    if result.status == "completed" or not np.isfinite(margin["exit_time"]):
        return ""
    return (
        "the controller's demanded centre of pressure left the support foot at "
        f"{margin['exit_time']:.3f} s"
    )


def centre_of_pressure(setup: BalanceSetup, result: SimulationResult) -> pd.DataFrame:
    """The support foot's centre of pressure in a BalanceController run, relative to the centroid
    of its support points (ground axes, x anterior, z right) [m], time-indexed: ``demand_x``,
    ``demand_z`` (where the controller's rigid-support solution puts it), ``measured_x``,
    ``measured_z`` (of the spheres' forces; NaN without load), and the points' extent ``lo_x``,
    ``hi_x``, ``lo_z``, ``hi_z`` (the bounding box of :func:`support_margin`)."""
    d = result.data
    missing = [c for c in ("cop_demand_x", "cop_demand_z") if c not in d.columns]
    if missing:
        raise ValueError(f"no {missing} columns: not a BalanceController run's record")
    model = setup.model
    names = list(model.coordinate_names)
    bodies = [model.body_names[b] for b, _ in setup.support_points]
    out = np.empty((len(d), 8))
    for k, q in enumerate(d[names].to_numpy(dtype=float)):
        p = np.array(
            [model.station_position(q, b, st) for b, (_, st) in zip(bodies, setup.support_points)]
        )
        c = p.mean(axis=0)
        row = d.iloc[k]
        out[k, :4] = [
            row["cop_demand_x"] - c[0],
            row["cop_demand_z"] - c[2],
            row["foot_r_cop_x"] - c[0],
            row["foot_r_cop_z"] - c[2],
        ]
        out[k, 4:] = [
            p[:, 0].min() - c[0],
            p[:, 0].max() - c[0],
            p[:, 2].min() - c[2],
            p[:, 2].max() - c[2],
        ]
    cols = ["demand_x", "demand_z", "measured_x", "measured_z", "lo_x", "hi_x", "lo_z", "hi_z"]
    return pd.DataFrame(out, columns=cols, index=pd.Index(d["time"].to_numpy(), name="time"))


#: The toe-margin schedule of :func:`scheduled_toe_margin` [m]: no margin where the ideal ankle
#: strategy ends this close to the toes, the full margin from ``TOE_MARGIN_SCHEDULE[1]`` on, and
#: the largest margin.
TOE_MARGIN_SCHEDULE = (0.019, 0.066, 0.02)


def scheduled_toe_margin(ideal_margin: float) -> float:
    """The capture-point law's CoP margin at the toes [m] for a translation whose ideal ankle
    strategy ends ``ideal_margin`` [m] inside the toe spheres (:func:`ankle_strategy_margin`):
    linear from 0 at 1.9 cm to 2 cm at 6.6 cm (``TOE_MARGIN_SCHEDULE``), clipped to [0, 2 cm].

    Empirical, from the reference trials (LARGE_TRANSLATION_CONFIG, randomized gains, seeds 0-3,
    2.5 s after the onset; subject 1, 60 ms delay): the toe margins that recovered were 2 cm only
    at -6 cm (ideal margin 6.6 cm), 1-2 cm at -8 cm (5.3 cm), 0-1 cm at -10 cm (3.7 cm) and 0 only
    at -12 cm (1.9 cm): too little margin and the foot rocks on its toe spheres, too much and the
    CoM cannot be stopped. Checked where it was not fitted: -7, -9 and -11 cm recovered 4 of 4;
    -13 cm (ideal margin 0.9 cm) fell 0 of 4.
    """
    if not np.isfinite(ideal_margin):
        raise ValueError(f"scheduled_toe_margin: ideal_margin must be finite, got {ideal_margin}")
    m0, m1, top = TOE_MARGIN_SCHEDULE
    return float(np.clip(top * (ideal_margin - m0) / (m1 - m0), 0.0, top))


def ideal_ankle_margin(setup: BalanceSetup, delay: float) -> float:
    """:func:`ankle_strategy_margin`'s ``margin`` [m] for ``setup``'s own translation and
    ``delay`` [s] (remembered in ``setup.extra``)."""
    key = ("ideal_ankle_margin", float(delay))
    if key not in setup.extra:
        setup.extra[key] = float(ankle_strategy_margin(setup, delay=delay)["margin"])
    return setup.extra[key]


def ankle_strategy_margin(
    setup: BalanceSetup,
    *,
    translation: float | None = None,
    delay: float = 0.060,
    peak_speed: float = 0.4,
    acceleration: float = 5.0,
) -> dict:
    """The best an ankle strategy can do against ``setup``'s platform translation (or
    ``translation`` [m], > 0 anterior), on the linear inverted pendulum: the CoM at height h over
    a point CoP p that may go anywhere between the support spheres' heel and toe, x'' = w^2 (x -
    p) - a(t) relative to the foot (a: the platform's trapezoidal acceleration, ``peak_speed``,
    ``acceleration`` as :func:`single_leg_setup`), w = sqrt(|g| / h). Its capture point xi = x +
    x'/w (Hof, Gazendam & Sinke 2005) obeys xi' = w (xi - p) - a / w, so the final xi is monotone
    in p(t): with the CoP kept under the CoM until ``delay`` [s] after the onset and then at the
    heel (or toe) it reaches its largest (smallest) value, and some CoP policy within the foot
    recovers balance exactly when that interval of final xi meets [heel, toe] once the platform
    stops. Solved in closed form per constant-acceleration piece. Returns ``omega`` [1/s],
    ``height``, ``heel``, ``toe`` (relative to the CoM's start, ground x) [m], ``xi_min``,
    ``xi_max`` [m] and ``margin`` = min(xi_max - heel, toe - xi_min) [m] (negative: no ankle
    strategy recovers; a hip strategy or a step is needed)."""
    model, q0 = setup.model, setup.q0
    d = setup.translation if translation is None else float(translation)
    if not (peak_speed > 0 and acceleration > 0 and delay >= 0):
        raise ValueError(
            f"peak_speed {peak_speed} and acceleration {acceleration} must be > 0, delay {delay} "
            ">= 0"
        )
    com = np.asarray(model.center_of_mass(q0))
    xs = np.array(
        [model.station_position(q0, model.body_names[b], p)[0] for b, p in setup.support_points]
    )
    heel, toe = float(xs.min() - com[0]), float(xs.max() - com[0])
    h = float(com[1])  # above the platform's plane y = 0
    w = float(np.sqrt(np.linalg.norm(model.gravity) / h))
    # The platform's acceleration pieces (duration, acceleration) from the onset.
    dist, sign = abs(d), float(np.sign(d))
    if dist == 0:
        pieces = []
    elif dist >= peak_speed**2 / acceleration:  # reaches the peak speed
        ta = peak_speed / acceleration
        pieces = [
            (ta, sign * acceleration),
            ((dist - peak_speed * ta) / peak_speed, 0.0),
            (ta, -sign * acceleration),
        ]
    else:
        ta = float(np.sqrt(dist / acceleration))
        pieces = [(ta, sign * acceleration), (ta, -sign * acceleration)]
    # Split at the delay: before it the CoP stays under the CoM's start (x = 0).
    timeline, t = [], 0.0
    for dur, a in pieces:
        if t < delay < t + dur:
            timeline += [(delay - t, a, False), (t + dur - delay, a, True)]
        else:
            timeline.append((dur, a, t >= delay))
        t += dur

    def final_xi(p_after: float) -> float:
        xi = 0.0
        for dur, a, acting in timeline:
            p = p_after if acting else 0.0
            c = p + a / w**2  # the piece's fixed point
            xi = c + (xi - c) * np.exp(w * dur)
        return float(xi)

    xi_max, xi_min = final_xi(heel), final_xi(toe)
    return {
        "omega": w,
        "height": h,
        "heel": heel,
        "toe": toe,
        "xi_min": xi_min,
        "xi_max": xi_max,
        "margin": float(min(xi_max - heel, toe - xi_min)),
    }


def com_excursion(result: SimulationResult, setup: BalanceSetup) -> dict:
    """CoM ground-projection excursion from its start, relative to the support foot (the
    right calcaneus origin moves with the platform): max and RMS Euclidean distance [m], and
    the CoM height drop [m]; ``max_ground``: the same in ground (the CoM's own excursion)."""
    d = result.data
    model = setup.model
    names = list(model.coordinate_names)
    q = d[names].to_numpy()
    foot = np.array([np.asarray(model.body_transform(qi, "calcn_r"))[:3, 3] for qi in q])
    com = d[["com_x", "com_y", "com_z"]].to_numpy()
    rel = com - foot
    dist = np.linalg.norm(rel[:, [0, 2]] - rel[0, [0, 2]], axis=1)
    ground = np.linalg.norm(com[:, [0, 2]] - com[0, [0, 2]], axis=1)
    return {
        "max_ground": float(ground.max()),
        "max": float(dist.max()),
        "rms": float(np.sqrt(np.mean(dist**2))),
        "height_drop": float(com[0, 1] - com[:, 1].min()),
    }


def angular_momentum(model, q: pd.DataFrame, u: pd.DataFrame | None = None) -> pd.DataFrame:
    """Whole-body angular momentum about the mass centre in ground, L = sum_i I_i w_i +
    m_i (c_i - c) x v_i [kg m^2/s] (Orin, Goswami & Lee 2013; a standard balance measure, e.g.
    Herr & Popovic 2008), along a motion. ``q``: rows of the model's coordinates (model units):
    a ``balance.run(...).data`` record (its ``<coordinate>_u`` speed columns are used, exact) or a
    trial's coordinates indexed by time [s] (or with a ``time`` column). ``u``: the speeds (columns
    named as the coordinates); without it and without speed columns, the time derivative of
    ``q`` (second-order central differences, one-sided at the ends). Returns (x, y, z) with
    ``q``'s index."""
    from ._core import AngularMomentumTask

    names = list(model.coordinate_names)
    missing = [n for n in names if n not in q.columns]
    if missing:
        raise ValueError(f"angular_momentum: q lacks coordinates {missing}")
    Q = q[names].to_numpy(float)
    speed_cols = [f"{n}_u" for n in names]
    if u is not None:
        lacking = [n for n in names if n not in u.columns]
        if lacking or len(u) != len(q):
            raise ValueError(
                f"angular_momentum: u must have the rows of q and the coordinates; lacks {lacking}"
            )
        U = u[names].to_numpy(float)
    elif all(c in q.columns for c in speed_cols):
        U = q[speed_cols].to_numpy(float)
    else:
        t = np.asarray(q["time"] if "time" in q.columns else q.index, dtype=float)
        if len(t) < 3 or np.any(np.diff(t) <= 0):
            raise ValueError(
                "angular_momentum: q needs >= 3 rows at increasing times to differentiate"
            )
        U = np.gradient(Q, t, axis=0, edge_order=2)
    task = AngularMomentumTask(model)
    L = np.empty((len(Q), 3))
    for k, (qk, uk) in enumerate(zip(Q, U)):
        task.update(model, qk, uk)
        L[k] = task.velocity
    return pd.DataFrame(L, index=q.index, columns=["x", "y", "z"])


def posthoc_activations(
    model,
    data: pd.DataFrame,
    *,
    reserve_optimal_force: float = 1.0,
    passive: bool = False,
    forward_forces: bool | None = None,
):
    """Activations of all muscles at each row of a closed-loop record (``balance.run(...).data``
    with a :func:`neuromech.balance.muscle_allocation` stage): the allocation's static
    optimization (rigid tendon, min sum a^2 + reserve controls^2, muscles' torques + reserves =
    recorded ``<coord>_tau`` on the actuated coordinates) re-solved from the recorded state.
    ``passive`` (as ``muscle_allocation(passive=True)``, the muscle-driven loop's): the muscles'
    rigid-tendon forces at activation 0 (passive fiber force and the minimum activation's) are
    known torques, the activations go on top of the minimum activation (returned: minimum
    activation + the optimized part). ``forward_forces`` (with ``passive``; None: ``passive``,
    as :func:`muscle_allocation`): the muscles' forces are the rigid-tendon muscles' own,
    solved at each row to the point where the optimization's linearization of them (the
    tangent at its own solution) is exact, by Newton's iteration from the previous row's
    activations (to 1e-10 or 50 iterations; the loop's C++ takes one step per tick from the
    last tick's activations). Returns (time x muscles DataFrame, max torque residual [N m])."""
    from ._core import (
        BoundedQP,
        InextensibleTendonForce,
        MuscleDrivenModel,
        MuscleSet,
        PathSet,
        floating_base_dofs,
    )
    from .tools.static_optimization import max_isometric_forces

    paths, muscles = PathSet(model), MuscleSet(model)
    fmax = max_isometric_forces(model)
    names = [n for n in paths.names if n in fmax]
    rows = [paths.names.index(n) for n in names]
    order = [list(muscles.names).index(n) for n in names]  # muscle-set index of each row
    force = InextensibleTendonForce(muscles)
    base = set(floating_base_dofs(model))
    act = [i for i in range(model.nu) if i not in base]
    coords = list(model.coordinate_names)
    q = data[coords].to_numpy(float)
    u = data[[f"{c}_u" for c in coords]].to_numpy(float)
    tau = data[[f"{c}_tau" for c in coords]].to_numpy(float)
    nm, nr = len(names), len(act)
    qp = BoundedQP(nr, nm + nr)
    w = np.ones(nm + nr)
    a_min = np.zeros(nm)
    linear = passive if forward_forces is None else forward_forces
    if linear and not passive:
        raise ValueError("forward_forces=True needs passive=True (the forward muscles' forces)")
    if passive:
        # The muscles' own forces at zero excitation (rigid tendons, activation = excitation).
        driven = MuscleDrivenModel(model, rigid_tendon=True, activation_dynamics=False)
        zero = np.zeros(len(muscles))
        a_min = np.array([muscles.parameters(n)["minimum_activation"] for n in names])
        a_last = np.array([muscles.parameters(n)["default_activation"] for n in names])
    lo = np.concatenate([np.zeros(nm), np.full(nr, -1e9)])
    hi = np.concatenate([1.0 - a_min, np.full(nr, 1e9)])
    out = np.empty((len(data), nm))
    resid = 0.0
    for k in range(len(data)):
        R = np.asarray(paths.moment_arms(model, q[k]))[rows]  # (nm, nu), R = -dl/du
        if not linear:  # linearized: the forward muscles' slopes replace this force below
            L = np.asarray(paths.lengths(model, q[k]))
            V = np.asarray(paths.speeds(model, q[k], u[k]))
            Lm = np.zeros(len(muscles))
            Vm = np.zeros(len(muscles))
            Lm[order], Vm[order] = L[rows], V[rows]
            F = np.asarray(force.calc(Lm, Vm))[order]
        target = tau[k, act]
        if passive:
            xk = np.concatenate([q[k], u[k]])

            def forces(a, xk=xk):
                """The forward muscles' tendon forces at activations a (row order)."""
                e = np.zeros(len(muscles))
                e[order] = a
                return np.asarray(driven.compute_muscles(xk, e))[order]

            if not linear:  # at the minimum activation (the model clamps to it)
                known = forces(zero[:nm])
        for _ in range(50 if linear else 1):
            if linear:
                # Newton: the forward muscles' tangent at the current activations.
                h = 1e-5
                ar = np.clip(a_last, a_min, 1.0)
                ad = np.clip(ar, a_min + h, 1.0 - h)
                F = (forces(ad + h) - forces(ad - h)) / (2 * h)
                known = forces(ar) - F * (ar - a_min)
            goal = target - (R.T @ known)[act] if passive else target
            A = np.hstack([(R * F[:, None]).T[act], reserve_optimal_force * np.eye(nr)])
            x, _ = qp.solve(A, goal, w, lo, hi)
            x = np.asarray(x)
            if linear:
                change = np.abs(a_min + x[:nm] - a_last).max()
                a_last = a_min + x[:nm]
                if change < 1e-10:
                    break
        resid = max(resid, float(np.abs(A @ x - goal).max()))
        out[k] = a_min + x[:nm]
    return pd.DataFrame(
        out, index=pd.Index(data.time.to_numpy(), name="time"), columns=names
    ), resid
