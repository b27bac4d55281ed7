#include "neuromech/sim/muscle_driven_closed_loop.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {

const std::shared_ptr<const MuscleDrivenModel>& checked(
    const std::shared_ptr<const MuscleDrivenModel>& m) {
    if (!m) fail("muscle-driven closed loop: no MuscleDrivenModel");
    return m;
}

}  // namespace

MuscleDrivenClosedLoop::MuscleDrivenClosedLoop(std::shared_ptr<const MuscleDrivenModel> muscles,
                                               std::shared_ptr<const ContactSet> contact,
                                               std::shared_ptr<Controller> controller)
    : ClosedLoopSimulation(checked(muscles)->modelPtr(), std::move(contact), std::move(controller)),
      muscles_(std::move(muscles)),
      ws_(*muscles_) {
    // Controller torques, contact and body loads, at the kinematics of the evaluation.
    hook_ = [this](double t, const Model& model, const Data& data, Eigen::Ref<Eigen::VectorXd> tau,
                   BodyForces& forces) {
        if (held_) tau += held_->tau;
        if (contact_) contact_->computeForces(model, data, t, contactData_, &forces);
        for (const auto& load : loads_) load->addBodyForces(model, data, t, forces);
    };
}

std::vector<std::string> MuscleDrivenClosedLoop::stateNames() const {
    return muscles_->legacyStateNames();
}

std::vector<std::string> MuscleDrivenClosedLoop::excitationNames() const {
    std::vector<std::string> names;
    for (const auto& n : muscles_->muscles().names()) names.push_back(n + ".excitation");
    return names;
}

Eigen::VectorXd MuscleDrivenClosedLoop::initialState(const Eigen::VectorXd& q0,
                                                     const Eigen::VectorXd& u0) {
    return initialState(q0, u0, Eigen::VectorXd());
}

Eigen::VectorXd MuscleDrivenClosedLoop::initialState(const Eigen::VectorXd& q0,
                                                     const Eigen::VectorXd& u0,
                                                     const Eigen::VectorXd& activations) {
    const MuscleDrivenModel& m = *muscles_;
    checkSize("q0", q0.size(), m.nq());
    checkSize("u0", u0.size(), m.nu());
    const int nm = m.numMuscles();
    Eigen::VectorXd x = m.defaultState();
    x.head(m.nq()) = q0;
    x.segment(m.nq(), m.nu()) = u0;
    for (int i : m.lockedCoordinates()) x[m.nq() + i] = 0.0;
    Eigen::VectorXd a(nm);
    if (activations.size() == 0) {
        for (int i = 0; i < nm; ++i) a[i] = m.muscles().spec(i).defaultActivation;
    } else {
        checkSize("activations", activations.size(), nm);
        for (int i = 0; i < nm; ++i)
            if (!(activations[i] >= 0.0 && activations[i] <= 1.0))
                fail("muscle-driven closed loop: initial activation of muscle '",
                     m.muscles().names()[i], "' is ", activations[i], "; expected in [0, 1]");
        a = activations;
    }
    for (int i = 0; i < nm; ++i)
        if (m.activationIndex(i) >= 0) x[m.activationIndex(i)] = a[i];
    equilibrateMuscles(m, ws_, x, a);
    return x;
}

void MuscleDrivenClosedLoop::computeStateDerivative(double t, const Eigen::VectorXd& y,
                                                    const ControllerOutput& controls,
                                                    Eigen::VectorXd& ydot) {
    held_ = &controls;
    computeMuscleDrivenDerivative(*muscles_, ws_, t, y, controls.excitations, ydot, &hook_);
    held_ = nullptr;
}

}  // namespace neuromech
