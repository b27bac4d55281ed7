"""Maximal isometric forces from muscle volumes: F0 = sigma V / l0 (PCSA = volume / optimal fiber
length), with V from Handsfield et al. 2014's regressions on the height-mass product.

``strength="handsfield2014"`` of :func:`neuromech.default_model.make_parameters` uses it; the
default (``"delp1990"``) keeps Delp et al. 1990's fixed forces, which do not scale with the subject.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from .parameters import read_table

#: Strength models of ``make_parameters(strength=...)``: Delp et al. 1990's forces (fixed) or
#: Handsfield et al. 2014's volumes over the optimal fiber length times a specific tension.
STRENGTH_MODELS = ("delp1990", "handsfield2014")

#: Specific tension [Pa] of ``strength="handsfield2014"`` unless given: 30 N/cm^2, the in vivo
#: quadriceps value of Erskine RM, Jones DA, Maganaris CN, Degens H (2009) In vivo specific tension
#: of the human quadriceps femoris muscle, Eur J Appl Physiol 106:827-838 (30 +- 5 N/cm^2, with
#: PCSA = volume / fascicle length, the definition used here). Other values in use: 61 N/cm^2
#: (Rajagopal et al. 2016 with Handsfield's volumes), 26.8 N/cm^2 (suggested by a systematic review of
#: 30 in vivo studies of 1983-2023).
HANDSFIELD_SPECIFIC_TENSION = 3.0e5


def handsfield_volumes(height: float, mass: float) -> dict[str, float]:
    """Volume [m^3] of each Handsfield 2014 muscle (``muscle_volumes_handsfield2014.csv``) for a
    subject of stature ``height`` [m] and body mass ``mass`` [kg]; ValueError for a non-positive
    size or a regression that gives no positive volume."""
    if not (height > 0 and mass > 0 and math.isfinite(height) and math.isfinite(mass)):
        raise ValueError(f"height and mass must be finite and > 0; got {height} m, {mass} kg")
    out = {}
    for r in read_table("muscle_volumes_handsfield2014.csv"):
        v = float(r["slope_cm3_per_m_kg"]) * height * mass + float(r["intercept_cm3"])
        if not v > 0:
            raise ValueError(
                f"muscle_volumes_handsfield2014.csv: {r['handsfield_muscle']} has volume {v:.3g} "
                f"cm^3 at {height} m x {mass} kg (the regression's range is young adults)"
            )
        out[r["handsfield_muscle"]] = v * 1e-6
    return out


def handsfield_forces(
    height: float,
    mass: float,
    specific_tension: float,
    delp: Mapping[str, Mapping[str, float]],
) -> dict[str, float]:
    """F0 [N] of the model muscles (without side) that Handsfield 2014 covers: sigma V w / l0.

    ``specific_tension`` sigma [Pa] > 0; ``delp[muscle]``: ``max_isometric_force`` [N] (Delp 1990)
    and ``optimal_fiber_length`` [m] (the subject's). A volume V shared by several model muscles
    goes to each in proportion w to Delp's F0 l0 (his volume shares)."""
    if not (specific_tension > 0 and math.isfinite(specific_tension)):
        raise ValueError(f"specific_tension must be finite and > 0 Pa; got {specific_tension}")
    volumes = handsfield_volumes(height, mass)
    out = {}
    for r in read_table("muscle_volumes_handsfield2014.csv"):
        parts = r["model_muscles"].split()
        missing = [m for m in parts if m not in delp]
        if missing:
            raise ValueError(f"muscle_volumes_handsfield2014.csv: unknown model muscles {missing}")
        share = {m: delp[m]["max_isometric_force"] * delp[m]["optimal_fiber_length"] for m in parts}
        total = sum(share.values())
        for m in parts:
            v = volumes[r["handsfield_muscle"]] * share[m] / total
            out[m] = specific_tension * v / delp[m]["optimal_fiber_length"]
    return out
