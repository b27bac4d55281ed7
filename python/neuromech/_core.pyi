"""
neuromech C++ core: OpenSim model import, multibody kinematics and dynamics.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
muscle_curves: typing.Any  # submodule of curve functions (see neuromech._core.muscle_curves.__doc__)
__all__: list[str] = ['AllocatedController', 'AngularMomentumTask', 'BalanceController', 'BalanceControllerSettings', 'BodyLoad', 'BodySpec', 'BoundedQP', 'BoundedQPResult', 'ClosedLoopResult', 'ClosedLoopSettings', 'ClosedLoopSimulation', 'ComTask', 'ContactForceSpec', 'ContactHalfSpaceSpec', 'ContactSet', 'ContactSpec', 'ContactSphereSpec', 'ControlLinear', 'ControlSet', 'Controller', 'CoordinateSpec', 'DelayLine', 'EQUILIBRIUM_STATUS', 'Expression', 'ExternalForceSpec', 'ExternalLoads', 'ExternalLoadsSpec', 'FootSpheresPlacement', 'HuntCrossleyMaterial', 'HuntCrossleyParameters', 'InextensibleTendonForce', 'IntegratorSettings', 'InverseKinematicsReport', 'InverseKinematicsSolver', 'IpoptSOResult', 'IpoptSOStatus', 'JointPDController', 'JointSpec', 'MarkerSpec', 'MarkerTable', 'Model', 'ModelSpec', 'MuscleDrivenClosedLoop', 'MuscleDrivenModel', 'MuscleSet', 'NaturalCubicSpline', 'OrientationTask', 'PathSet', 'Pid', 'PidGains', 'PointTrackingSpringDamper', 'PostureTask', 'PrioritizedControl', 'QPStatus', 'RawElementSpec', 'SimulationError', 'SmoothSphereHalfSpaceParameters', 'SmoothingSpline', 'StaticOptimizationAllocation', 'StaticOptimizationIpopt', 'StaticOptimizationTrial', 'StationTask', 'SupportConsistentControl', 'SupportSurface', 'Task', 'TimeSeriesTable', 'TorqueAllocation', 'TrapezoidalTranslation', 'add_foot_contact_spheres', 'floating_base_dofs', 'muscle_curves', 'operational_space', 'orientation_error', 'psd_inverse', 'read_contact_spec', 'read_controls', 'read_controls_string', 'read_external_loads', 'read_osim', 'read_osim_string', 'read_storage', 'read_storage_string', 'read_trc', 'read_trc_string', 'uniform_report_times', 'write_storage', 'write_trc']
class NaturalCubicSpline:
    """
    Interpolating natural cubic spline of several columns.
    """
    def __call__(self, x: typing.SupportsFloat | typing.SupportsIndex, order: typing.SupportsInt | typing.SupportsIndex = 0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Values (order 0) or derivatives (1, 2) at x.
        """
    def __init__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
class Expression:
    """
    An arithmetic expression of named variables in the syntax of OpenSim's ExpressionBasedCoordinateForce (Lepton): + - * / ^, parentheses, sqrt exp log sin cos tan ... step delta abs min max. ValueError naming the character for bad syntax or unknown names.
    """
    def __call__(self, values: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> float:
        """
        The value at `values` (one per variable, in order).
        """
    def __init__(self, text: str, variables: collections.abc.Sequence[str], where: str = '') -> None:
        ...
    @property
    def text(self) -> str:
        ...
    @property
    def variables(self) -> list[str]:
        ...
class SmoothingSpline:
    """
    Woltring's GCV spline (Simbody SplineFitter) of several columns; error_variance 0 interpolates, < 0 chooses smoothing by GCV.
    """
    def __call__(self, x: typing.SupportsFloat | typing.SupportsIndex, order: typing.SupportsInt | typing.SupportsIndex = 0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Values or derivatives of every column at x.
        """
    def __init__(self, degree: typing.SupportsInt | typing.SupportsIndex, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], error_variance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class BodySpec:
    """
    A rigid body: mass [kg], mass center [m], central inertia [kg m^2].
    """
    name: str
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Ixx Iyy Izz Ixy Ixz Iyz about the mass center
        """
    @inertia.setter
    def inertia(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> None:
        ...
    @property
    def mass(self) -> float:
        ...
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass_center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @mass_center.setter
    def mass_center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class MarkerSpec:
    """
    A marker fixed on a body [m, body frame].
    """
    body: str
    name: str
    def __init__(self) -> None:
        ...
    @property
    def location(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @location.setter
    def location(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class CoordinateSpec:
    """
    A generalized coordinate (radians or meters).
    """
    clamped: bool
    locked: bool
    name: str
    rotational: bool
    @property
    def default_speed(self) -> float:
        ...
    @default_speed.setter
    def default_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def default_value(self) -> float:
        ...
    @default_value.setter
    def default_value(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_max(self) -> float:
        ...
    @range_max.setter
    def range_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_min(self) -> float:
        ...
    @range_min.setter
    def range_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class JointSpec:
    """
    A joint between a parent and a child frame.
    """
    @property
    def child_body(self) -> str:
        ...
    @property
    def coordinates(self) -> list[CoordinateSpec]:
        ...
    @coordinates.setter
    def coordinates(self, arg0: collections.abc.Sequence[CoordinateSpec]) -> None:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def parent_body(self) -> str:
        ...
    @property
    def type(self) -> str:
        ...
class RawElementSpec:
    """
    An element kept as XML for a later module.
    """
    @property
    def line(self) -> int:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def type(self) -> str:
        ...
    @property
    def xml(self) -> str:
        ...
class ModelSpec:
    """
    An editable model description (what an .osim file says).
    """
    name: str
    def __init__(self) -> None:
        ...
    def lock_coordinates(self, names: collections.abc.Sequence[str], values: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex] = []) -> ModelSpec:
        """
        Copy with the named coordinates frozen (at `values`, or their defaults).
        """
    def scaled(self, length: typing.SupportsFloat | typing.SupportsIndex = 1.0, mass: typing.SupportsFloat | typing.SupportsIndex = 1.0, body_length: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}, body_mass: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex] = {}) -> ModelSpec:
        """
        Copy scaled uniformly and/or per body in length and mass (inertia ~ m L^2).
        """
    @property
    def bodies(self) -> list[BodySpec]:
        ...
    @bodies.setter
    def bodies(self, arg0: collections.abc.Sequence[BodySpec]) -> None:
        ...
    @property
    def contact_geometry(self) -> list[RawElementSpec]:
        ...
    @property
    def forces(self) -> list[RawElementSpec]:
        ...
    @property
    def format_version(self) -> int:
        ...
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def joints(self) -> list[JointSpec]:
        ...
    @joints.setter
    def joints(self, arg0: collections.abc.Sequence[JointSpec]) -> None:
        ...
    @property
    def markers(self) -> list[MarkerSpec]:
        ...
    @markers.setter
    def markers(self, arg0: collections.abc.Sequence[MarkerSpec]) -> None:
        ...
    @property
    def source_file(self) -> str:
        ...
    @property
    def warnings(self) -> list[str]:
        ...
class Model:
    """
    An immutable multibody model built from a ModelSpec. State-taking methods are pure: each sets q (and u) and returns fresh arrays. Angles in radians.
    """
    def __init__(self, spec: ModelSpec) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def bias(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Coriolis/centrifugal/gyroscopic b(q,u) [nu].
        """
    def body_index(self, arg0: str) -> int:
        ...
    def body_mass(self, arg0: typing.Any) -> float:
        ...
    def body_mass_center(self, arg0: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def body_transform(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        4x4 homogeneous transform of the body frame in ground.
        """
    def center_of_mass(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        System mass center in ground [m].
        """
    def center_of_mass_jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        [3 x nu].
        """
    def center_of_mass_jdot_u(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def center_of_mass_velocity(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def coordinate_forces(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], names: collections.abc.Sequence[str] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        F_c(q, u) [nu]: the generalized forces [N m or N] of the model's passive coordinate forces (all, or the named ones) at q [rad or m] and u; IndexError for an unknown name.
        """
    def coordinate_index(self, arg0: str) -> int:
        ...
    def forward_dynamics(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body_forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        qdd = M^-1 (tau - b - g + J^T F_ext + F_c), O(n).
        """
    def frame_jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        [6 x nu]: angular rows then linear (body origin).
        """
    def gravity_force(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        g(q) with M qdd + b + g = tau [nu].
        """
    def inverse_dynamics(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body_forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        tau = M qdd + b + g - J^T F_ext - F_c, F_c the model's passive coordinate forces (coordinate_forces). body_forces: (num_bodies, 6) rows of torque and force in ground at each body origin.
        """
    def marker_index(self, arg0: str) -> int:
        ...
    def marker_positions(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        All marker positions in ground [num_markers x 3] m.
        """
    def mass_matrix(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        M(q) [nu x nu].
        """
    def minv_times(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        M(q)^-1 v in O(n).
        """
    def station_jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any, station: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        [3 x nu] with v = J u.
        """
    def station_jdot_u(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any, station: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Jdot u [m/s^2].
        """
    def station_position(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any, station: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def station_velocity(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], body: typing.Any, station: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def summary(self) -> str:
        ...
    @property
    def body_names(self) -> list[str]:
        ...
    @property
    def coordinate_force_names(self) -> list[str]:
        """
        Names of the model's passive coordinate forces (CoordinateLimitForce, then SpringGeneralizedForce, then ExpressionBasedCoordinateForce; disabled ones left out), which inverse and forward dynamics apply.
        """
    @property
    def coordinate_is_rotational(self) -> list[bool]:
        ...
    @property
    def coordinate_names(self) -> list[str]:
        ...
    @property
    def default_q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def default_u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def marker_names(self) -> list[str]:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def nq(self) -> int:
        ...
    @property
    def nu(self) -> int:
        ...
    @property
    def num_bodies(self) -> int:
        ...
    @property
    def range_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def range_min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def spec(self) -> ModelSpec:
        ...
    @property
    def total_mass(self) -> float:
        ...
class TimeSeriesTable:
    """
    Samples of named columns over time, as stored in .mot/.sto/.trc.
    """
    name: str
    def __init__(self) -> None:
        ...
    @property
    def data(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        [n x len(labels)]
        """
    @data.setter
    def data(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def in_degrees(self) -> int:
        """
        1 yes, 0 no, -1 unknown
        """
    @in_degrees.setter
    def in_degrees(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def labels(self) -> list[str]:
        ...
    @labels.setter
    def labels(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def metadata(self) -> dict[str, str]:
        ...
    @metadata.setter
    def metadata(self, arg0: collections.abc.Mapping[str, str]) -> None:
        ...
    @property
    def source_file(self) -> str:
        ...
    @property
    def time(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [n] seconds
        """
    @time.setter
    def time(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def warnings(self) -> list[str]:
        ...
class MarkerTable:
    """
    Marker trajectories in meters (NaN where missing).
    """
    table: TimeSeriesTable
    def __init__(self) -> None:
        ...
    @property
    def data_rate(self) -> float:
        ...
    @data_rate.setter
    def data_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def file_units(self) -> str:
        ...
    @property
    def frame_numbers(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        ...
    @frame_numbers.setter
    def frame_numbers(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.int32, "[m, 1]"]) -> None:
        ...
    @property
    def markers(self) -> list[str]:
        ...
    @markers.setter
    def markers(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
class ExternalForceSpec:
    """
    One ExternalForce of an ExternalLoads file.
    """
    @property
    def applied_to_body(self) -> str:
        ...
    @property
    def disabled(self) -> bool:
        ...
    @property
    def force_expressed_in(self) -> str:
        ...
    @property
    def force_identifier(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def point_expressed_in(self) -> str:
        ...
    @property
    def point_identifier(self) -> str:
        ...
    @property
    def torque_identifier(self) -> str:
        ...
class ExternalLoadsSpec:
    """
    An OpenSim ExternalLoads .xml.
    """
    @property
    def data_file(self) -> str:
        ...
    @property
    def forces(self) -> list[ExternalForceSpec]:
        ...
    @property
    def lowpass_cutoff_for_load_kinematics(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def resolved_data_file(self) -> str:
        ...
    @property
    def source_file(self) -> str:
        ...
class ExternalLoads:
    """
    Measured loads resolved against a model: body forces at any time, from natural cubic splines through the data (as OpenSim's GCVSpline).
    """
    def __init__(self, model: Model, spec: ExternalLoadsSpec, data: TimeSeriesTable) -> None:
        ...
    def body_forces(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        """
        (num_bodies, 6) rows (torque, force) in ground at each body origin, at time t [s] and pose q; pass to Model.inverse_dynamics(..., body_forces=...).
        """
    @property
    def num_forces(self) -> int:
        ...
class HuntCrossleyMaterial:
    """
    Surface material of a Hunt-Crossley contact (SI units).
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, stiffness: typing.SupportsFloat | typing.SupportsIndex, dissipation: typing.SupportsFloat | typing.SupportsIndex = 0.0, static_friction: typing.SupportsFloat | typing.SupportsIndex = 0.0, dynamic_friction: typing.SupportsFloat | typing.SupportsIndex = 0.0, viscous_friction: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def dissipation(self) -> float:
        ...
    @dissipation.setter
    def dissipation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dynamic_friction(self) -> float:
        ...
    @dynamic_friction.setter
    def dynamic_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_friction(self) -> float:
        ...
    @static_friction.setter
    def static_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness(self) -> float:
        ...
    @stiffness.setter
    def stiffness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def viscous_friction(self) -> float:
        ...
    @viscous_friction.setter
    def viscous_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class HuntCrossleyParameters:
    """
    Materials of the sphere and the half-space, transition velocity [m/s].
    """
    half_space: HuntCrossleyMaterial
    sphere: HuntCrossleyMaterial
    def __init__(self) -> None:
        ...
    @property
    def transition_velocity(self) -> float:
        ...
    @transition_velocity.setter
    def transition_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SmoothSphereHalfSpaceParameters:
    """
    OpenSim SmoothSphereHalfSpaceForce parameters (its defaults).
    """
    def __init__(self) -> None:
        ...
    @property
    def derivative_smoothing(self) -> float:
        ...
    @derivative_smoothing.setter
    def derivative_smoothing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dissipation(self) -> float:
        ...
    @dissipation.setter
    def dissipation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dynamic_friction(self) -> float:
        ...
    @dynamic_friction.setter
    def dynamic_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hertz_smoothing(self) -> float:
        ...
    @hertz_smoothing.setter
    def hertz_smoothing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hunt_crossley_smoothing(self) -> float:
        ...
    @hunt_crossley_smoothing.setter
    def hunt_crossley_smoothing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_friction(self) -> float:
        ...
    @static_friction.setter
    def static_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness(self) -> float:
        ...
    @stiffness.setter
    def stiffness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def transition_velocity(self) -> float:
        ...
    @transition_velocity.setter
    def transition_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def viscous_friction(self) -> float:
        ...
    @viscous_friction.setter
    def viscous_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ContactSphereSpec:
    """
    A contact sphere fixed to a body.
    """
    body: str
    name: str
    def __init__(self, name: str, body: str, location: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def location(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @location.setter
    def location(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ContactHalfSpaceSpec:
    """
    A contact half-space: x > 0 of a frame on a body (outward normal -x).
    """
    body: str
    name: str
    on_support_surface: bool
    def __init__(self, name: str, body: str = 'ground', location: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., on_support_surface: bool = False) -> None:
        """
        Default orientation (0, 0, -pi/2) makes the ground plane y = 0 with normal +y.
        """
    @property
    def location(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @location.setter
    def location(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def orientation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @orientation.setter
    def orientation(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class ContactForceSpec:
    """
    A sphere-half-space force element.
    """
    group: str
    half_space: str
    hunt_crossley: HuntCrossleyParameters
    name: str
    smooth: SmoothSphereHalfSpaceParameters
    sphere: str
    def __init__(self, name: str, model: str = 'HuntCrossleyForce', sphere: str = '', half_space: str = '', group: str = '') -> None:
        ...
    @property
    def model(self) -> str:
        ...
class ContactSpec:
    """
    Contact spheres, half-spaces and force elements of a model.
    """
    def __init__(self) -> None:
        ...
    @property
    def forces(self) -> list[ContactForceSpec]:
        ...
    @forces.setter
    def forces(self, arg0: collections.abc.Sequence[ContactForceSpec]) -> None:
        ...
    @property
    def half_spaces(self) -> list[ContactHalfSpaceSpec]:
        ...
    @half_spaces.setter
    def half_spaces(self, arg0: collections.abc.Sequence[ContactHalfSpaceSpec]) -> None:
        ...
    @property
    def spheres(self) -> list[ContactSphereSpec]:
        ...
    @spheres.setter
    def spheres(self, arg0: collections.abc.Sequence[ContactSphereSpec]) -> None:
        ...
class FootSpheresPlacement:
    """
    Where five contact spheres go under a foot.
    """
    calcaneus: str
    right: bool
    toes: str
    def __init__(self) -> None:
        ...
    @property
    def foot_length(self) -> float:
        ...
    @foot_length.setter
    def foot_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_width(self) -> float:
        ...
    @foot_width.setter
    def foot_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heel_offset(self) -> float:
        ...
    @heel_offset.setter
    def heel_offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_height(self) -> float:
        ...
    @sole_height.setter
    def sole_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def toes_origin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @toes_origin.setter
    def toes_origin(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class TrapezoidalTranslation:
    """
    Point-to-point translation with a trapezoidal velocity profile.
    """
    def __init__(self, distance: typing.SupportsFloat | typing.SupportsIndex = 0.0, peak_speed: typing.SupportsFloat | typing.SupportsIndex = 0.4, acceleration: typing.SupportsFloat | typing.SupportsIndex = 5.0, direction: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., onset_time: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def acceleration(self) -> float:
        ...
    @acceleration.setter
    def acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @direction.setter
    def direction(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def distance(self) -> float:
        ...
    @distance.setter
    def distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def onset_time(self) -> float:
        ...
    @onset_time.setter
    def onset_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def peak_speed(self) -> float:
        ...
    @peak_speed.setter
    def peak_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SupportSurface:
    """
    A support surface translating on a prescribed trajectory.
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, motion: TrapezoidalTranslation) -> None:
        ...
    def kinematics(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (position, velocity, acceleration) in ground at time t [s].
        """
    @property
    def end_time(self) -> float:
        ...
    @property
    def reached_speed(self) -> float:
        ...
class ContactSet:
    """
    A ContactSpec resolved against a Model.
    """
    def __init__(self, model: Model, spec: ContactSpec, support_surface: SupportSurface = ...) -> None:
        ...
    def compute(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        Contact outputs at (q, u, t): body_forces (num_bodies, 6) rows (torque about the body origin; force) in ground; per element force on the sphere, point, depth, potential_energy; per group force, moment about the ground origin and center of pressure.
        """
    def sphere_body(self, force: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @property
    def force_names(self) -> list[str]:
        ...
    @property
    def group_names(self) -> list[str]:
        ...
    @property
    def num_forces(self) -> int:
        ...
class PathSet:
    """
    The muscle-tendon paths of a model (every force element with a GeometryPath), resolved for fast lengths, speeds and moment arms.
    """
    def __init__(self, model: Model) -> None:
        ...
    def __len__(self) -> int:
        ...
    def active_points(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], index: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Ground positions of the active points.
        """
    def lengths(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Path lengths [m].
        """
    def moment_arms(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Moment arms R = -dl/du [paths x nu].
        """
    def speeds(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Lengthening speeds [m/s].
        """
    @property
    def names(self) -> list[str]:
        ...
class InverseKinematicsReport:
    """
    What one IK frame solve did.
    """
    @property
    def converged(self) -> bool:
        ...
    @property
    def cost(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def markers_used(self) -> int:
        ...
    @property
    def max_error_marker(self) -> int:
        ...
    @property
    def max_marker_error(self) -> float:
        ...
    @property
    def rms_marker_error(self) -> float:
        ...
class InverseKinematicsSolver:
    """
    Weighted least-squares marker and coordinate-task fit, one frame at a time (Levenberg-Marquardt, analytic Jacobians).
    """
    def __init__(self, model: Model, markers: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], marker_weights: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], coordinates: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], coordinate_weights: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], max_iterations: typing.SupportsInt | typing.SupportsIndex = 200) -> None:
        ...
    def solve(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], targets: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], coordinate_targets: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], InverseKinematicsReport, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        Returns (q, report, per-marker errors [m]). targets: (markers, 3) in ground [m], NaN rows for missing markers.
        """
class QPStatus:
    """
    Members:
    
      optimal
    
      infeasible
    
      iteration_limit
    """
    __members__: typing.ClassVar[dict[str, QPStatus]]
    infeasible: typing.ClassVar[QPStatus]
    iteration_limit: typing.ClassVar[QPStatus]
    optimal: typing.ClassVar[QPStatus]
    @typing.overload
    def __eq__(self, other: QPStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: QPStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class BoundedQPResult:
    """
    Outcome of a BoundedQP solve.
    """
    @property
    def cost(self) -> float:
        ...
    @property
    def equality_residual(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def phase1_iterations(self) -> int:
        ...
    @property
    def status(self) -> QPStatus:
        ...
    @property
    def unmet_rows(self) -> list[int]:
        ...
class BoundedQP:
    """
    min 1/2 sum w x^2 s.t. A x = b, lo <= x <= hi (static optimization); warm started from the previous solve's multipliers.
    """
    def __init__(self, m: typing.SupportsInt | typing.SupportsIndex, n: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def solve(self, A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], w: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], lo: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], hi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], max_iterations: typing.SupportsInt | typing.SupportsIndex = 500) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], BoundedQPResult]:
        """
        Returns (x, result).
        """
    @property
    def bound_multipliers(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def multipliers(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class MuscleSet:
    """
    The Hill-type muscles of a model (Thelen2003Muscle, Millard2012EquilibriumMuscle,
    DeGrooteFregly2016Muscle), read from the .osim with OpenSim 4.6's defaults and compiled once.
    
    Inputs of the batched methods are per muscle, in ``names`` order: 1-D arrays (one value per
    muscle) or 2-D arrays (poses x muscles); outputs have the same shape. SI units: lengths [m],
    speeds [m/s] (positive lengthening), forces [N], angles [rad]; activations and excitations are
    dimensionless. MTU lengths and speeds are the path's (e.g. ``PathSet(model).lengths(model, q)``,
    matched by name).
    
    Raises ValueError naming the file, line and muscle for unusable parameters (e.g. a negative
    optimal fiber length) or an unsupported muscle class.
    """
    @typing.overload
    def __init__(self, model: Model) -> None:
        """
        Reads the muscles of a built Model.
        """
    @typing.overload
    def __init__(self, spec: ModelSpec) -> None:
        """
        Reads the muscles of a ModelSpec.
        """
    def __len__(self) -> int:
        ...
    def activation_derivative(self, excitations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], activations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        da/dt [1/s] at excitations u and activations a (same shape as the inputs).
        
        Thelen2003Muscle and Millard2012EquilibriumMuscle: first-order dynamics with activation-
        dependent time constants (Thelen 2003), activation clamped to [minimum_activation, 1];
        DeGrooteFregly2016Muscle: tanh-smoothed switch (De Groote et al. 2016). 0 for a muscle that
        ignores activation dynamics.
        """
    def equilibrium(self, lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speeds: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], activations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], millard_solve_for_velocity: bool = False) -> dict:
        """
        Fiber-tendon equilibrium at given activations, MTU lengths and lengthening speeds.
        
        OpenSim semantics (Model.equilibrateMuscles, then realizing the state to Dynamics):
        Thelen2003Muscle solves with the MTU speed shared between fiber and tendon by stiffness;
        Millard2012EquilibriumMuscle solves statically (zero fiber velocity; OpenSim 4.6 does so even
        for computeFiberEquilibrium(s, True)), then its fiber velocity follows from the damped force
        balance (``millard_solve_for_velocity=True``: the stiffness-shared velocity branch OpenSim never
        reaches; not OpenSim's numbers);
        DeGrooteFregly2016Muscle bisects the normalized tendon force with zero tendon velocity. Rigid
        tendons need no solve. Activations are clamped as each model does (Thelen and Millard to
        [minimum_activation, 1]).
        
        Returns a dict of arrays shaped like the inputs: ``fiber_length``, ``pennation_angle``,
        ``fiber_velocity``, ``active_fiber_force``, ``passive_fiber_force`` (elastic + damping),
        ``fiber_damping_force``, ``fiber_force``, ``tendon_force``, ``tendon_length``,
        ``tendon_velocity``, the normalized quantities and curve multipliers, ``activation`` (as used),
        ``fiber_clamped``, ``fiber_state`` (the state variable: fiber length [m], or normalized tendon
        force for De Groote; NaN for a rigid tendon), ``status`` (0 converged, 1 fiber at its lower
        bound, 2 rigid tendon, 3 failed: NaN values), ``iterations``, ``residual`` [N] and ``failures``
        (a list of (pose, muscle, message)).
        """
    def index(self, name: str) -> int:
        """
        Index of a muscle; IndexError if absent.
        """
    def minimum_fiber_length(self, muscle: typing.Any) -> float:
        """
        Smallest fiber length the model allows [m].
        """
    def parameters(self, muscle: typing.Any) -> dict:
        """
        The parameters in use (OpenSim property names) of a muscle given by name or index.
        """
    def state(self, lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speeds: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], activations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fiber_states: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
        """
        The muscles at given fiber states (fiber length [m] for Thelen and Millard,
        normalized tendon force for De Groote; ignored for rigid tendons), as OpenSim reports a state
        realized to Dynamics. The fiber velocity is the model's state derivative. Same keys as
        ``equilibrium`` without the solver fields. ValueError when a model cannot evaluate a state.
        """
    @property
    def names(self) -> list[str]:
        """
        Muscle names, in file order.
        """
    @property
    def types(self) -> list[str]:
        """
        OpenSim class of each muscle.
        """
class SimulationError(RuntimeError):
    """
    The integration failed or blew up: .time [s], .index (state component or -1), .quantity (its name).
    """
class IntegratorSettings:
    """
    Accuracy and limits of the Dormand-Prince 5(4) integration.
    """
    def __init__(self) -> None:
        ...
    @property
    def absolute_tolerance(self) -> float:
        ...
    @absolute_tolerance.setter
    def absolute_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def accuracy(self) -> float:
        """
        relative tolerance per component
        """
    @accuracy.setter
    def accuracy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def blowup_threshold(self) -> float:
        """
        |x_i| above this is a blow-up
        """
    @blowup_threshold.setter
    def blowup_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_step(self) -> float:
        """
        [s]
        """
    @initial_step.setter
    def initial_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_step(self) -> float:
        """
        [s]
        """
    @max_step.setter
    def max_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_steps(self) -> int:
        """
        accepted + rejected steps
        """
    @max_steps.setter
    def max_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_step(self) -> float:
        """
        [s]
        """
    @min_step.setter
    def min_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ControlLinear:
    """
    One OpenSim ControlLinear (value nodes of one control).
    """
    extrapolate: bool
    is_model_control: bool
    name: str
    use_steps: bool
    def __init__(self) -> None:
        ...
    def value(self, t: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The value at t [s] as OpenSim's ControlLinear::getControlValue.
        """
    @property
    def default_max(self) -> float:
        ...
    @default_max.setter
    def default_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def default_min(self) -> float:
        ...
    @default_min.setter
    def default_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line(self) -> int:
        ...
    @property
    def times(self) -> list[float]:
        """
        node times [s]
        """
    @times.setter
    def times(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def values(self) -> list[float]:
        """
        node values
        """
    @values.setter
    def values(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class ControlSet:
    """
    An OpenSim ControlSet (controls .xml).
    """
    name: str
    source_file: str
    def __init__(self) -> None:
        ...
    @property
    def controls(self) -> list[ControlLinear]:
        ...
    @controls.setter
    def controls(self, arg0: collections.abc.Sequence[ControlLinear]) -> None:
        ...
class MuscleDrivenModel:
    """
    A model with its muscles compiled for forward dynamics. State x = (q, u, activations, fiber states); controls = one excitation per muscle.
    """
    def __init__(self, model: Model, rigid_tendon: bool = False, activation_dynamics: bool = True) -> None:
        """
        rigid_tendon: every muscle with an inextensible tendon (ignore_tendon_compliance); activation_dynamics=False: activation = excitation (ignore_activation_dynamics; for Thelen2003Muscle an extension: OpenSim rejects it). Defaults: as the model file says.
        """
    def activation_index(self, muscle: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Index in x of the muscle's activation, or -1.
        """
    def activations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Activations the muscles used at the last derivative().
        """
    def compute_muscles(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], excitations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The muscles at x (lengths, moment arms, states, tendon forces; no multibody dynamics); returns the tendon forces [N] and leaves the rest for lengths(), moment_arms(), ...
        """
    def default_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def derivative(self, t: typing.SupportsFloat | typing.SupportsIndex, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], excitations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        xdot = f(t, x, e) [num_states]; leaves the muscles' quantities for lengths(), tensions(), ...
        """
    def equilibrate(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], excitations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        x with its fiber states at the fiber-tendon equilibrium (OpenSim's equilibrateMuscles).
        """
    def fiber_state_index(self, muscle: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Index in x of the muscle's fiber state, or -1 (rigid tendon).
        """
    def initial_state(self, table: TimeSeriesTable, t0: typing.SupportsFloat | typing.SupportsIndex = 0.0, allow_missing: bool = False) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], list[str]]:
        """
        (x0, defaulted state names) from an OpenSim states table, as ForwardTool.
        """
    def lengths(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        MTU lengths [m] at the last derivative().
        """
    def moment_arms(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Moment arms R [muscles x nu] at the last derivative().
        """
    def muscle_generalized_forces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        R^T F_T [nu] at the last derivative().
        """
    def simulate(self, controls: typing.Any, t0: typing.SupportsFloat | typing.SupportsIndex, x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], report_times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], settings: IntegratorSettings = ...) -> tuple[TimeSeriesTable, dict]:
        """
        Integrates from (t0, x0) driven by a ControlSet or a callable e(t); returns (TimeSeriesTable of the states at report_times, integrator stats). Raises SimulationError on failure.
        """
    def speeds(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        MTU lengthening speeds [m/s] at the last derivative().
        """
    def tensions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Tendon forces [N] at the last derivative().
        """
    def uncontrolled_muscles(self, controls: ControlSet) -> list[str]:
        """
        Muscles no control of the set drives (checks the names).
        """
    @property
    def legacy_state_names(self) -> list[str]:
        """
        OpenSim 3.x state names in x order.
        """
    @property
    def muscle_names(self) -> list[str]:
        ...
    @property
    def nq(self) -> int:
        ...
    @property
    def nu(self) -> int:
        ...
    @property
    def num_muscles(self) -> int:
        ...
    @property
    def num_states(self) -> int:
        ...
    @property
    def state_names(self) -> list[str]:
        """
        OpenSim 4.x state names in x order.
        """
class Controller:
    """
    A controller in the closed loop. Subclass it in Python and define compute(self, t, q, u) returning joint torques [nu], or (torques [nu], excitations [muscles]) in a muscle-driven simulation (held until the next control tick); name(self) optional.
    """
    def __init__(self) -> None:
        ...
    def name(self) -> str:
        ...
class JointPDController(Controller):
    """
    tau = kp (q_ref - q) - kd u per coordinate (zero gains: unactuated).
    """
    def __init__(self, q_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], kp: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], kd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], name: str = 'joint_pd') -> None:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def q_ref(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class DelayLine:
    """
    Delays a vector signal by exactly N control periods.
    """
    @staticmethod
    def from_duration(size: typing.SupportsInt | typing.SupportsIndex, delay: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex, initial: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> DelayLine:
        """
        A delay of `delay` s at `rate` Hz (must be a whole number of periods).
        """
    def __init__(self, size: typing.SupportsInt | typing.SupportsIndex, delay_samples: typing.SupportsInt | typing.SupportsIndex, initial: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> None:
        ...
    def push(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Puts in this period's sample; returns the one from N periods before.
        """
    def reset(self, initial: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> None:
        ...
    @property
    def delay_samples(self) -> int:
        ...
    @property
    def size(self) -> int:
        ...
class ClosedLoopSettings:
    """
    Settings of a closed-loop run.
    """
    fall_body: str
    def __init__(self) -> None:
        ...
    @property
    def absolute_tolerance(self) -> float:
        ...
    @absolute_tolerance.setter
    def absolute_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def accuracy(self) -> float:
        ...
    @accuracy.setter
    def accuracy(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def control_rate(self) -> float:
        ...
    @control_rate.setter
    def control_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        ...
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fall_contact_group(self) -> str:
        """
        stop with 'fell' when this contact group carries no load for fall_contact_time s; '' disables
        """
    @fall_contact_group.setter
    def fall_contact_group(self, arg0: str) -> None:
        ...
    @property
    def fall_contact_time(self) -> float:
        ...
    @fall_contact_time.setter
    def fall_contact_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fall_height(self) -> float:
        ...
    @fall_height.setter
    def fall_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def integrator(self) -> str:
        """
        'dormand_prince45' (explicit, error-controlled) or 'rosenbrock2' (linearly implicit in the contact forces: steps not limited by contact stiffness)
        """
    @integrator.setter
    def integrator(self, arg1: str) -> None:
        ...
    @property
    def max_step(self) -> float:
        ...
    @max_step.setter
    def max_step(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_steps_per_tick(self) -> int:
        """
        integrator steps (accepted + rejected) allowed per control tick; beyond them the run ends with status integration_failed
        """
    @max_steps_per_tick.setter
    def max_steps_per_tick(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def record_every(self) -> int:
        ...
    @record_every.setter
    def record_every(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ClosedLoopResult:
    """
    Recorded columns and how the run ended.
    """
    @property
    def columns(self) -> list[str]:
        ...
    @property
    def end_time(self) -> float:
        ...
    @property
    def evaluations(self) -> int:
        ...
    @property
    def final_q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def final_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        the whole system state at end_time
        """
    @property
    def final_u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def rejected(self) -> int:
        ...
    @property
    def status(self) -> str:
        ...
    @property
    def steps(self) -> int:
        ...
    @property
    def values(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class BodyLoad:
    """
    A load applied to bodies during simulation.
    """
    def name(self) -> str:
        ...
class PointTrackingSpringDamper(BodyLoad):
    """
    F = k (r(t) - p) + c (r'(t) - v_p) on a body point p, r(t) a cubic spline through samples.
    """
    def __init__(self, model: Model, name: str, body: str, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], stiffness: typing.SupportsFloat | typing.SupportsIndex, damping: typing.SupportsFloat | typing.SupportsIndex, times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    def reference(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (position, velocity) of the reference at time t.
        """
class ClosedLoopSimulation:
    """
    Forward simulation with contact and a controller at a fixed rate.
    """
    def __init__(self, model: Model, contact: ContactSet = None, controller: Controller = None) -> None:
        ...
    def add_external_loads(self, spec: ExternalLoadsSpec, data: TimeSeriesTable) -> None:
        """
        Applies measured ExternalLoads (force plates) during the run.
        """
    def add_load(self, load: BodyLoad) -> None:
        """
        Adds a BodyLoad applied at every evaluation.
        """
    def run(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], settings: ClosedLoopSettings) -> ClosedLoopResult:
        """
        Runs from (q0, u0) at t = 0; returns a ClosedLoopResult (status, columns, values).
        """
    def run_from(self, y0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], settings: ClosedLoopSettings) -> ClosedLoopResult:
        """
        Runs from the whole system state y0 [state_size] at t = 0.
        """
    @property
    def excitation_names(self) -> list[str]:
        ...
    @property
    def state_names(self) -> list[str]:
        ...
    @property
    def state_size(self) -> int:
        ...
class MuscleDrivenClosedLoop(ClosedLoopSimulation):
    """
    The closed loop on the model's muscles: the controller's excitations drive activation dynamics and fiber states (state [q, u, activations, fiber lengths]); its torques are added (reserves); contact and loads as ClosedLoopSimulation.
    """
    def __init__(self, model: Model, contact: ContactSet = None, controller: Controller = None, rigid_tendon: bool = False, activation_dynamics: bool = True) -> None:
        """
        rigid_tendon: every muscle with an inextensible tendon (no fiber state; OpenSim's ignore_tendon_compliance); activation_dynamics=False: every muscle's activation is its excitation (ignore_activation_dynamics). Defaults: as the model file says.
        """
    def initial_state(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], activations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The state at (q0, u0) with these activations (empty: default_activation) and the fibers at equilibrium.
        """
    @property
    def locked_coordinates(self) -> list[int]:
        ...
    @property
    def muscle_names(self) -> list[str]:
        ...
class InextensibleTendonForce:
    """
    Muscle force per unit activation [N] as OpenSim 4.6's StaticOptimization computes it with
    use_muscle_physiology = true (calcInextensibleTendonActiveFiberForce(s, 1)): the active fiber
    force at full activation with a rigid tendon, from the MTU length and lengthening speed (force-
    length and force-velocity; Thelen2003Muscle and Millard2012EquilibriumMuscle along the tendon,
    DeGrooteFregly2016Muscle along the fiber, as OpenSim). No passive fiber force enters (OpenSim
    overrides the muscles' actuation with a * this force).
    """
    def __init__(self, muscles: MuscleSet) -> None:
        """
        Compiles the muscles of a MuscleSet (same order).
        """
    def __len__(self) -> int:
        ...
    def calc(self, lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], speeds: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Force per unit activation [N] per muscle at MTU lengths [m] and lengthening speeds [m/s].
        """
class IpoptSOStatus:
    """
    Members:
    
      optimal
    
      infeasible
    
      failed
    """
    __members__: typing.ClassVar[dict[str, IpoptSOStatus]]
    failed: typing.ClassVar[IpoptSOStatus]
    infeasible: typing.ClassVar[IpoptSOStatus]
    optimal: typing.ClassVar[IpoptSOStatus]
    @typing.overload
    def __eq__(self, other: IpoptSOStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: IpoptSOStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class IpoptSOResult:
    """
    Outcome of a StaticOptimizationIpopt solve.
    """
    @property
    def cost(self) -> float:
        ...
    @property
    def equality_residual(self) -> float:
        ...
    @property
    def ipopt_status(self) -> int:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def status(self) -> IpoptSOStatus:
        ...
class StaticOptimizationIpopt:
    """
    min sum w |x|^p s.t. A x = b, lo <= x <= hi, by Ipopt (exact derivatives; limited-memory Hessian for p < 2).
    """
    def __init__(self, m: typing.SupportsInt | typing.SupportsIndex, n: typing.SupportsInt | typing.SupportsIndex, exponent: typing.SupportsFloat | typing.SupportsIndex = 2.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-12, constraint_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10, max_iterations: typing.SupportsInt | typing.SupportsIndex = 1000) -> None:
        ...
    def solve(self, A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], w: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], lo: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], hi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], IpoptSOResult]:
        """
        Returns (x, result); x0 is the starting point.
        """
class StaticOptimizationTrial:
    """
    Static optimization of a whole trial in C++ (exponent 2, BoundedQP warm started frame to frame):
    per frame inverse dynamics with external loads, moment arms, muscle force per unit activation
    (maximum isometric force, or OpenSim's rigid-tendon active force with physiology) and the
    actuators' generalized forces; allocation-free per frame. Used by
    neuromech.tools.run_static_optimization.
    """
    def __init__(self, model: typing.Any, paths: typing.Any, path_rows: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], max_isometric_forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], muscles: typing.Any, muscle_indices: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], actuators: list, lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        muscles: a MuscleSet for physiology (muscle_indices: its index of each SO muscle) or None; actuators: dicts with kind, optimal_force, coordinate (u index), body, body_b (body indices, -1 none), point, direction, point_is_global, force_is_global.
        """
    def solve(self, times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], qdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], external_loads: typing.Any = None) -> dict:
        """
        Solves every frame (rows of q [F x nq], u, qdd [F x nu] at times [F]). Returns a dict: x and forces [F x n], status (0 optimal, 1 infeasible, 2 iteration limit), iterations, torque_residual, kkt_error [F], failed {frame: (A, tau)}, seconds (C++ wall time of the frame loop, external loads included) and frame_seconds [F] (each frame's solve).
        """
class Task:
    """
    A control task: position x, velocity J u, Jacobian J [m x nu], bias acceleration Jdot u (Khatib 1987 operational space).
    """
    def update(self, model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Refreshes x, xdot, J and Jdot u at (q, u) [rad, m; rad/s, m/s].
        """
    @property
    def dim(self) -> int:
        ...
    @property
    def jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def jdot_u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class ComTask(Task):
    """
    Whole-body mass center in ground [m].
    """
    def __init__(self, model: Model) -> None:
        ...
class AngularMomentumTask(Task):
    """
    Whole-body angular momentum about the mass centre in ground [kg m^2/s] (Orin, Goswami & Lee 2013): velocity = L = J u, jdot_u = dL/dt at udot = 0 [N m], position = L too.
    """
    def __init__(self, model: Model) -> None:
        ...
    @property
    def center_of_mass(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        mass centre c [m] at the last update
        """
    @property
    def linear_momentum(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        P = m cdot [kg m/s] at the last update
        """
class StationTask(Task):
    """
    A point fixed on a body (body frame [m]); position in ground [m].
    """
    def __init__(self, model: Model, body: typing.Any, station: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def body(self) -> int:
        ...
    @property
    def station(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class OrientationTask(Task):
    """
    A body frame's orientation: x = rotation vector of R_GB [rad], velocity = angular velocity in ground [rad/s].
    """
    def __init__(self, model: Model, body: typing.Any) -> None:
        ...
    @property
    def body(self) -> int:
        ...
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
class PostureTask(Task):
    """
    A subset of the coordinates q [rad, m].
    """
    def __init__(self, model: Model, coordinates: collections.abc.Sequence[typing.Any]) -> None:
        ...
    @property
    def coordinates(self) -> list[int]:
        ...
class PrioritizedControl:
    """
    Prioritized operational-space control with every DoF actuated (Sentis & Khatib 2005); tasks[0] is the highest priority by default.
    """
    def __init__(self, model: Model, tasks: collections.abc.Sequence[Task], tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def compute(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], xdd: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Generalized forces [nu] that give the desired task accelerations in priority order.
        """
    @property
    def accelerations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def priority_order(self) -> list[int]:
        """
        Task indices from the highest priority down.
        """
    @priority_order.setter
    def priority_order(self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def recursion(self) -> dict:
        """
        Per task: projected Jacobians, inertias, forces, ranks.
        """
    @property
    def torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class SupportConsistentControl:
    """
    Support-consistent prioritized whole-body control (Sentis 2007; Sentis, Park & Khatib 2010): contact points held still, unactuated floating base.
    """
    def __init__(self, model: Model, contacts: collections.abc.Sequence[tuple[typing.Any, typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]]], tasks: collections.abc.Sequence[Task], unactuated: collections.abc.Sequence[typing.Any] | None = None, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        contacts: (body, station [m, body frame]) pairs; unactuated: coordinate names or indices (default: the floating base).
        """
    def compute(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], xdd: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Generalized forces [nu], zero on the unactuated DoF.
        """
    def limit_support(self, weights: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], friction: typing.SupportsFloat | typing.SupportsIndex = 0.6, min_load: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
        """
        After compute: the support-consistent solution within the contact points' friction pyramids (|F_x| + |F_z| <= friction F_y, F_y >= min_load [N], ground y up), the smallest change of the accelerations by the tasks' errors weighted by `weights` (one per task). Returns limited (False: the solution already was), torque [nu], contact_forces [3 per point], accelerations [nu], task_cost, status (0 optimal). All contact points must be active.
        """
    def set_contact_active(self, active: collections.abc.Sequence[bool]) -> None:
        """
        Which contact points are in contact (one flag per point).
        """
    def support_jacobian(self, task: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def accelerations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def actuated(self) -> list[int]:
        ...
    @property
    def contact_forces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Forces on the contact points [N, ground], 3 per point.
        """
    @property
    def contact_jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def contact_nullspace(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def priority_order(self) -> list[int]:
        ...
    @priority_order.setter
    def priority_order(self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def recursion(self) -> dict:
        ...
    @property
    def torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class PidGains:
    """
    One PID gain set (control/pid.hpp).
    """
    def __init__(self, kp: typing.SupportsFloat | typing.SupportsIndex = 0.0, ki: typing.SupportsFloat | typing.SupportsIndex = 0.0, kd: typing.SupportsFloat | typing.SupportsIndex = 0.0, integral_limit: typing.SupportsFloat | typing.SupportsIndex = ...) -> None:
        ...
    @property
    def integral_limit(self) -> float:
        """
        [unit s]
        """
    @integral_limit.setter
    def integral_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        [1/s]
        """
    @kd.setter
    def kd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ki(self) -> float:
        """
        [1/s^3]
        """
    @ki.setter
    def ki(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        [1/s^2]
        """
    @kp.setter
    def kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Pid:
    """
    Vector PID with derivative on the measurement: a = kp e + ki I + kd (rdot - xdot).
    """
    def __init__(self, size: typing.SupportsInt | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, gains: PidGains) -> None:
        ...
    def reset(self) -> None:
        ...
    def step(self, r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], rdot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], xdot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Output, then integrates the error.
        """
    @property
    def integral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class BalanceControllerSettings:
    """
    Settings of BalanceController (indices, SI units).
    """
    com_follows_support: bool
    gains: PidGains
    def __init__(self) -> None:
        ...
    @property
    def capture_point_cop_margin(self) -> float:
        """
        [m] the law's CoP kept this far inside the support points' box at the heel (-x)
        """
    @capture_point_cop_margin.setter
    def capture_point_cop_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def capture_point_gain(self) -> float:
        """
        > 0: the horizontal CoM follows the capture-point law of this gain
        """
    @capture_point_gain.setter
    def capture_point_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def capture_point_lateral(self) -> bool:
        """
        the law also along ground z
        """
    @capture_point_lateral.setter
    def capture_point_lateral(self, arg0: bool) -> None:
        ...
    @property
    def capture_point_lateral_margin(self) -> float:
        """
        [m] the law's CoP margin on both sides across the foot (z)
        """
    @capture_point_lateral_margin.setter
    def capture_point_lateral_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def capture_point_toe_margin(self) -> float:
        """
        [m] the law's CoP margin at the toes (the box's +x side)
        """
    @capture_point_toe_margin.setter
    def capture_point_toe_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def com_follow_time(self) -> float:
        """
        [s] time constant of the CoM target following the support (0: at once)
        """
    @com_follow_time.setter
    def com_follow_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def com_reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @com_reference.setter
    def com_reference(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def control_rate(self) -> float:
        ...
    @control_rate.setter
    def control_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def delay(self) -> float:
        ...
    @delay.setter
    def delay(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def posture_kd(self) -> float:
        ...
    @posture_kd.setter
    def posture_kd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def posture_kp(self) -> float:
        ...
    @posture_kp.setter
    def posture_kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def posture_reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @posture_reference.setter
    def posture_reference(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def priority(self) -> list[int]:
        ...
    @priority.setter
    def priority(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def support_friction(self) -> float:
        """
        pyramid friction coefficient of the support points
        """
    @support_friction.setter
    def support_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def support_limit_weights(self) -> list[float]:
        """
        4 weights of the task errors under the limits: priority ranks highest first, then the posture task
        """
    @support_limit_weights.setter
    def support_limit_weights(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def support_limits(self) -> bool:
        """
        unilateral friction limits on the support points (SupportWrenchLimits)
        """
    @support_limits.setter
    def support_limits(self, arg0: bool) -> None:
        ...
    @property
    def support_damping(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [1/s] damping >= 0 of the support foot's rotation about ground x, y, z in the support-consistent constraint (3,)
        """
    @support_damping.setter
    def support_damping(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def support_min_load(self) -> float:
        """
        [N] least normal force of each support point under the limits
        """
    @support_min_load.setter
    def support_min_load(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def support_points(self) -> list[tuple[int, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]]:
        """
        (body index, station [m, body frame]) pairs
        """
    @support_points.setter
    def support_points(self, arg1: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]]]) -> None:
        ...
    @property
    def surrogate(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        [6 x 6]: rows swing x, y, z, torso x, y, z; columns b0..b5
        """
    @surrogate.setter
    def surrogate(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 6]"]) -> None:
        ...
    @property
    def swing_body(self) -> int:
        ...
    @swing_body.setter
    def swing_body(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def swing_station(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @swing_station.setter
    def swing_station(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def torque_limit(self) -> float:
        ...
    @torque_limit.setter
    def torque_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torso_body(self) -> int:
        ...
    @torso_body.setter
    def torso_body(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def torso_station(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @torso_station.setter
    def torso_station(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def unactuated(self) -> list[int]:
        ...
    @unactuated.setter
    def unactuated(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
class TorqueAllocation:
    """
    The last stage of BalanceController (desired torques -> actuators).
    """
class AllocatedController(Controller):
    """
    A torque controller followed by an allocation: its torques are the allocation's desired torques; outputs excitations (muscle-driven) or the allocated torques.
    """
    def __init__(self, inner: Controller, allocation: TorqueAllocation) -> None:
        ...
    @property
    def desired_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class StaticOptimizationAllocation(TorqueAllocation):
    """
    Static optimization at each control step: desired torques -> muscle activations (rigid tendon) + reserves; the muscles' torques replace the joint torques.
    """
    def __init__(self, model: Model, paths: PathSet, path_rows: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], max_isometric_force: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], muscles: typing.Any, muscle_indices: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], reserve_coordinates: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], reserve_optimal_force: typing.SupportsFloat | typing.SupportsIndex = 1.0, passive: bool = False) -> None:
        """
        muscles: a MuscleSet for rigid-tendon physiology (None: maximum isometric force); muscle_indices: its index of each path row's muscle; passive: count the muscles' forces at activation 0 (rigid tendons: passive + minimum activation) at the current state as known, activations in [0, 1 - minimum activation] on top of it (a muscle-driven loop with rigid tendons).
        """
    def set_activation_lead(self, lead: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Muscle-driven with activation dynamics (needs passive=True): excitations that move the activations toward the optimal ones at the rate (a* - a) / lead [s] (computed muscle control's law), a being the allocation's own estimate from its held excitations; 0: excitations = a*.
        """
    def set_initial_activations(self, activations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Where the activation estimate starts (the simulation's initial activations, allocation order); empty: default_activation.
        """
    @property
    def activation_estimate(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def activations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def failures(self) -> int:
        ...
    @property
    def first_failure_status(self) -> QPStatus:
        """
        That step's QP status (QPStatus.optimal: none failed).
        """
    @property
    def first_failure_time(self) -> float:
        """
        Time [s] of the first step whose QP was not optimal (NaN: none).
        """
    @property
    def forward_forces(self) -> bool:
        """
        With passive=True: each step's muscle forces are the forward (rigid-tendon) muscles' own, linearized at the last step's activations (their tangent), so that a muscle-driven plant makes the optimized force although Thelen 2003's force-velocity relation depends on activation (False, default: OpenSim's force at full activation per unit activation).
        """
    @forward_forces.setter
    def forward_forces(self, arg1: bool) -> None:
        ...
    @property
    def max_reserve(self) -> float:
        ...
    @property
    def max_residual(self) -> float:
        ...
    @property
    def passive_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def reserve_torques(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def steps(self) -> int:
        ...
class BalanceController(Controller):
    """
    Task-level balance controller (Mansouri et al. 2017): surrogate references, PID task control, 60 ms delay, support-consistent prioritized operational-space torques.
    """
    def __init__(self, model: Model, settings: BalanceControllerSettings, allocation: TorqueAllocation = None) -> None:
        ...
    def evaluate_surrogate(self, arg0: typing.SupportsFloat | typing.SupportsIndex, arg1: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def reset(self) -> None:
        ...
    @property
    def applied_accelerations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def commanded_accelerations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def control_rate(self) -> float:
        ...
    @property
    def cop_demand(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (x, z) [m, ground] of the last tick's demanded centre of pressure (NaN: no push)
        """
    @property
    def cop_margin(self) -> float:
        """
        [m] its distance inside the support's bounding box (< 0: outside)
        """
    @property
    def delay_samples(self) -> int:
        ...
    @property
    def desired_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def priority(self) -> list[int]:
        ...
    @priority.setter
    def priority(self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def references(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def settings(self) -> BalanceControllerSettings:
        """
        a copy of the settings the controller was made with
        """
    @property
    def stage_times(self) -> dict:
        ...
    @property
    def support_limited(self) -> bool:
        """
        whether the support limits changed the last tick's solution
        """
    @property
    def task_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
def _bench_multibody(model: typing.Any, q_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], u_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], repeats: typing.SupportsInt | typing.SupportsIndex, qdd_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None, station_body: str = 'calcn_r', keep_samples: bool = False) -> dict:
    """
    Times the multibody kernels in C++ (for bench/bench_multibody.py). Each sample is one call at one pose: set q (or q, u) and realize, then compute. Poses are the rows of q_matrix [P x nq], u_matrix [P x nu] and qdd_matrix [P x nu] (zeros if None); every pose is visited `repeats` times after one warm-up sweep. Returns {'kernels': {name: {'median_ns', 'q25_ns', 'q75_ns', 'min_ns', 'count'}}, ...} for timer_overhead, set_position, set_state, mass_matrix, marker_positions, com_jacobian, station_jacobian (mass center of `station_body`), inverse_dynamics, forward_dynamics (tau = 0: gravity and velocity terms only), bias_and_gravity and frame_jacobian (of `station_body`).
    """
def _bench_prioritized(controller: PrioritizedControl, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], xdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], repeats: typing.SupportsInt | typing.SupportsIndex) -> dict:
    ...
def _bench_support_consistent(controller: SupportConsistentControl, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], xdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], repeats: typing.SupportsInt | typing.SupportsIndex) -> dict:
    """
    Times one support-consistent step (setState + compute) per pose in a C++ loop.
    """
def add_foot_contact_spheres(contact: ContactSpec, placement: FootSpheresPlacement, prefix: str, half_space: str, force: ContactForceSpec, group: str) -> None:
    """
    Adds five spheres and forces under one foot to `contact` (in place).
    """
def floating_base_dofs(model: Model) -> list[int]:
    """
    u indices of the joints attached to ground (the pelvis' 6 in gait2392).
    """
def operational_space(model: Model, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], task: Task, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
    """
    Khatib's operational-space quantities of a task at (q, u): dict with lambda, jbar, mu, p, nullspace (N = I - Jbar J), rank, jacobian, jdot_u.
    """
def orientation_error(r_desired: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Rotation vector [rad, ground] of R_desired R^T.
    """
def psd_inverse(a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-10, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], int]:
    """
    (inverse, rank) of a symmetric PSD matrix: exact inverse, Moore-Penrose pseudo-inverse when singular, or (A + damping^2 I)^-1 when singular and damping > 0.
    """
def read_contact_spec(spec: ModelSpec) -> ContactSpec:
    """
    Contact geometry and HuntCrossleyForce / SmoothSphereHalfSpaceForce elements of a ModelSpec.
    """
def read_controls(path: str) -> ControlSet:
    """
    Reads an OpenSim ControlSet .xml (ControlLinear value nodes). Raises ValueError naming the file, line and control.
    """
def read_controls_string(xml: str, source_name: str = '<string>') -> ControlSet:
    ...
def read_external_loads(path: str) -> ExternalLoadsSpec:
    """
    Reads an ExternalLoads .xml; ValueError names file, line and element.
    """
def read_osim(path: str, strict: bool = True) -> ModelSpec:
    """
    Reads an OpenSim .osim file (format 30000 or 40000-40600) into a ModelSpec. Raises ValueError naming the file, line and element when the file is malformed.
    """
def read_osim_string(xml: str, source: str = '<string>', strict: bool = True) -> ModelSpec:
    """
    Reads a model from .osim XML text into a ModelSpec.
    """
def read_storage(path: str) -> TimeSeriesTable:
    """
    Reads a .mot/.sto file; ValueError names file and line when malformed.
    """
def read_storage_string(text: str, source: str = '<string>') -> TimeSeriesTable:
    ...
def read_trc(path: str) -> MarkerTable:
    """
    Reads a .trc marker file into meters.
    """
def read_trc_string(text: str, source: str = '<string>') -> MarkerTable:
    ...
def uniform_report_times(t0: typing.SupportsFloat | typing.SupportsIndex, t_final: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> list[float]:
    """
    t0, t0 + dt, ..., t_final. Raises ValueError unless t_final > t0 and dt > 0.
    """
def write_storage(table: TimeSeriesTable, path: str, significant_digits: typing.SupportsInt | typing.SupportsIndex = 17) -> None:
    """
    Writes a version-1 .mot/.sto: times in the shortest exact form, data with significant_digits (1..17; 17 reads back exactly).
    """
def write_trc(markers: MarkerTable, path: str, units: str = 'mm') -> None:
    ...
EQUILIBRIUM_STATUS: tuple = ('converged', 'fiber_at_lower_bound', 'rigid_tendon', 'failed')
