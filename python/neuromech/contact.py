"""Foot-ground contact for OpenSim gait models: five Hunt-Crossley spheres per foot under the
calcaneus and toes, on a ground half-space that can ride a moving support surface."""

from __future__ import annotations

import numpy as np

from ._core import (
    ContactForceSpec,
    ContactHalfSpaceSpec,
    ContactSet,
    ContactSpec,
    FootSpheresPlacement,
    HuntCrossleyMaterial,
    Model,
    SupportSurface,
    add_foot_contact_spheres,
)

__all__ = ["foot_contact_set", "foot_contact_spec"]


def foot_contact_spec(
    model: Model,
    *,
    stiffness: float = 1.0e7,
    dissipation: float = 3.0,
    static_friction: float = 0.8,
    dynamic_friction: float = 0.6,
    viscous_friction: float = 0.0,
    transition_velocity: float = 0.01,
    radius: float = 0.02,
    foot_length: float = 0.28,
    foot_width: float = 0.09,
    heel_offset: float = -0.02,
    sole_height: float = -0.01,
    on_support_surface: bool = True,
) -> ContactSpec:
    """Five contact spheres per foot (heel, lateral midfoot, 1st and 5th metatarsal heads,
    hallux) on ``calcn_r/l`` and ``toes_r/l``, each with a HuntCrossleyForce against the plane
    y = 0 (``platform``); output groups ``foot_r`` and ``foot_l``.

    The default placement fits gait2392 (gait2392_Scale_MarkerSet: heel at x = -0.02 m and toe
    tip at 0.26 m in the calcaneus frame); materials are the same on both surfaces (Simbody
    then uses half the stiffness^(2/3) in series). Lengths [m], stiffness [N/m^2],
    dissipation and viscous friction [s/m], transition velocity [m/s].
    """
    spec = ContactSpec()
    spec.half_spaces = [ContactHalfSpaceSpec("platform", on_support_surface=on_support_surface)]
    force = ContactForceSpec("foot", "HuntCrossleyForce")
    mat = HuntCrossleyMaterial(
        stiffness, dissipation, static_friction, dynamic_friction, viscous_friction
    )
    hc = force.hunt_crossley
    hc.sphere = mat
    hc.half_space = mat
    hc.transition_velocity = transition_velocity
    force.hunt_crossley = hc
    for side in "rl":
        calcn, toes = f"calcn_{side}", f"toes_{side}"
        p = FootSpheresPlacement()
        p.calcaneus = calcn
        p.toes = toes if toes in model.body_names else calcn
        if p.toes != calcn:
            # mtp joint origin in the calcaneus frame, at the default pose.
            xc = np.asarray(model.body_transform(model.default_q, calcn))
            xt = np.asarray(model.body_transform(model.default_q, toes))
            p.toes_origin = xc[:3, :3].T @ (xt[:3, 3] - xc[:3, 3])
        p.foot_length = foot_length
        p.foot_width = foot_width
        p.heel_offset = heel_offset
        p.sole_height = sole_height
        p.radius = radius
        p.right = side == "r"
        add_foot_contact_spheres(spec, p, f"foot_{side}", "platform", force, f"foot_{side}")
    return spec


def foot_contact_set(
    model: Model, support_surface: SupportSurface | None = None, **kwargs: float
) -> ContactSet:
    """:func:`foot_contact_spec` resolved against ``model`` with a support surface."""
    return ContactSet(
        model, foot_contact_spec(model, **kwargs), support_surface or SupportSurface()
    )
