#include "neuromech/sim/closed_loop_simulation.hpp"

#include <cmath>
#include <optional>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/sim/rosenbrock2.hpp"

namespace neuromech {

const char* simulationStatusName(SimulationStatus s) {
    switch (s) {
        case SimulationStatus::Completed:
            return "completed";
        case SimulationStatus::Fell:
            return "fell";
        case SimulationStatus::BlewUp:
            return "blew_up";
        case SimulationStatus::IntegrationFailed:
            return "integration_failed";
        case SimulationStatus::ControllerFailed:
            return "controller_failed";
    }
    return "?";
}

const char* integrationMethodName(IntegrationMethod m) {
    switch (m) {
        case IntegrationMethod::DormandPrince45:
            return "dormand_prince45";
        case IntegrationMethod::Rosenbrock2:
            return "rosenbrock2";
    }
    return "?";
}

ClosedLoopSimulation::ClosedLoopSimulation(ModelPtr model,
                                           std::shared_ptr<const ContactSet> contact,
                                           std::shared_ptr<Controller> controller)
    : model_(std::move(model)),
      contact_(std::move(contact)),
      controller_(std::move(controller)),
      data_(*model_),
      contactJacobian_(*model_) {
    for (const JointSpec& j : model_->spec().joints)
        if (j.type == JointType::Ball || j.type == JointType::Free)
            fail("closed-loop simulation: joint '", j.name, "' of model '", model_->name(),
                 "' is a ", j.type == JointType::Ball ? "Ball" : "Free",
                 " joint, whose qdot differs from u; not supported yet (use a CustomJoint)");
    if (contact_) {
        if (contact_->numBodies() != model_->numBodies())
            fail("closed-loop simulation: the contact set was made for a model with ",
                 contact_->numBodies(), " bodies; '", model_->name(), "' has ",
                 model_->numBodies());
        contactData_ = contact_->makeData();
    }
    bodyForces_ = BodyForces::Zero(model_->numBodies(), 6);
    const int nu = model_->nu();
    for (auto* mat : {&implicitM_, &implicitMLocked_, &dQdq_, &dQdu_, &implicitS_})
        mat->setZero(nu, nu);
    implicitLU_ = Eigen::PartialPivLU<Eigen::MatrixXd>(nu);
    implicitLLT_ = Eigen::LLT<Eigen::MatrixXd>(nu);
    implicitRhs_.setZero(nu);
    implicitKu_.setZero(nu);
    dQdt_.setZero(nu);
}

const std::vector<int>& ClosedLoopSimulation::lockedCoordinates() const {
    static const std::vector<int> none;
    return none;
}

void ClosedLoopSimulation::prepareImplicit(double t, const Eigen::VectorXd& y, double gh,
                                           Eigen::VectorXd& ft) {
    const int nq = model_->nq(), nu = model_->nu();
    setState(*model_, data_, y.head(nq), y.segment(nq, nu));
    computeMassMatrix(*model_, data_);
    implicitM_ = data_.M;
    implicitGH_ = gh;
    implicitS_ = implicitM_;
    if (contact_) {
        computeContactForceJacobian(*model_, data_, *contact_, t, contactJacobian_, dQdq_, dQdu_,
                                    &dQdt_);
    } else {
        dQdq_.setZero();
        dQdu_.setZero();
    }
    // The passive coordinate forces (stiff joint limits) are implicit too.
    const CoordinateForces& passive = model_->coordinateForces();
    if (!passive.empty())
        addCoordinateForceJacobian(passive, y.head(nq), y.segment(nq, nu), dQdq_, dQdu_);
    if (contact_ || !passive.empty()) implicitS_ -= gh * dQdu_ + (gh * gh) * dQdq_;
    if (contact_) {
        // df/dt of the speeds: M^-1 dQ/dt over the free coordinates (locked ones stay at rest).
        implicitMLocked_ = implicitM_;
        for (int i : lockedCoordinates()) {
            implicitMLocked_.row(i).setZero();
            implicitMLocked_.col(i).setZero();
            implicitMLocked_(i, i) = 1.0;
            dQdt_[i] = 0.0;
        }
        implicitLLT_.compute(implicitMLocked_);
        implicitKu_ = implicitLLT_.solve(dQdt_);
        ft.segment(nq, nu) = implicitKu_;
    }
    // Locked coordinates keep zero speed: their rows and columns are the identity.
    for (int i : lockedCoordinates()) {
        implicitS_.row(i).setZero();
        implicitS_.col(i).setZero();
        implicitS_(i, i) = 1.0;
    }
    implicitLU_.compute(implicitS_);
}

void ClosedLoopSimulation::solveImplicit(Eigen::VectorXd& r) {
    const int nq = model_->nq(), nu = model_->nu();
    // (I - gh W) k = r with qdot = u: (M - gh dQ/du - gh^2 dQ/dq) k_u = M r_u + gh dQ/dq r_q,
    // then k_q = r_q + gh k_u; the other states explicit (k = r).
    implicitRhs_.noalias() = implicitM_ * r.segment(nq, nu);
    implicitRhs_.noalias() += implicitGH_ * (dQdq_ * r.head(nq));
    for (int i : lockedCoordinates()) implicitRhs_[i] = r[nq + i];
    implicitKu_ = implicitLU_.solve(implicitRhs_);
    r.segment(nq, nu) = implicitKu_;
    r.head(nq) += implicitGH_ * implicitKu_;
}

void ClosedLoopSimulation::addLoad(std::shared_ptr<const BodyLoad> load) {
    if (!load) fail("closed-loop simulation: addLoad needs a load, got null");
    loads_.push_back(std::move(load));
}

std::vector<std::string> ClosedLoopSimulation::stateNames() const {
    std::vector<std::string> names = model_->coordinateNames();
    for (const auto& c : model_->coordinateNames()) names.push_back(c + "_u");
    return names;
}

void ClosedLoopSimulation::computeStateDerivative(double t, const Eigen::VectorXd& y,
                                                  const ControllerOutput& controls,
                                                  Eigen::VectorXd& ydot) {
    const int nq = model_->nq(), nu = model_->nu();
    setState(*model_, data_, y.head(nq), y.segment(nq, nu));
    const BodyForces* ext = nullptr;
    if (contact_ || !loads_.empty()) {
        bodyForces_.setZero();
        if (contact_) contact_->computeForces(*model_, data_, t, contactData_, &bodyForces_);
        for (const auto& load : loads_) load->addBodyForces(*model_, data_, t, bodyForces_);
        if (!bodyForces_.allFinite()) {
            // A trial state far outside the valid range: let the integrator reject the step.
            ydot.setConstant(std::numeric_limits<double>::quiet_NaN());
            return;
        }
        ext = &bodyForces_;
    }
    computeForwardDynamics(*model_, data_, controls.tau, ext);
    ydot.head(nq) = y.segment(nq, nu);  // qdot = u (no Ball or Free joints)
    ydot.segment(nq, nu) = data_.qdd;
}

Eigen::VectorXd ClosedLoopSimulation::initialState(const Eigen::VectorXd& q0,
                                                   const Eigen::VectorXd& u0) {
    Eigen::VectorXd y(model_->nq() + model_->nu());
    y << q0, u0;
    return y;
}

std::vector<std::string> ClosedLoopSimulation::excitationNames() const {
    std::vector<std::string> names;
    for (int i = 0; i < numExcitations(); ++i) names.push_back(message("excitation_", i));
    return names;
}

ClosedLoopResult ClosedLoopSimulation::run(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                                           const ClosedLoopSettings& s) {
    checkSize("q0", q0.size(), model_->nq());
    checkSize("u0", u0.size(), model_->nu());
    return runFrom(initialState(q0, u0), s);
}

ClosedLoopResult ClosedLoopSimulation::runFrom(const Eigen::VectorXd& y0,
                                               const ClosedLoopSettings& s) {
    const Model& m = *model_;
    const int nq = m.nq(), nu = m.nu(), n = stateSize();
    checkSize("y0", y0.size(), n);
    if (!y0.allFinite()) fail("closed-loop simulation: the initial state is not finite");
    if (!(s.controlRate > 0) || !std::isfinite(s.controlRate))
        fail("closed-loop simulation: the control rate must be > 0 Hz, got ", s.controlRate);
    if (!(s.duration > 0) || !std::isfinite(s.duration))
        fail("closed-loop simulation: the duration must be > 0 s, got ", s.duration);
    if (s.recordEvery < 1)
        fail("closed-loop simulation: recordEvery must be >= 1, got ", s.recordEvery);
    int fallBody = -1;
    if (!s.fallBody.empty()) fallBody = m.bodyIndex(s.fallBody);
    int fallGroup = -1;
    if (!s.fallContactGroup.empty()) {
        if (!contact_)
            fail("closed-loop simulation: fallContactGroup '", s.fallContactGroup,
                 "' needs a contact set");
        const auto& groups = contact_->groupNames();
        for (size_t g = 0; g < groups.size(); ++g)
            if (groups[g] == s.fallContactGroup) fallGroup = static_cast<int>(g);
        if (fallGroup < 0) {
            std::string known;
            for (const auto& g : groups) known += (known.empty() ? "'" : ", '") + g + "'";
            fail("closed-loop simulation: fallContactGroup '", s.fallContactGroup,
                 "' is not a contact group; the groups are ", known);
        }
        if (!(s.fallContactTime > 0) || !std::isfinite(s.fallContactTime))
            fail("closed-loop simulation: fallContactTime must be > 0 s, got ", s.fallContactTime);
    }
    double unloadedSince = -1.0;  // time since when the fall contact group carries no load
    const Eigen::Vector3d up = m.gravity().norm() > 0 ? Eigen::Vector3d(-m.gravity().normalized())
                                                      : Eigen::Vector3d::UnitY();
    const std::string ctrlName = controller_ ? controller_->name() : "none";
    if (controller_) controller_->initialize(m);

    ClosedLoopResult r;
    // Columns.
    auto& cols = r.columns;
    cols.push_back("time");
    for (const auto& c : m.coordinateNames()) cols.push_back(c);
    for (const auto& c : m.coordinateNames()) cols.push_back(c + "_u");
    for (const auto& c : m.coordinateNames()) cols.push_back(c + "_tau");
    const int ne = numExcitations();
    for (const auto& e : excitationNames()) cols.push_back(e);
    const std::vector<std::string> names = stateNames();
    const int nextra = n - nq - nu;  // states after q and u (activations, fiber states)
    for (int i = 0; i < nextra; ++i) cols.push_back(names[nq + nu + i]);
    const char* xyz[] = {"_x", "_y", "_z"};
    if (contact_) {
        for (const auto& g : contact_->groupNames()) {
            for (const char* what : {"_force", "_moment", "_cop"})
                for (const char* a : xyz) cols.push_back(g + what + a);
        }
        for (const char* what : {"surface_position", "surface_velocity", "surface_acceleration"})
            for (const char* a : xyz) cols.push_back(std::string(what) + a);
    }
    for (const char* a : xyz) cols.push_back(std::string("com") + a);
    // The controller's own signals (e.g. task positions and references).
    const std::vector<std::string> signalNames =
        controller_ ? controller_->signalNames() : std::vector<std::string>();
    for (const auto& nm : signalNames) cols.push_back(nm);
    const int nsig = static_cast<int>(signalNames.size());
    Eigen::VectorXd sig = Eigen::VectorXd::Zero(nsig);
    const int ncol = static_cast<int>(cols.size());

    const double dt = 1.0 / s.controlRate;
    const long ticks = static_cast<long>(std::ceil(s.duration * s.controlRate - 1e-9));
    const long maxRecords = ticks / s.recordEvery + 2;
    r.values.resize(maxRecords, ncol);
    long nrec = 0;

    Eigen::VectorXd y = y0;
    ControllerOutput controls;
    controls.tau = Eigen::VectorXd::Zero(nu);
    controls.excitations = Eigen::VectorXd::Zero(ne);
    Eigen::VectorXd qk(nq), uk(nu);
    const bool implicit = s.method == IntegrationMethod::Rosenbrock2;
    std::optional<DormandPrince45> explicitIntegrator;
    std::optional<Rosenbrock2> implicitIntegrator;
    if (implicit)
        implicitIntegrator.emplace(n, s.integrator);
    else
        explicitIntegrator.emplace(n, s.integrator);
    const LinearlyImplicitSystem implicitSystem{
        [this](double tt, const Eigen::VectorXd& yy, double gh, Eigen::VectorXd& ft) {
            prepareImplicit(tt, yy, gh, ft);
        },
        [this](Eigen::VectorXd& rr) { solveImplicit(rr); }};
    std::vector<double> reportTimes(1);
    // Made once: a std::function built per tick would allocate in the loop.
    const OdeFunction derivative = [&](double tt, const Eigen::VectorXd& yy, Eigen::VectorXd& yd) {
        computeStateDerivative(tt, yy, controls, yd);
    };
    const ReportFunction noReport = [](double, const Eigen::VectorXd&) {};

    auto record = [&](double t) {
        auto row = r.values.row(nrec);
        int c = 0;
        row[c++] = t;
        row.segment(c, nq) = y.head(nq).transpose();
        c += nq;
        row.segment(c, nu) = y.segment(nq, nu).transpose();
        c += nu;
        row.segment(c, nu) = controls.tau.transpose();
        c += nu;
        row.segment(c, ne) = controls.excitations.transpose();
        c += ne;
        row.segment(c, nextra) = y.tail(nextra).transpose();
        c += nextra;
        if (contact_) {
            for (int g = 0; g < contact_->numGroups(); ++g) {
                row.segment<3>(c) = contactData_.groupForce.row(g);
                row.segment<3>(c + 3) = contactData_.groupMoment.row(g);
                row.segment<3>(c + 6) = contactData_.groupCenterOfPressure.row(g);
                c += 9;
            }
            row.segment<3>(c) = contactData_.surface.position.transpose();
            row.segment<3>(c + 3) = contactData_.surface.velocity.transpose();
            row.segment<3>(c + 6) = contactData_.surface.acceleration.transpose();
            c += 9;
        }
        computeCenterOfMass(m, data_, false);
        row.segment<3>(c) = data_.com.transpose();
        c += 3;
        if (nsig > 0) {
            controller_->signals(sig);
            row.segment(c, nsig) = sig.transpose();
        }
        ++nrec;
    };
    auto finish = [&](SimulationStatus st, std::string msg, double t) {
        r.status = st;
        r.message = std::move(msg);
        r.endTime = t;
        r.values.conservativeResize(nrec, ncol);
        r.finalQ = y.head(nq);
        r.finalU = y.segment(nq, nu);
        r.finalState = y;
        return r;
    };

    for (long k = 0;; ++k) {
        const double t = k == ticks ? s.duration : k * dt;
        // Kinematics and contact at the tick, then the controller (zero-order hold until t + dt).
        qk = y.head(nq);
        uk = y.segment(nq, nu);
        setState(m, data_, qk, uk);
        if (contact_) contact_->computeForces(m, data_, t, contactData_, nullptr);
        if (controller_) {
            controls.tau.setZero();
            controls.excitations.setZero();
            ControllerInput in;
            in.time = t;
            in.model = &m;
            in.data = &data_;
            in.q = &qk;
            in.u = &uk;
            in.contact = contact_ ? &contactData_ : nullptr;
            try {
                controller_->compute(in, controls);
            } catch (const std::exception& e) {
                return finish(
                    SimulationStatus::ControllerFailed,
                    message("controller '", ctrlName, "' failed at t = ", t, " s: ", e.what()), t);
            }
            if (controls.tau.size() != nu || controls.excitations.size() != ne)
                return finish(SimulationStatus::ControllerFailed,
                              message("controller '", ctrlName, "' returned ", controls.tau.size(),
                                      " torques and ", controls.excitations.size(),
                                      " excitations; expected ", nu, " and ", ne),
                              t);
            for (int i = 0; i < nu; ++i)
                if (!std::isfinite(controls.tau[i]))
                    return finish(
                        SimulationStatus::ControllerFailed,
                        message("controller '", ctrlName, "' returned ", controls.tau[i],
                                " for coordinate '", m.coordinateNames()[i], "' at t = ", t, " s"),
                        t);
            for (int i = 0; i < ne; ++i)
                if (!std::isfinite(controls.excitations[i]))
                    return finish(SimulationStatus::ControllerFailed,
                                  message("controller '", ctrlName, "' returned ",
                                          controls.excitations[i], " for excitation ", i, " ('",
                                          cols[1 + nq + 2 * nu + i], "') at t = ", t, " s"),
                                  t);
        }
        if (k % s.recordEvery == 0 || k == ticks) record(t);
        if (fallGroup >= 0) {
            const Eigen::Vector3d f = contactData_.groupForce.row(fallGroup).transpose();
            if (up.dot(f) < 1.0) {
                if (unloadedSince < 0) unloadedSince = t;
                if (t - unloadedSince >= s.fallContactTime - 1e-12) {
                    // The unloaded time in whole ticks (t - unloadedSince carries rounding).
                    const double unloaded = std::round((t - unloadedSince) / dt) * dt;
                    return finish(SimulationStatus::Fell,
                                  message("contact group '", s.fallContactGroup,
                                          "' has carried no load since t = ", unloadedSince, " s (",
                                          unloaded, " s at t = ", t, " s)"),
                                  t);
                }
            } else {
                unloadedSince = -1.0;
            }
        }
        if (fallBody >= 0) {
            const double h = up.dot(data_.tree.p[fallBody]);
            if (h < s.fallHeight)
                return finish(SimulationStatus::Fell,
                              message("body '", s.fallBody, "' fell to ", h, " m (below ",
                                      s.fallHeight, " m) at t = ", t, " s"),
                              t);
        }
        if (k == ticks) break;
        const double tNext = k + 1 == ticks ? s.duration : (k + 1) * dt;
        reportTimes[0] = tNext;
        const IntegratorStats& st =
            implicit ? implicitIntegrator->stats() : explicitIntegrator->stats();
        try {
            if (implicit)
                implicitIntegrator->integrate(derivative, implicitSystem, t, y, reportTimes,
                                              noReport, names);
            else
                explicitIntegrator->integrate(derivative, t, y, reportTimes, noReport, names);
        } catch (const SimulationError& e) {
            r.steps += st.accepted;
            r.rejected += st.rejected;
            r.evaluations += st.evaluations;
            return finish(
                e.index() >= 0 ? SimulationStatus::BlewUp : SimulationStatus::IntegrationFailed,
                e.what(), t);
        } catch (const std::exception& e) {
            // A kernel refused the state (e.g. non-finite contact forces): the run blew up.
            r.steps += st.accepted;
            r.rejected += st.rejected;
            r.evaluations += st.evaluations;
            return finish(
                SimulationStatus::BlewUp,
                message("simulation blew up between t = ", t, " s and ", tNext, " s: ", e.what()),
                t);
        }
        r.steps += st.accepted;
        r.rejected += st.rejected;
        r.evaluations += st.evaluations;
        // Resume with the last accepted step (capped: a landing step can be short).
        const double resume = std::max(st.lastStep, s.integrator.initialStep);
        if (implicit)
            implicitIntegrator->setInitialStep(resume);
        else
            explicitIntegrator->setInitialStep(resume);
    }
    return finish(SimulationStatus::Completed, "", s.duration);
}

}  // namespace neuromech
