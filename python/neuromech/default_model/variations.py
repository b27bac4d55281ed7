"""The seed-003 body variations of the default model (each returns a modified copy).

``x`` is a signed fraction (0.1 = +10%). Masses and inertias are changed together where mass moves
between bodies (radii of gyration kept); lengths change geometry only (joint locations, mass-centre
locations, muscle points, markers, contact spheres), not masses or inertias, unless the function says so.
"""

from __future__ import annotations

import numpy as np

from .parameters import BODIES, DefaultModelParameters

LEG_BODIES = {
    side: [f"{b}_{side}" for b in ("femur", "tibia", "talus", "calcn", "toes")] for side in "rl"
}
#: Upper body of the upper-body-to-leg redistribution: the torso (head, arms and trunk above the
#: lumbar joint) and the pelvis.
UPPER_BODY = ["torso", "pelvis"]


def _check(x: float) -> float:
    x = float(x)
    if not -1.0 < x < 10.0:
        raise ValueError(f"variation fraction must be in (-1, 10); got {x}")
    return x


def _scale_body_mass(p: DefaultModelParameters, body: str, f: float) -> None:
    """Body mass times f, inertia with it (same radii of gyration)."""
    p.body_mass[body] *= f
    p.body_second_moments[body] = p.body_second_moments[body] * f


def vary_masses(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """All body masses (and with them all inertias) times (1 + x): total mass times (1 + x)."""
    f = 1.0 + _check(x)
    q = p.copy()
    for b in BODIES:
        _scale_body_mass(q, b, f)
    return q


def vary_inertias(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """All body inertias times (1 + x); masses, mass centres and geometry unchanged."""
    f = 1.0 + _check(x)
    q = p.copy()
    for b in BODIES:
        q.body_second_moments[b] = q.body_second_moments[b] * f
    return q


def vary_lengths(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """All lengths times (1 + x): every body's geometry (joint locations, mass-centre locations,
    muscle points, markers, contact spheres; muscle fiber and tendon lengths with them). Masses and
    inertias unchanged."""
    f = 1.0 + _check(x)
    q = p.copy()
    for b in BODIES:
        q.scale[b] = q.scale[b] * f
    for name, props in _muscle_lengths(q, f).items():
        q.muscle_overrides.setdefault(name, {}).update(props)
    return q


def _muscle_lengths(p: DefaultModelParameters, f: float) -> dict[str, dict[str, float]]:
    from .osim_writer import muscle_table

    return {
        n: {
            "optimal_fiber_length": v["optimal_fiber_length"] * f,
            "tendon_slack_length": v["tendon_slack_length"] * f,
        }
        for n, v in muscle_table(p).items()
    }


def redistribute_upper_to_legs(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """Moves the fraction x of the upper body's mass (torso and pelvis) to the legs: upper-body masses
    times (1 - x), the mass taken added to the leg bodies in proportion to their masses (x < 0 moves
    mass the other way). Total mass unchanged; inertias follow their bodies' masses."""
    x = _check(x)
    q = p.copy()
    upper = sum(q.body_mass[b] for b in UPPER_BODY)
    legs = [b for s in "rl" for b in LEG_BODIES[s]]
    leg = sum(q.body_mass[b] for b in legs)
    moved = x * upper
    if moved >= leg + upper or moved <= -upper:
        raise ValueError(f"cannot move {moved:.3g} kg between upper body and legs")
    for b in UPPER_BODY:
        _scale_body_mass(q, b, 1.0 - x)
    for b in legs:
        _scale_body_mass(q, b, 1.0 + moved / leg)
    return q


def redistribute_right_to_left(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """Moves the fraction x of the right leg's mass to the left leg (each body in proportion); total
    mass unchanged; inertias follow their bodies' masses."""
    x = _check(x)
    q = p.copy()
    right = sum(q.body_mass[b] for b in LEG_BODIES["r"])
    left = sum(q.body_mass[b] for b in LEG_BODIES["l"])
    moved = x * right
    for b in LEG_BODIES["r"]:
        _scale_body_mass(q, b, 1.0 - x)
    for b in LEG_BODIES["l"]:
        _scale_body_mass(q, b, 1.0 + moved / left)
    return q


def vary_thigh_shank(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """Thigh (femur) length times (1 + x) and shank (tibia) length times (1 - x), both legs: the
    longitudinal (y) geometry of femur and tibia, their muscle points and mass-centre locations.
    Masses, inertias and muscle parameters unchanged."""
    x = _check(x)
    q = p.copy()
    for s in "rl":
        q.scale[f"femur_{s}"] = q.scale[f"femur_{s}"] * np.array([1.0, 1.0 + x, 1.0])
        q.scale[f"tibia_{s}"] = q.scale[f"tibia_{s}"] * np.array([1.0, 1.0 - x, 1.0])
    return q


def vary_pelvis_width(p: DefaultModelParameters, x: float) -> DefaultModelParameters:
    """Pelvis width times (1 + x): the medio-lateral (z) geometry of the pelvis (hip joint centres,
    pelvic muscle points, ASIS markers). Masses, inertias and muscle parameters unchanged."""
    x = _check(x)
    q = p.copy()
    q.scale["pelvis"] = q.scale["pelvis"] * np.array([1.0, 1.0, 1.0 + x])
    return q


#: The seed-003 variations by name.
VARIATIONS = {
    "masses": vary_masses,
    "inertias": vary_inertias,
    "lengths": vary_lengths,
    "upper_to_legs": redistribute_upper_to_legs,
    "right_to_left": redistribute_right_to_left,
    "thigh_shank": vary_thigh_shank,
    "pelvis_width": vary_pelvis_width,
}
