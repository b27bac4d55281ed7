"""neuromech's own default musculoskeletal model: a parametric gait2392-family builder.

23 coordinates named as in gait2392 (pelvis 6-DoF free; lumbar 3 DoF; per leg hip 3, knee 1, ankle,
subtalar and mtp 1 each; lock hip rotation and mtp for the 19-DoF configuration), 12 bodies, 92
Thelen2003Muscles named as in Delp et al. 1990 / gait2392, anatomical markers and five contact spheres
per foot. Numbers come from the cited tables in ``data/default_model`` (de Leva 1996 segment inertia
parameters, Delp et al. 1990 muscle parameters, optionally Handsfield et al. 2014's muscle volumes for
the strengths, Winter 2009 and Bell et al. 1990 dimensions, Inman 1976 joint axes) and the project's
own anatomical construction of the muscle paths.

The builder writes an OpenSim 4.x ``.osim`` document (format 40600) and loads it with the regular
reader, so export and re-import hold by construction::

    import neuromech as nm
    model = nm.default_model.build_model(1.72, 68.0)                 # 23 DoF
    balance = nm.default_model.build_model(1.79, 84.5, lock=nm.default_model.LOCK_19DOF)
    nm.default_model.write_model("subject.osim", 1.72, 68.0)         # open it in OpenSim
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .knee import knee_translation
from .osim_writer import (
    contact_spheres,
    muscle_table,
    osim_text,
    patella_location,
    standing_pelvis_height,
)
from .parameters import (
    BODIES,
    DEFAULT_SEGMENT_TABLE,
    KNEE_MODELS,
    SEGMENT_TABLES,
    DefaultModelParameters,
    data_dir,
    default_parameters,
    read_table,
)
from .strength import HANDSFIELD_SPECIFIC_TENSION, STRENGTH_MODELS, handsfield_forces
from .variations import (
    VARIATIONS,
    redistribute_right_to_left,
    redistribute_upper_to_legs,
    vary_inertias,
    vary_lengths,
    vary_masses,
    vary_pelvis_width,
    vary_thigh_shank,
)

#: Coordinates locked for the 19-DoF (balance) configuration.
LOCK_19DOF = ["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"]


def make_parameters(
    height: float = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    tendon_slack: str = "mid_range",
    segment_table: str = DEFAULT_SEGMENT_TABLE,
    knee: str = "hinge",
    strength: str = "delp1990",
    specific_tension: float = HANDSFIELD_SPECIFIC_TENSION,
) -> DefaultModelParameters:
    """The parameters of a default model scaled to a subject.

    Args:
        height: stature [m]; lengths scale with it.
        mass: body mass [kg]; masses scale with it, inertias with mass x length^2.
        foot_length: heel-to-toe length [m] (default: de Leva's 14.82% of stature); sets the foot's
            antero-posterior dimensions and the contact spheres.
        overrides: ``{"body_mass": {body: kg}, "body_inertia": {body: (Ixx, Iyy, Izz)},
            "body_scale": {body: (sx, sy, sz)}, "muscles": {muscle: {property: value}},
            "variations": {name: x}}`` (variations: keys of ``VARIATIONS``, applied in the given
            order after the other overrides).
        tendon_slack: ``"mid_range"`` (default): each tendon slack length is set from the model's
            own paths so that the fiber is at its optimal length (pennation as at optimum) at the
            middle of the muscle-tendon length range over the ranges of the joints it crosses
            (the rationale of Manal & Buchanan 2004, J Appl Biomech 20:195: tendon slack lengths
            belong to a path geometry, and Delp's belong to Delp's); the obliques keep their
            published values (``slack_rule`` in ``muscles_delp1990.csv``). The rule is applied to
            the subject before the variations, which then change what they name only.
            ``"mid_range_varied"``: the same rule applied again after the variations (the tendons
            fitted to the varied bones, e.g. after ``thigh_shank``, which keeps the muscle
            parameters; the muscle overrides are applied again after it). ``"delp1990"``: Delp
            et al. 1990's (trunk: Anderson & Pandy 1999's) published values scaled with stature.
        segment_table: the segment inertia parameters (masses, mass centres, radii of gyration):
            ``"dumas2007"`` (Dumas, Cheze & Verriest 2007, males), ``"dumas2007_female"`` (their
            females) or ``"deleva1996"`` (de Leva 1996, males); see ``SEGMENT_TABLES``.
        knee: ``"hinge"`` (default; a fixed flexion axis) or ``"fourbar"``: the tibia also
            translates in the femur frame as the crossed four-bar linkage of the cruciate ligaments
            (O'Connor et al. 1989) makes it (``neuromech.default_model.knee``), exported as two
            SimmSplines of the knee angle in the knee's CustomJoint.
        strength: ``"delp1990"`` (default): Delp et al. 1990's maximal isometric forces, the same
            for every subject; ``"handsfield2014"``: F0 = ``specific_tension`` x V / l0 with each
            muscle's volume V from Handsfield et al. 2014's regression on height x mass and its
            (scaled) optimal fiber length l0, for the 39 model muscles per side that the study's
            35 cover (the other 7 keep Delp's, the trunk Anderson & Pandy's); see
            ``neuromech.default_model.strength``. Muscle overrides apply after.
        specific_tension: sigma [Pa] of ``strength="handsfield2014"`` (default 30 N/cm^2, Erskine
            et al. 2009, ``strength.HANDSFIELD_SPECIFIC_TENSION``).

    Raises:
        ValueError: bad sizes, unknown bodies, muscles, override keys or variations.
    """
    p = default_parameters(height, mass, foot_length, segment_table)
    if knee not in KNEE_MODELS:
        raise ValueError(f"knee must be one of {KNEE_MODELS}; got {knee!r}")
    p.knee = knee
    if strength not in STRENGTH_MODELS:
        raise ValueError(f"strength must be one of {STRENGTH_MODELS}; got {strength!r}")
    if not (specific_tension > 0 and np.isfinite(specific_tension)):
        raise ValueError(f"specific_tension must be finite and > 0 Pa; got {specific_tension}")
    p.strength, p.specific_tension = strength, float(specific_tension)
    overrides = dict(overrides or {})
    known = {"body_mass", "body_inertia", "body_scale", "muscles", "variations"}
    bad = set(overrides) - known
    if bad:
        raise ValueError(f"unknown override keys {sorted(bad)}; expected {sorted(known)}")

    def bodies(key: str) -> Mapping[str, Any]:
        d = overrides.get(key, {})
        unknown = set(d) - set(BODIES)
        if unknown:
            raise ValueError(f"{key}: unknown bodies {sorted(unknown)}; bodies are {BODIES}")
        return d

    for b, m in bodies("body_mass").items():
        if not m > 0:
            raise ValueError(f"body_mass[{b}] must be positive; got {m}")
        p.body_second_moments[b] = p.body_second_moments[b] * (float(m) / p.body_mass[b])
        p.body_mass[b] = float(m)
    for b, inertia in bodies("body_inertia").items():
        p.set_inertia(b, np.asarray(inertia, dtype=float))
    for b, sc in bodies("body_scale").items():
        sc = np.asarray(sc, dtype=float)
        if sc.shape != (3,) or np.any(sc <= 0):
            raise ValueError(f"body_scale[{b}] must be 3 positive factors; got {sc}")
        p.scale[b] = sc
    rules = ("mid_range", "mid_range_varied", "delp1990")
    if tendon_slack not in rules:
        raise ValueError(f"tendon_slack must be one of {rules}; got {tendon_slack!r}")
    if tendon_slack != "delp1990":
        p = calibrate_tendon_slack(p)
    muscles = overrides.get("muscles", {})
    names = set(muscle_table(p))
    unknown = set(muscles) - names
    if unknown:
        raise ValueError(f"muscles: unknown muscles {sorted(unknown)}")

    def apply_muscle_overrides(p: DefaultModelParameters) -> None:
        for m, props in muscles.items():
            p.muscle_overrides.setdefault(m, {}).update({k: float(v) for k, v in props.items()})

    apply_muscle_overrides(p)
    variations = overrides.get("variations", {})
    for name, x in variations.items():
        if name not in VARIATIONS:
            raise ValueError(f"unknown variation {name!r}; known: {sorted(VARIATIONS)}")
        p = VARIATIONS[name](p, x)
    if tendon_slack == "mid_range_varied" and variations:
        p = calibrate_tendon_slack(p)
        apply_muscle_overrides(p)
    return p


def calibrate_tendon_slack(p: DefaultModelParameters) -> DefaultModelParameters:
    """A copy of p whose tendon slack lengths put each fiber at its optimal length at the middle of
    its muscle-tendon length range (see ``make_parameters``); the range is sampled over every
    coordinate the muscle crosses (non-zero moment arm in the neutral pose), one at a time over its
    range with the others at zero (pelvis coordinates excluded). Tendons are at least 10% of the
    optimal fiber length. Muscles whose ``slack_rule`` in ``muscles_delp1990.csv`` is
    ``"published"`` (the obliques) keep the table's slack length."""
    from .. import _core

    model = build_model(p)
    paths = _core.PathSet(model)
    q0 = np.array(model.default_q)
    R0 = np.asarray(paths.moment_arms(model, q0))
    names = list(paths.names)
    lo, hi = np.asarray(model.range_min), np.asarray(model.range_max)
    grid = np.linspace(0.0, 1.0, 13)
    lengths = {}
    for j, c in enumerate(model.coordinate_names):
        if c.startswith("pelvis_") or not np.any(np.abs(R0[:, j]) > 1e-6):
            continue
        L = []
        for t in grid:
            q = q0.copy()
            q[j] = lo[j] + t * (hi[j] - lo[j])
            L.append(np.asarray(paths.lengths(model, q)))
        lengths[j] = np.array(L)  # (grid, muscles)
    q = p.copy()
    table = muscle_table(p)
    published = {
        r["muscle"] for r in read_table("muscles_delp1990.csv") if r["slack_rule"] == "published"
    }
    for i, n in enumerate(names):
        if n[:-2] in published:
            continue
        crossed = [j for j in lengths if abs(R0[i, j]) > 1e-6]
        samples = np.concatenate([lengths[j][:, i] for j in crossed])
        mid = 0.5 * (samples.min() + samples.max())
        lo_fib = table[n]["optimal_fiber_length"] * np.cos(table[n]["pennation_angle_at_optimal"])
        # Floor: a tendon of at least 10% of the optimal fiber length (short paths after variations).
        lts = max(mid - lo_fib, 0.1 * table[n]["optimal_fiber_length"])
        q.muscle_overrides.setdefault(n, {})["tendon_slack_length"] = float(lts)
    return q


#: make_parameters' keyword options that write_model and build_model forward.
_OPTIONS = (
    "foot_length",
    "overrides",
    "tendon_slack",
    "segment_table",
    "knee",
    "strength",
    "specific_tension",
)


def _parameters(height, mass, options: Mapping[str, Any]) -> DefaultModelParameters:
    """``height`` itself when it is a DefaultModelParameters, else :func:`make_parameters` with
    the ``_OPTIONS`` of ``options`` (the caller's arguments)."""
    if isinstance(height, DefaultModelParameters):
        return height
    return make_parameters(height, mass, **{k: options[k] for k in _OPTIONS})


def write_model(
    path: str | os.PathLike,
    height: float | DefaultModelParameters = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    tendon_slack: str = "mid_range",
    segment_table: str = DEFAULT_SEGMENT_TABLE,
    knee: str = "hinge",
    strength: str = "delp1990",
    specific_tension: float = HANDSFIELD_SPECIFIC_TENSION,
) -> Path:
    """Writes the default model as an OpenSim 4.x ``.osim`` file (format 40600); returns the path.

    ``height`` may be a :class:`DefaultModelParameters` (e.g. from a variation function); otherwise
    the arguments are those of :func:`make_parameters`.
    """
    p = _parameters(height, mass, locals())
    path = Path(path)
    path.write_text(osim_text(p))
    return path


def build_model(
    height: float | DefaultModelParameters = 1.80,
    mass: float = 75.0,
    *,
    foot_length: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    tendon_slack: str = "mid_range",
    segment_table: str = DEFAULT_SEGMENT_TABLE,
    knee: str = "hinge",
    strength: str = "delp1990",
    specific_tension: float = HANDSFIELD_SPECIFIC_TENSION,
    lock: Sequence[str] = (),
):
    """Builds the default model for a subject and reads it with neuromech's ``.osim`` reader from
    the document text (no file): ``model.spec.source_file`` is ``"<neuromech default model ...>"``
    (stature, mass, segment table, knee model and, if not Delp's, the strength model).

    Arguments as :func:`write_model`; ``lock``: coordinates to freeze (e.g. ``LOCK_19DOF``).
    Returns a :class:`neuromech.Model`, the same as ``load_model`` of the file ``write_model`` writes.
    """
    from .._core import Model, read_osim_string

    p = _parameters(height, mass, locals())
    spec = read_osim_string(osim_text(p), source_name(p))
    if lock:
        spec = spec.lock_coordinates(list(lock), [])
    return Model(spec)


def source_name(p: DefaultModelParameters) -> str:
    """The source name of a model built in memory from p (in ``model.spec.source_file`` and in
    reader messages)."""
    strength = (
        f"; {p.strength} strength ({p.specific_tension / 1e4:g} N/cm^2)"
        if p.strength != "delp1990"
        else ""
    )
    return (
        f"<neuromech default model {p.height:g} m, {p.mass:g} kg; {p.segment_table} segments, "
        f"{p.knee} knee{strength}>"
    )


__all__ = [
    "BODIES",
    "DEFAULT_SEGMENT_TABLE",
    "HANDSFIELD_SPECIFIC_TENSION",
    "KNEE_MODELS",
    "LOCK_19DOF",
    "SEGMENT_TABLES",
    "STRENGTH_MODELS",
    "VARIATIONS",
    "DefaultModelParameters",
    "build_model",
    "calibrate_tendon_slack",
    "contact_spheres",
    "data_dir",
    "handsfield_forces",
    "knee_translation",
    "make_parameters",
    "muscle_table",
    "osim_text",
    "patella_location",
    "redistribute_right_to_left",
    "redistribute_upper_to_legs",
    "source_name",
    "standing_pelvis_height",
    "vary_inertias",
    "vary_lengths",
    "vary_masses",
    "vary_pelvis_width",
    "vary_thigh_shank",
    "write_model",
]
