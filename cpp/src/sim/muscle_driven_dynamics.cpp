#include "neuromech/sim/muscle_driven_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"
#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/sim/integrator.hpp"

namespace neuromech {

namespace {

PathSet pathsOf(const Model& model, const std::vector<MuscleSpec>& muscles) {
    std::vector<PathSpec> paths;
    std::vector<std::string> names;
    for (const MuscleSpec& m : muscles) {
        paths.push_back(m.path);
        names.push_back(m.name);
    }
    return PathSet(model, paths, names);
}

const ModelPtr& checked(const ModelPtr& model) {
    if (!model) fail("MuscleDrivenModel: no model");
    const ModelSpec& spec = model->spec();
    for (const CouplerSpec& c : spec.couplers)
        if (c.enabled)
            fail("model '", model->name(), "': coordinate coupler constraint '", c.name,
                 "' is not supported by the muscle-driven forward dynamics (unconstrained tree "
                 "only)");
    for (const JointSpec& j : spec.joints) {
        if (j.type == JointType::Ball || j.type == JointType::Free)
            fail("model '", model->name(), "': joint '", j.name,
                 "' is a Ball or Free joint, whose qdot differs from u; not supported by the "
                 "muscle-driven forward dynamics yet");
    }
    return model;
}

}  // namespace

MuscleDrivenModel::MuscleDrivenModel(ModelPtr model)
    : MuscleDrivenModel(model, readMuscles(checked(model)->spec())) {}

MuscleDrivenModel::MuscleDrivenModel(ModelPtr model, const std::vector<MuscleSpec>& muscles)
    : model_(checked(model)), muscles_(muscles), paths_(pathsOf(*model_, muscles)) {
    const int nm = muscles_.size();
    const ModelSpec& spec = model_->spec();
    // Coordinate -> joint, for the 4.x state names.
    std::vector<std::string> jointOf(model_->nq());
    for (const JointSpec& j : spec.joints)
        for (const CoordinateSpec& c : j.coordinates) {
            const int i = model_->coordinateIndex(c.name);
            jointOf[i] = j.name;
        }
    for (int i = 0; i < model_->nq(); ++i) {
        stateNames_.push_back("/jointset/" + jointOf[i] + "/" + model_->coordinateNames()[i] +
                              "/value");
        legacyNames_.push_back(model_->coordinateNames()[i]);
    }
    for (int i = 0; i < model_->nu(); ++i) {
        stateNames_.push_back("/jointset/" + jointOf[i] + "/" + model_->coordinateNames()[i] +
                              "/speed");
        legacyNames_.push_back(model_->coordinateNames()[i] + "_u");
    }
    for (const JointSpec& j : spec.joints)
        for (const CoordinateSpec& c : j.coordinates)
            if (c.locked) locked_.push_back(model_->coordinateIndex(c.name));
    std::sort(locked_.begin(), locked_.end());
    for (int i = 0; i < model_->nu(); ++i)
        if (!std::binary_search(locked_.begin(), locked_.end(), i)) free_.push_back(i);
    int k = model_->nq() + model_->nu();
    activationIndex_.assign(nm, -1);
    fiberIndex_.assign(nm, -1);
    fiberKind_.assign(nm, FiberStateKind::None);
    for (int i = 0; i < nm; ++i) {
        const MuscleSpec& s = muscles_.spec(i);
        if (s.ignoreActivationDynamics) continue;
        activationIndex_[i] = k++;
        stateNames_.push_back("/forceset/" + s.name + "/activation");
        legacyNames_.push_back(s.name + ".activation");
    }
    for (int i = 0; i < nm; ++i) {
        const MuscleSpec& s = muscles_.spec(i);
        if (s.ignoreTendonCompliance) continue;
        const bool degroote = s.model == MuscleModel::DeGrooteFregly2016;
        if (degroote && s.tendonComplianceDynamicsMode != "explicit")
            fail("muscle '", s.name, "': tendon_compliance_dynamics_mode '",
                 s.tendonComplianceDynamicsMode,
                 "' is not supported by the forward dynamics (use 'explicit')");
        fiberIndex_[i] = k++;
        fiberKind_[i] =
            degroote ? FiberStateKind::NormalizedTendonForce : FiberStateKind::FiberLength;
        const char* var = degroote ? "normalized_tendon_force" : "fiber_length";
        stateNames_.push_back("/forceset/" + s.name + "/" + var);
        legacyNames_.push_back(s.name + "." + var);
    }
    numStates_ = k;
}

Eigen::VectorXd MuscleDrivenModel::defaultState() const {
    Eigen::VectorXd x(numStates_);
    x.head(nq()) = model_->defaultQ();
    x.segment(nq(), nu()) = model_->defaultU();
    for (int i = 0; i < numMuscles(); ++i) {
        const MuscleSpec& s = muscles_.spec(i);
        if (activationIndex_[i] >= 0) x[activationIndex_[i]] = s.defaultActivation;
        if (fiberIndex_[i] >= 0)
            x[fiberIndex_[i]] = fiberKind_[i] == FiberStateKind::NormalizedTendonForce
                                    ? s.defaultNormalizedTendonForce
                                    : s.defaultFiberLength;
    }
    return x;
}

MuscleDrivenData::MuscleDrivenData(const MuscleDrivenModel& m)
    : data(m.model()),
      paths(m.paths()),
      lengths(Eigen::VectorXd::Zero(m.numMuscles())),
      speeds(Eigen::VectorXd::Zero(m.numMuscles())),
      momentArms(Eigen::MatrixXd::Zero(m.numMuscles(), m.nu())),
      activations(Eigen::VectorXd::Zero(m.numMuscles())),
      tensions(Eigen::VectorXd::Zero(m.numMuscles())),
      muscleStates(m.numMuscles()),
      muscleGeneralizedForces(Eigen::VectorXd::Zero(m.nu())),
      generalizedForces(Eigen::VectorXd::Zero(m.nu())),
      appliedGeneralizedForces(Eigen::VectorXd::Zero(m.nu())),
      appliedBodyForces(BodyForces::Zero(m.model().numBodies(), 6)),
      speedsUsed(Eigen::VectorXd::Zero(m.nu())),
      zeroAccelerations(Eigen::VectorXd::Zero(m.nu())),
      rhsFree(Eigen::VectorXd::Zero(m.freeCoordinates().size())),
      qddFree(Eigen::VectorXd::Zero(m.freeCoordinates().size())),
      massFree(Eigen::MatrixXd::Zero(m.freeCoordinates().size(), m.freeCoordinates().size())),
      massFreeFactor(static_cast<int>(m.freeCoordinates().size())) {}

namespace {

// Sets the kinematics at x and fills the paths' lengths, moment arms and speeds.
void computePaths(const MuscleDrivenModel& m, MuscleDrivenData& ws,
                  const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Model& model = m.model();
    // Locked coordinates do not move, whatever speed x holds for them.
    ws.speedsUsed = x.segment(m.nq(), m.nu());
    for (int i : m.lockedCoordinates()) ws.speedsUsed[i] = 0.0;
    setState(model, ws.data, x.head(m.nq()), ws.speedsUsed);
    ws.paths.computeLengths(model, ws.data, ws.lengths);
    ws.paths.computeMomentArms(model, ws.data, ws.momentArms);
    // l_dot = dl/dq qdot = -R u (R = -dl/du): the lengthening speed, from the same moment arms.
    ws.speeds.noalias() = -ws.momentArms * ws.speedsUsed;
}

double activationOf(const MuscleDrivenModel& m, int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& e) {
    const int ia = m.activationIndex(i);
    return ia >= 0 ? x[ia] : e[i];
}

}  // namespace

void computeMuscleTensions(const MuscleDrivenModel& m, MuscleDrivenData& ws, double t,
                           Eigen::Ref<const Eigen::VectorXd> x, Eigen::Ref<const Eigen::VectorXd> e,
                           Eigen::Ref<Eigen::VectorXd> xdot) {
    checkSize("x", x.size(), m.numStates());
    checkSize("excitations", e.size(), m.numMuscles());
    checkSize("xdot", xdot.size(), m.numStates());
    computePaths(m, ws, x);
    const MuscleSet& muscles = m.muscles();
    for (int i = 0; i < m.numMuscles(); ++i) {
        const double a = activationOf(m, i, x, e);
        const int ifs = m.fiberStateIndex(i);
        const double fiberState = ifs >= 0 ? x[ifs] : 0.0;
        MuscleState& ms = ws.muscleStates[i];
        try {
            ms = muscles.state(i, a, ws.lengths[i], ws.speeds[i], fiberState);
        } catch (const std::exception& ex) {
            const std::string& name = ifs >= 0 ? m.stateNames()[ifs] : muscles.names()[i];
            throw SimulationError(message("simulation failed at t = ", t, " s: muscle '",
                                          muscles.names()[i], "' cannot be evaluated: ", ex.what()),
                                  t, ifs, name);
        }
        ws.activations[i] = ms.activation;
        const MuscleSpec& spec = muscles.spec(i);
        ws.tensions[i] = spec.appliesForce ? ms.tendonForce : 0.0;
        const int ia = m.activationIndex(i);
        // OpenSim's muscles leave their state derivatives at zero when they apply no force.
        if (ia >= 0)
            xdot[ia] = spec.appliesForce ? muscles.activationDerivative(i, e[i], x[ia]) : 0.0;
        if (ifs >= 0) {
            double rate = 0.0;
            if (spec.appliesForce) {
                if (m.fiberStateKind(i) == FiberStateKind::FiberLength) {
                    rate = ms.fiberVelocity;
                } else {
                    // De Groote et al. (2016), explicit tendon dynamics: d f_T/dt = f_T'(l~_T) v_T
                    // / l_T^s.
                    rate = ms.tendonVelocity / spec.tendonSlackLength *
                           degroote2016::tendonForceLengthDerivative(
                               ms.normTendonLength, spec.tendonStrainAtOneNormForce);
                }
            }
            xdot[ifs] = rate;
        }
    }
    ws.muscleGeneralizedForces.noalias() = ws.momentArms.transpose() * ws.tensions;
}

void computeMuscleDrivenDerivative(const MuscleDrivenModel& m, MuscleDrivenData& ws, double t,
                                   Eigen::Ref<const Eigen::VectorXd> x,
                                   Eigen::Ref<const Eigen::VectorXd> e,
                                   Eigen::Ref<Eigen::VectorXd> xdot,
                                   const AppliedForceFunction* applied) {
    computeMuscleTensions(m, ws, t, x, e, xdot);
    const Model& model = m.model();
    const int nq = m.nq(), nu = m.nu();
    ws.generalizedForces = ws.muscleGeneralizedForces;
    const BodyForces* bodyForces = nullptr;
    if (applied && *applied) {
        ws.appliedGeneralizedForces.setZero();
        ws.appliedBodyForces.setZero();
        (*applied)(t, model, ws.data, ws.appliedGeneralizedForces, ws.appliedBodyForces);
        ws.generalizedForces += ws.appliedGeneralizedForces;
        bodyForces = &ws.appliedBodyForces;
    }
    // u = qdot for every joint this model allows (MuscleDrivenModel rejects Ball and Free);
    // zero for the locked coordinates.
    xdot.head(nq) = ws.speedsUsed;
    // Non-finite forces (a state outside a muscle's domain, a runaway hook) give non-finite
    // accelerations, which the integrator rejects or reports naming the speed.
    if (!ws.generalizedForces.allFinite() || (bodyForces && !ws.appliedBodyForces.allFinite())) {
        xdot.segment(nq, nu).setConstant(std::numeric_limits<double>::quiet_NaN());
        return;
    }
    if (m.lockedCoordinates().empty()) {
        computeForwardDynamics(model, ws.data, ws.generalizedForces, bodyForces);
        xdot.segment(nq, nu) = ws.data.qdd;
        return;
    }
    // Locked coordinates: udot_L = 0 and M_FF udot_F = (tau - b - g + J^T F)_F, with
    // b + g - J^T F from inverse dynamics at zero acceleration.
    const std::vector<int>& fr = m.freeCoordinates();
    const int nf = static_cast<int>(fr.size());
    computeInverseDynamics(model, ws.data, ws.zeroAccelerations, bodyForces);
    computeMassMatrix(model, ws.data);
    for (int a = 0; a < nf; ++a) {
        ws.rhsFree[a] = ws.generalizedForces[fr[a]] - ws.data.tau[fr[a]];
        for (int b = 0; b < nf; ++b) ws.massFree(a, b) = ws.data.M(fr[a], fr[b]);
    }
    ws.massFreeFactor.compute(ws.massFree);
    ws.qddFree = ws.massFreeFactor.solve(ws.rhsFree);
    xdot.segment(nq, nu).setZero();
    for (int a = 0; a < nf; ++a) xdot[nq + fr[a]] = ws.qddFree[a];
}

void equilibrateMuscles(const MuscleDrivenModel& m, MuscleDrivenData& ws,
                        Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<const Eigen::VectorXd> e) {
    checkSize("x", x.size(), m.numStates());
    checkSize("excitations", e.size(), m.numMuscles());
    computePaths(m, ws, x);
    for (int i = 0; i < m.numMuscles(); ++i) {
        const int ifs = m.fiberStateIndex(i);
        if (ifs < 0) continue;
        const EquilibriumResult r =
            m.muscles().equilibrium(i, activationOf(m, i, x, e), ws.lengths[i], ws.speeds[i]);
        if (r.status == EquilibriumStatus::Failed || !std::isfinite(r.fiberStateValue))
            fail("muscle '", m.muscles().names()[i],
                 "': no fiber-tendon equilibrium at MTU length ", ws.lengths[i], " m, speed ",
                 ws.speeds[i], " m/s: ", r.message);
        x[ifs] = r.fiberStateValue;
    }
}

}  // namespace neuromech
