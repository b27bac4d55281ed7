#pragma once
/// @file muscle_spec.hpp
/// Flat parameter sets of the Hill-type muscle-tendon models read from an .osim file, one struct
/// for all three families (no class hierarchy): Thelen 2003 (OpenSim Thelen2003Muscle), Millard et
/// al. 2013 (OpenSim Millard2012EquilibriumMuscle) and De Groote et al. 2016 (OpenSim
/// DeGrooteFregly2016Muscle). SI units; angles in radians; "normalized" lengths are divided by the
/// optimal fiber length (fibers) or the tendon slack length (tendons), forces by the maximum
/// isometric force, fiber velocities by max_contraction_velocity * optimal_fiber_length.
///
/// The defaults are those of OpenSim 4.6's property constructors, which differ between the
/// classes: start from defaultMuscleSpec(model) rather than from a value-initialized struct
/// (whose initializers are Thelen2003Muscle's defaults, and Millard's for the fields Thelen does
/// not have).
/// Checked against opensim-core tag 4.6: Muscle.cpp, Thelen2003Muscle.cpp,
/// Millard2012EquilibriumMuscle.cpp, DeGrooteFregly2016Muscle.cpp/.h, ActiveForceLengthCurve.cpp,
/// ForceVelocityCurve.cpp, FiberForceLengthCurve.cpp, TendonForceLengthCurve.cpp,
/// MuscleFixedWidthPennationModel.cpp, MuscleFirstOrderActivationDynamicModel.cpp.
#include <cmath>
#include <string>

#include "neuromech/muscle/path_spec.hpp"

namespace neuromech {

/// Which model a muscle follows (the OpenSim class it was read from).
enum class MuscleModel { Thelen2003, Millard2012Equilibrium, DeGrooteFregly2016 };

/// The OpenSim class name of a model ("Thelen2003Muscle", ...).
const char* muscleModelName(MuscleModel model);

/// Every parameter any of the models uses; fields a model does not use are ignored by it.
/// Each field names the OpenSim property it comes from.
struct MuscleSpec {
    std::string name;
    std::string type;  ///< XML tag, e.g. "Thelen2003Muscle"
    MuscleModel model = MuscleModel::Thelen2003;
    int line = 0;  ///< line of the element in the .osim file (0 if built in code)
    PathSpec path;
    bool appliesForce = true;  ///< appliesForce (3.x: !isDisabled); OpenSim skips it when false

    // Common (OpenSim Muscle).
    double maxIsometricForce = 1000.0;     ///< max_isometric_force [N]
    double optimalFiberLength = 0.1;       ///< optimal_fiber_length [m]
    double tendonSlackLength = 0.2;        ///< tendon_slack_length [m]
    double pennationAngleAtOptimal = 0.0;  ///< pennation_angle_at_optimal [rad], in [0, pi/2)
    double maxContractionVelocity = 10.0;  ///< max_contraction_velocity [optimal fiber lengths/s]
    bool ignoreTendonCompliance = false;   ///< ignore_tendon_compliance (rigid tendon)
    bool ignoreActivationDynamics =
        false;  ///< ignore_activation_dynamics (activation = excitation)
    /// default_activation: 0.05 (Thelen, Millard), 0.5 (De Groote).
    double defaultActivation = 0.05;
    /// default_fiber_length [m] (Thelen, Millard). OpenSim constructs it from the optimal fiber
    /// length's default (0.1 m), not from the file's optimal_fiber_length.
    double defaultFiberLength = 0.1;

    // Activation dynamics (Thelen and Millard: MuscleFirstOrderActivationDynamicModel; De Groote).
    /// activation_time_constant [s]: 0.015 (Thelen, De Groote), 0.010 (Millard).
    double activationTimeConstant = 0.015;
    /// deactivation_time_constant [s]: 0.050 (Thelen), 0.040 (Millard), 0.060 (De Groote).
    double deactivationTimeConstant = 0.050;
    /// minimum_activation (Thelen, Millard) = 0.01. De Groote has none (0 here).
    double minimumActivation = 0.01;

    // Pennation (MuscleFixedWidthPennationModel, Thelen and Millard).
    /// maximum_pennation_angle [rad] = acos(0.1) (84.26 deg) for both Thelen and Millard.
    double maximumPennationAngle = 1.4706289056333368;

    // Thelen 2003.
    double fMaxTendonStrain = 0.04;         ///< FmaxTendonStrain: tendon strain at Fmax
    double fMaxMuscleStrain = 0.6;          ///< FmaxMuscleStrain: passive fiber strain at Fmax
    double kShapeActive = 0.45;             ///< KshapeActive: Gaussian width of f_L
    double kShapePassive = 5.0;             ///< KshapePassive: exponential shape of f_PE
    double af = 0.25;                       ///< Af: force-velocity shape factor
    double flen = 1.4;                      ///< Flen: max normalized lengthening force (> 1)
    double fvLinearExtrapThreshold = 0.95;  ///< fv_linear_extrap_threshold (> 1/Flen)

    // Fiber damping: fiber_damping, Millard default 0.1 (below 0.001 it is the undamped model),
    // De Groote default 0.0. Damping force = fiber_damping * Fmax * normalized fiber velocity.
    double fiberDamping = 0.1;

    // Millard 2012: <ActiveForceLengthCurve> (ActiveForceLengthCurve defaults).
    double activeForceLengthMinNormActiveFiberLength =
        0.47 - 0.0259;                                          ///< min_norm_active_fiber_length
    double activeForceLengthTransitionNormFiberLength = 0.73;   ///< transition_norm_fiber_length
    double activeForceLengthMaxNormActiveFiberLength = 1.8123;  ///< max_norm_active_fiber_length
    double activeForceLengthShallowAscendingSlope = 0.8616;     ///< shallow_ascending_slope
    double activeForceLengthMinimumValue = 0.1;                 ///< minimum_value
    // <ForceVelocityCurve> (ForceVelocityCurve defaults).
    double forceVelocityConcentricSlopeAtVmax = 0.0;     ///< concentric_slope_at_vmax
    double forceVelocityConcentricSlopeNearVmax = 0.25;  ///< concentric_slope_near_vmax
    double forceVelocityIsometricSlope = 5.0;            ///< isometric_slope
    double forceVelocityEccentricSlopeAtVmax = 0.0;      ///< eccentric_slope_at_vmax
    double forceVelocityEccentricSlopeNearVmax = 0.15;   ///< eccentric_slope_near_vmax
    double forceVelocityMaxEccentricMultiplier = 1.4;  ///< max_eccentric_velocity_force_multiplier
    double forceVelocityConcentricCurviness = 0.6;     ///< concentric_curviness
    double forceVelocityEccentricCurviness = 0.9;      ///< eccentric_curviness
    // <FiberForceLengthCurve>. The three optional properties are all given or all absent; when
    // absent the reader stores OpenSim's fitted values: 0.2, 2/(e1 - e0), 0.75.
    double fiberForceLengthStrainAtZeroForce = 0.0;              ///< strain_at_zero_force
    double fiberForceLengthStrainAtOneNormForce = 0.7;           ///< strain_at_one_norm_force
    double fiberForceLengthStiffnessAtLowForce = 0.2;            ///< stiffness_at_low_force
    double fiberForceLengthStiffnessAtOneNormForce = 2.0 / 0.7;  ///< stiffness_at_one_norm_force
    double fiberForceLengthCurviness = 0.75;                     ///< curviness
    // <TendonForceLengthCurve>; strain_at_one_norm_force is tendonStrainAtOneNormForce below.
    // Optional properties as above; fitted values: 1.375/e0, 2/3, 0.5.
    double tendonForceLengthStiffnessAtOneNormForce =
        1.375 / 0.049;                                      ///< stiffness_at_one_norm_force
    double tendonForceLengthNormForceAtToeEnd = 2.0 / 3.0;  ///< norm_force_at_toe_end
    double tendonForceLengthCurviness = 0.5;                ///< curviness

    /// Tendon strain at one normalized force (Millard's TendonForceLengthCurve
    /// strain_at_one_norm_force; De Groote's tendon_strain_at_one_norm_force), 0.049 for both.
    double tendonStrainAtOneNormForce = 0.049;

    // De Groote 2016.
    double activeForceWidthScale = 1.0;             ///< active_force_width_scale (>= 1)
    double passiveFiberStrainAtOneNormForce = 0.6;  ///< passive_fiber_strain_at_one_norm_force
    bool ignorePassiveFiberForce = false;           ///< ignore_passive_fiber_force
    double defaultNormalizedTendonForce = 0.5;      ///< default_normalized_tendon_force, in [0, 5]
    /// activation_dynamics_smoothing: the tanh steepness b of De Groote et al. (2016) eq. 2
    /// (OpenSim default 0.1, the published value).
    double activationDynamicsSmoothing = 0.1;
    /// tendon_compliance_dynamics_mode: "explicit" or "implicit" (how OpenSim reports the fiber
    /// velocity of a compliant tendon; see degroote2016.hpp).
    std::string tendonComplianceDynamicsMode = "explicit";
};

/// OpenSim 4.6's defaults for the given model class (name and path empty).
MuscleSpec defaultMuscleSpec(MuscleModel model);

}  // namespace neuromech
