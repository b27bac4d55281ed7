#include "neuromech/muscle/muscle_equilibrium.hpp"

#include <cmath>
#include <unordered_map>
#include <variant>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/muscle/thelen2003.hpp"

namespace neuromech {

const char* equilibriumStatusName(EquilibriumStatus s) {
    switch (s) {
        case EquilibriumStatus::Converged:
            return "converged";
        case EquilibriumStatus::FiberAtLowerBound:
            return "fiber_at_lower_bound";
        case EquilibriumStatus::RigidTendon:
            return "rigid_tendon";
        case EquilibriumStatus::Failed:
            return "failed";
    }
    return "?";
}

// Zajac (1989) constant-thickness pennation, as OpenSim's MuscleFixedWidthPennationModel.
FixedWidthPennation::FixedWidthPennation(double optimalFiberLength, double pennationAtOptimal,
                                         double maxPennation_)
    : optimalPennation(pennationAtOptimal), maxPennation(maxPennation_) {
    if (!(optimalFiberLength > 0))
        fail("optimal_fiber_length must be > 0, found ", optimalFiberLength);
    if (!(pennationAtOptimal >= 0 && pennationAtOptimal <= M_PI / 2.0 - numerics::kSignificantReal))
        fail("pennation_angle_at_optimal must be in [0, pi/2), found ", pennationAtOptimal);
    if (!(maxPennation_ >= 0 && maxPennation_ <= M_PI / 2.0))
        fail("maximum_pennation_angle must be in [0, pi/2], found ", maxPennation_);
    height = optimalFiberLength * std::sin(pennationAtOptimal);
    maxSinPennation = std::sin(maxPennation_);
    minFiberLength = (maxPennation_ > numerics::kSignificantReal) ? height / maxSinPennation
                                                                  : optimalFiberLength * 0.01;
    minFiberLengthAlongTendon = minFiberLength * std::cos(maxPennation_);
}

double FixedWidthPennation::pennationAngle(double l) const {
    if (!(optimalPennation > numerics::kEps)) return 0.0;
    if (l > minFiberLength) {
        const double s = height / l;
        return s < maxSinPennation ? std::asin(s) : maxPennation;
    }
    return maxPennation;
}

double FixedWidthPennation::fiberLength(double mtuLength, double tendonLength) const {
    const double lAT = mtuLength - tendonLength;
    if (lAT >= minFiberLengthAlongTendon) return std::sqrt(height * height + lAT * lAT);
    return minFiberLength;
}

double FixedWidthPennation::dPennationDFiberLength(double l) const {
    if (!(l > height))
        fail("fiber length ", l, " is below the pennation model's lower bound ", height);
    const double r = height / l;
    return (-r / l) / std::sqrt(1.0 - r * r);
}

double FixedWidthPennation::pennationAngularVelocity(double tanPhi, double l, double v) const {
    if (!(optimalPennation > numerics::kEps)) return 0.0;
    if (!(l > 0)) fail("fiber length cannot be zero");
    return -(v / l) * tanPhi;
}

// ---------------------------------------------------------------------------------------------

using AnyMuscle = std::variant<Thelen2003Muscle, Millard2012Muscle, DeGroote2016Muscle>;

struct MuscleSet::Impl {
    std::vector<AnyMuscle> muscles;
    std::vector<MuscleSpec> specs;
    std::vector<std::string> names;
    std::unordered_map<std::string, int> index;
};

namespace {
AnyMuscle compile(const MuscleSpec& s) {
    switch (s.model) {
        case MuscleModel::Thelen2003:
            return Thelen2003Muscle(s);
        case MuscleModel::Millard2012Equilibrium:
            return Millard2012Muscle(s);
        case MuscleModel::DeGrooteFregly2016:
            return DeGroote2016Muscle(s);
    }
    fail("muscle '", s.name, "': unknown model");
}
}  // namespace

MuscleSet::MuscleSet(const std::vector<MuscleSpec>& specs) {
    auto impl = std::make_shared<Impl>();
    for (const MuscleSpec& s : specs) {
        if (impl->index.count(s.name)) fail("two muscles are named '", s.name, "'");
        impl->index[s.name] = static_cast<int>(impl->names.size());
        impl->muscles.push_back(compile(s));
        impl->specs.push_back(s);
        impl->names.push_back(s.name);
    }
    impl_ = std::move(impl);
}

MuscleSet::MuscleSet(const ModelSpec& spec) : MuscleSet(readMuscles(spec)) {}
MuscleSet::~MuscleSet() = default;
MuscleSet::MuscleSet(const MuscleSet&) = default;
MuscleSet& MuscleSet::operator=(const MuscleSet&) = default;

int MuscleSet::size() const { return static_cast<int>(impl_->muscles.size()); }
const std::vector<std::string>& MuscleSet::names() const { return impl_->names; }

namespace {
void checkIndex(int i, int n) {
    if (i < 0 || i >= n) failIndex("muscle index ", i, " out of range [0, ", n, ")");
}
}  // namespace

const MuscleSpec& MuscleSet::spec(int i) const {
    checkIndex(i, size());
    return impl_->specs[i];
}

int MuscleSet::index(const std::string& name) const {
    auto it = impl_->index.find(name);
    if (it == impl_->index.end()) failIndex("no muscle named '", name, "'");
    return it->second;
}

double MuscleSet::minimumFiberLength(int i) const {
    checkIndex(i, size());
    return std::visit(
        [](const auto& m) -> double {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, DeGroote2016Muscle>)
                return 0.0;
            else
                return m.minimumFiberLength();
        },
        impl_->muscles[i]);
}

EquilibriumResult MuscleSet::equilibrium(int i, double a, double l, double v,
                                         const EquilibriumOptions& options) const {
    checkIndex(i, size());
    return std::visit(
        [&](const auto& m) -> EquilibriumResult {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, Millard2012Muscle>)
                return m.equilibrium(a, l, v, options);
            else
                return m.equilibrium(a, l, v);
        },
        impl_->muscles[i]);
}

MuscleState MuscleSet::state(int i, double a, double l, double v, double x) const {
    checkIndex(i, size());
    return std::visit([&](const auto& m) { return m.state(a, l, v, x); }, impl_->muscles[i]);
}

double MuscleSet::activationDerivative(int i, double u, double a) const {
    checkIndex(i, size());
    return std::visit([&](const auto& m) { return m.activationDerivative(u, a); },
                      impl_->muscles[i]);
}

Eigen::VectorXd MuscleSet::activationDerivatives(const Eigen::VectorXd& u,
                                                 const Eigen::VectorXd& a) const {
    checkSize("excitations", u.size(), size());
    checkSize("activations", a.size(), size());
    Eigen::VectorXd d(size());
    for (int i = 0; i < size(); ++i) d[i] = activationDerivative(i, u[i], a[i]);
    return d;
}

}  // namespace neuromech
