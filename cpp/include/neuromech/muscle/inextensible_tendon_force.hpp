#pragma once
/// @file inextensible_tendon_force.hpp
/// The muscle force per unit activation that OpenSim 4.6's StaticOptimization uses with
/// use_muscle_physiology = true: calcInextensibleTendonActiveFiberForce(s, 1) of each muscle
/// class, the active fiber force at full activation with a rigid tendon of slack length:
/// l_M = sqrt(h^2 + (l_MT - l_T^slack)^2) (fixed-width pennation, h = l_opt sin(alpha_opt)),
/// v_M = v_MT cos(alpha), and
///   Thelen2003Muscle: F_max f_L(l_M) f_V(v_M) cos(alpha), f_V the root of Thelen's
///     force-velocity relation in closed form (thelen2003::forceVelocityMultiplierClosedForm;
///     OpenSim's calcfvInv approaches it by Newton's method, tolerance 1e-6); 0 at or below the
///     minimum fiber length;
///   Millard2012EquilibriumMuscle: F_max f_L f_V cos(alpha(l_M / l_opt)) with the muscle's
///     own curves (OpenSim passes the normalized length to the pennation model there;
///     reproduced), 0 at or below the minimum fiber length;
///   DeGrooteFregly2016Muscle: F_max f_L f_V (not projected on the tendon).
/// OpenSim applies exactly a * (this force) along the path (the muscle's actuation is
/// overridden): no passive fiber force and no tendon compliance enter static optimization.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {

/// Compiled once from the muscles' parameters; immutable, thread-safe, no allocation per call.
class InextensibleTendonForce {
  public:
    /// Throws std::invalid_argument naming the muscle for unusable parameters.
    explicit InextensibleTendonForce(const std::vector<MuscleSpec>& specs);
    ~InextensibleTendonForce();
    InextensibleTendonForce(const InextensibleTendonForce&);
    InextensibleTendonForce& operator=(const InextensibleTendonForce&);

    int size() const;
    /// Force per unit activation [N] of muscle i at MTU length [m] and lengthening speed [m/s].
    double calc(int i, double mtuLength, double mtuSpeed) const;
    /// All muscles: lengths, speeds [size()] -> out [size()].
    void calc(const Eigen::Ref<const Eigen::VectorXd>& mtuLengths,
              const Eigen::Ref<const Eigen::VectorXd>& mtuSpeeds,
              Eigen::Ref<Eigen::VectorXd> out) const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace neuromech
