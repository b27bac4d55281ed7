#include "neuromech/muscle/inextensible_tendon_force.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/thelen2003.hpp"

namespace neuromech {

namespace {
// DeGroote is compiled with a rigid tendon (OpenSim's helpers are called with
// ignoreTendonCompliance = true); Millard keeps its own configuration (curves).
struct Rigid {
    DeGroote2016Muscle m;
};
using Compiled = std::variant<Thelen2003Muscle, Millard2012Muscle, Rigid>;

Compiled compile(const MuscleSpec& s) {
    switch (s.model) {
        case MuscleModel::Thelen2003:
            return Thelen2003Muscle(s);
        case MuscleModel::Millard2012Equilibrium:
            return Millard2012Muscle(s);
        case MuscleModel::DeGrooteFregly2016: {
            MuscleSpec r = s;
            r.ignoreTendonCompliance = true;
            return Rigid{DeGroote2016Muscle(r)};
        }
    }
    fail("muscle '", s.name, "': unknown model");
}

double force(const Thelen2003Muscle& m, double lMT, double vMT) {
    // Thelen2003Muscle::calcInextensibleTendonActiveFiberForce(s, 1) and
    // calcActiveFiberForceAlongTendon: rigid tendon, f_V the root of Thelen's relation at the
    // fiber velocity, in closed form (OpenSim's calcfvInv approaches it by Newton's method, to
    // 1e-6 in velocity and one step more; on gait2392's SO frames the activations move < 1e-11).
    const MuscleSpec& s = m.spec();
    const FixedWidthPennation& pm = m.pennation();
    const double lce = pm.fiberLength(lMT, s.tendonSlackLength);
    if (!(lce > pm.minFiberLength)) return 0.0;
    // cos(alpha) of pm.pennationAngle(lce) without the angle: sqrt(1 - (h / l_M)^2) while
    // asin(h / l_M) is below alpha_max.
    const double sinPhi = pm.height / lce;
    const double cosPhi = !(pm.optimalPennation > numerics::kEps) ? 1.0
                          : sinPhi < pm.maxSinPennation           ? std::sqrt(1.0 - sinPhi * sinPhi)
                                                                  : std::cos(pm.maxPennation);
    const double dlce = vMT * cosPhi;
    const double lceN = std::max(lce, pm.minFiberLength) / s.optimalFiberLength;
    const double dlceN = dlce / (s.optimalFiberLength * s.maxContractionVelocity);
    const double fal = thelen2003::activeForceLength(lceN, s.kShapeActive);
    const double fv = thelen2003::forceVelocityMultiplierClosedForm(1.0, fal, dlceN, s.af, s.flen,
                                                                    s.fvLinearExtrapThreshold);
    return s.maxIsometricForce * fal * fv * cosPhi;
}

double force(const Millard2012Muscle& m, double lMT, double vMT) {
    // Millard2012EquilibriumMuscle::calcInextensibleTendonActiveFiberForce(s, 1).
    const MuscleSpec& s = m.spec();
    const FixedWidthPennation& pm = m.pennation();
    const double lce = pm.fiberLength(lMT, s.tendonSlackLength);
    const double dlce = vMT * std::cos(pm.pennationAngle(lce));
    if (std::isnan(dlce) || lce <= m.minimumFiberLength()) return 0.0;
    const double lceN = lce / s.optimalFiberLength;
    const double dlceN = dlce / (s.optimalFiberLength * s.maxContractionVelocity);
    const double fal = m.activeForceLength().value(lceN);
    const double fv = m.forceVelocity().value(dlceN);
    return s.maxIsometricForce * fal * fv * std::cos(pm.pennationAngle(lceN));
}

double force(const Rigid& r, double lMT, double vMT) {
    return r.m.state(1.0, lMT, vMT, 0.0).activeFiberForce;
}
}  // namespace

struct InextensibleTendonForce::Impl {
    std::vector<Compiled> muscles;
};

InextensibleTendonForce::InextensibleTendonForce(const std::vector<MuscleSpec>& specs) {
    auto impl = std::make_shared<Impl>();
    for (const MuscleSpec& s : specs) impl->muscles.push_back(compile(s));
    impl_ = std::move(impl);
}
InextensibleTendonForce::~InextensibleTendonForce() = default;
InextensibleTendonForce::InextensibleTendonForce(const InextensibleTendonForce&) = default;
InextensibleTendonForce& InextensibleTendonForce::operator=(const InextensibleTendonForce&) =
    default;

int InextensibleTendonForce::size() const { return static_cast<int>(impl_->muscles.size()); }

double InextensibleTendonForce::calc(int i, double lMT, double vMT) const {
    if (i < 0 || i >= size()) failIndex("muscle index ", i, " out of range [0, ", size(), ")");
    return std::visit([&](const auto& m) { return force(m, lMT, vMT); },
                      impl_->muscles[static_cast<std::size_t>(i)]);
}

void InextensibleTendonForce::calc(const Eigen::Ref<const Eigen::VectorXd>& lengths,
                                   const Eigen::Ref<const Eigen::VectorXd>& speeds,
                                   Eigen::Ref<Eigen::VectorXd> out) const {
    const int n = size();
    checkSize("mtu lengths", lengths.size(), n);
    checkSize("mtu speeds", speeds.size(), n);
    checkSize("output", out.size(), n);
    for (int i = 0; i < n; ++i)
        out[i] = std::visit([&](const auto& m) { return force(m, lengths[i], speeds[i]); },
                            impl_->muscles[static_cast<std::size_t>(i)]);
}

}  // namespace neuromech
