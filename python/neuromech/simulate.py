"""Closed-loop forward simulation: a controller in the loop, contact, a moving platform.

The controller runs at a fixed control rate; its torques are held (zero-order hold) while the
error-controlled Dormand-Prince integrator advances the model with its contact forces. Results
come back as a :class:`SimulationResult` whose ``data`` is a pandas DataFrame with one row per
recorded control tick (columns: ``time``, coordinates, ``<coord>_u``, ``<coord>_tau``, per
contact group ``<group>_force_x``.. ``_moment_`` .. ``_cop_``, ``surface_position_*``,
``surface_velocity_*``, ``surface_acceleration_*``, ``com_x``, ``com_y``, ``com_z``, then the
controller's own signals: for :class:`neuromech.BalanceController` the task positions
``task_<t>_x..z``, references ``ref_<t>_x..z`` [m] and applied (delayed) task accelerations
``acc_<t>_x..z`` [m/s^2] of t = ``com``, ``swing_foot``, ``torso``, and the centre of pressure
its solution assumes, ``cop_demand_x``, ``cop_demand_z`` [m], with its margin inside the support
``cop_margin`` [m]: :func:`neuromech.balance.support_margin`).

With ``muscles=True`` the model is muscle-driven (:class:`neuromech.MuscleDrivenClosedLoop`): the
controller's excitations (one per muscle, e.g. an :class:`neuromech.AllocatedController` whose
static optimization gives them, or a Python controller returning ``(tau, excitations)``) drive
the muscles' activation dynamics and fiber lengths, integrated with q and u by the same
error-controlled integrator; the controller's torques are added (reserve actuators); contact
forces enter through the muscle-driven dynamics' force hook. Extra columns: ``<muscle>.excitation``,
``<muscle>.activation``, ``<muscle>.fiber_length``; locked coordinates (``<locked>`` in the
``.osim``) stay where they are.

Example::

    import neuromech as nm
    model = nm.load_model("2D_gait.osim")
    contact = nm.ContactSet(model, nm.read_contact_spec(model.spec))

    class Hold(nm.Controller):
        def compute(self, t, q, u):
            return 500.0 * (model.default_q - q) - 50.0 * u

    result = nm.simulate(model, Hold(), duration=1.0, contact=contact)
    result.data["com_y"].plot()
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ._core import (
    BodyLoad,
    ClosedLoopSettings,
    ClosedLoopSimulation,
    ContactSet,
    ContactSpec,
    Controller,
    ExternalLoadsSpec,
    Model,
    MuscleDrivenClosedLoop,
    SupportSurface,
    TimeSeriesTable,
)

__all__ = ["MIN_MEAN_STEP", "SimulationResult", "default_step_budget", "simulate"]


@dataclass
class SimulationResult:
    """What a closed-loop run produced.

    Attributes:
        status: ``"completed"``, ``"fell"``, ``"blew_up"``, ``"integration_failed"`` or
            ``"controller_failed"``.
        message: why the run ended early ("" when completed); names the controller and the
            coordinate when a controller returned NaN.
        end_time: time of the last state reached [s].
        data: recorded columns, one row per recorded control tick (kept up to the end).
        final_q, final_u: state at ``end_time``.
        steps, evaluations: integrator totals (accepted steps, derivative evaluations).
        final_state: the whole system state at ``end_time`` (muscle-driven: with the
            activations and fiber lengths).
        state_names: names of ``final_state``'s components.
    """

    status: str
    message: str
    end_time: float
    data: pd.DataFrame
    final_q: np.ndarray
    final_u: np.ndarray
    steps: int
    evaluations: int
    final_state: np.ndarray | None = None
    state_names: list[str] = field(default_factory=list)

    @property
    def completed(self) -> bool:
        """True when the run reached its final time."""
        return self.status == "completed"


#: The smallest mean step [s] a run's default step budget allows over a control tick
#: (:func:`default_step_budget`): a hundred times below the ~10 us steps a stiff foot contact
#: needs, so only a run that creeps on in tiny steps meets it.
MIN_MEAN_STEP = 1e-7


def default_step_budget(control_rate: float) -> int:
    """The integrator steps :func:`simulate` allows per control tick by default: the tick's
    length over :data:`MIN_MEAN_STEP` (10 000 at 1 kHz), at least 1000. ``control_rate`` [Hz]
    must be > 0 (ValueError)."""
    if not control_rate > 0:
        raise ValueError(f"control rate must be > 0, got {control_rate}")
    return max(1000, math.ceil(1.0 / (control_rate * MIN_MEAN_STEP)))


def simulate(
    model: Model,
    controller: Controller | None = None,
    *,
    duration: float,
    q0: np.ndarray | None = None,
    u0: np.ndarray | None = None,
    contact: ContactSet | ContactSpec | None = None,
    support_surface: SupportSurface | None = None,
    control_rate: float = 1000.0,
    record_every: int = 1,
    accuracy: float = 1e-6,
    absolute_tolerance: float = 1e-8,
    max_step: float = 0.01,
    max_steps_per_tick: int | None = None,
    integrator: str = "dormand_prince45",
    fall_body: str = "",
    fall_height: float = 0.0,
    fall_contact_group: str = "",
    fall_contact_time: float = 0.05,
    loads: Sequence[BodyLoad] = (),
    external_loads: tuple[ExternalLoadsSpec, TimeSeriesTable] | None = None,
    muscles: bool = False,
    activations0: np.ndarray | None = None,
    rigid_tendon: bool = False,
    activation_dynamics: bool = True,
) -> SimulationResult:
    """Runs a closed-loop forward simulation from (q0, u0) at t = 0.

    Args:
        model: the model (no Ball or Free joints).
        controller: a :class:`neuromech.Controller` (C++ one such as ``JointPDController`` or
            a Python subclass defining ``compute(self, t, q, u) -> tau``); None: no controls.
        duration: simulated time [s].
        q0, u0: initial state (default: the model's default pose, at rest).
        contact: a ContactSet, or a ContactSpec resolved here (with ``support_surface``).
        support_surface: moving platform for a ContactSpec's half-spaces marked
            ``on_support_surface``.
        control_rate: controller calls per second [Hz].
        record_every: record every n-th control tick.
        accuracy, absolute_tolerance, max_step: integrator error control.
        max_steps_per_tick: integrator steps (accepted + rejected) allowed between two control
            ticks; beyond them the run stops with status ``"integration_failed"`` and says so. A
            healthy balance run takes 1-10 per 1 ms tick; a budget bounds the wall time of a run
            that would creep on in tiny steps (a sweep's bad case). None (default):
            :func:`default_step_budget` of the tick, steps of 0.1 us on average (10 000 per 1 ms
            tick).
        integrator: ``"dormand_prince45"`` (explicit 5(4); on stiff foot contacts its steps
            are ~35 us) or ``"rosenbrock2"`` (ROS2, linearly implicit in the contact forces,
            second order: steps set by accuracy, not by the contact stiffness; it estimates the
            error of its embedded first-order solution, so it needs a tighter accuracy than
            Dormand-Prince for the same error, e.g. 1e-5 on a compliant-tendon muscle-driven
            run for sub-mm).
        fall_body, fall_height: stop with status "fell" when this body's origin is lower
            than ``fall_height`` [m] (e.g. "pelvis", 0.6).
        fall_contact_group, fall_contact_time: stop with status "fell" when this contact group
            (e.g. the support foot, "foot_r") has carried no load for ``fall_contact_time`` [s].
        loads: body loads applied throughout (e.g. ``PointTrackingSpringDamper``).
        external_loads: measured loads, (``read_external_loads(...)``, its data table).
        muscles: muscle-driven (all the model's muscles; the controller returns excitations)
            instead of torque-driven.
        activations0: muscle-driven: initial activations [muscles] (default: each muscle's
            default_activation); the fiber lengths start at equilibrium.
        rigid_tendon: muscle-driven: every muscle with an inextensible tendon (OpenSim's
            ignore_tendon_compliance; no fiber states), the force model static optimization
            with physiology assumes.
        activation_dynamics: muscle-driven: False makes every muscle's activation its
            excitation (ignore_activation_dynamics).

    Raises:
        ValueError: bad settings (control rate <= 0, sizes, unknown fall body).
    """
    if isinstance(contact, ContactSpec):
        contact = ContactSet(model, contact, support_surface or SupportSurface())
    elif support_surface is not None:
        raise ValueError("support_surface applies to a ContactSpec; a ContactSet already has one")
    q0 = np.array(model.default_q if q0 is None else q0, dtype=float)
    u0 = np.array(np.zeros(model.nu) if u0 is None else u0, dtype=float)
    s = ClosedLoopSettings()
    s.duration = float(duration)
    s.control_rate = float(control_rate)
    s.record_every = int(record_every)
    s.accuracy = float(accuracy)
    s.absolute_tolerance = float(absolute_tolerance)
    s.max_step = float(max_step)
    s.max_steps_per_tick = int(
        default_step_budget(control_rate) if max_steps_per_tick is None else max_steps_per_tick
    )
    s.integrator = integrator
    s.fall_body = fall_body
    s.fall_contact_group = fall_contact_group
    s.fall_contact_time = float(fall_contact_time)
    s.fall_height = float(fall_height)
    if muscles:
        sim = MuscleDrivenClosedLoop(
            model,
            contact,
            controller,
            rigid_tendon=rigid_tendon,
            activation_dynamics=activation_dynamics,
        )
        a0 = np.zeros(0) if activations0 is None else np.asarray(activations0, dtype=float)
        y0 = sim.initial_state(q0, u0, a0)
    elif activations0 is not None or rigid_tendon or not activation_dynamics:
        raise ValueError(
            "activations0, rigid_tendon and activation_dynamics apply to a muscle-driven run "
            "(muscles=True)"
        )
    else:
        sim = ClosedLoopSimulation(model, contact, controller)
    for load in loads:
        sim.add_load(load)
    if external_loads is not None:
        sim.add_external_loads(*external_loads)
    r = sim.run_from(y0, s) if muscles else sim.run(q0, u0, s)
    data = pd.DataFrame(np.asarray(r.values), columns=list(r.columns))
    return SimulationResult(
        status=r.status,
        message=r.message,
        end_time=r.end_time,
        data=data,
        final_q=np.asarray(r.final_q),
        final_u=np.asarray(r.final_u),
        steps=int(r.steps),
        evaluations=int(r.evaluations),
        final_state=np.asarray(r.final_state),
        state_names=list(sim.state_names),
    )
