#include "neuromech/multibody/data.hpp"

#include <Simbody.h>

namespace neuromech {

SimbodyState::SimbodyState(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& u)
    : model_(&model), state_(model.defaultState()), q_(q), u_(u), dirty_(true), velocity_(true) {}

void SimbodyState::set(const Eigen::VectorXd& q, const Eigen::VectorXd* u) {
    q_ = q;  // sizes fixed at construction: no allocation
    velocity_ = u != nullptr;
    if (u) u_ = *u;
    dirty_ = true;
}

void SimbodyState::sync() const {
    SimTK::Vector& sq = state_.updQ();
    for (int i = 0; i < model_->nq(); ++i) sq[model_->stateQIndex(i)] = q_[i];
    SimTK::Vector& su = state_.updU();
    for (int i = 0; i < model_->nu(); ++i) su[i] = u_[i];
    model_->system().realize(state_, velocity_ ? SimTK::Stage::Velocity : SimTK::Stage::Position);
    dirty_ = false;
}

Data::Data(const Model& model) : tree(model.tree()) {
    const int nu = model.nu(), nb = model.numBodies();
    q = model.defaultQ();
    u = model.defaultU();
    state = SimbodyState(model, q, u);
    M.setZero(nu, nu);
    bias.setZero(nu);
    gravity.setZero(nu);
    tau.setZero(nu);
    qdd.setZero(nu);
    markers.setZero(model.numMarkers(), 3);
    com.setZero();
    comVelocity.setZero();
    comJdotU.setZero();
    comJacobian.setZero(3, nu);
    bodyForces.setZero(nb, 6);
    generalizedForces.setZero(nu);
    scratch.setZero(nu);
    sbTmp.resize(nu);
    sbTmp = 0;
    sbBodyForces.resize(model.matter().getNumBodies());
    sbBodyForces.setToZero();
    // Start at the default pose and speeds.
    forwardKinematics(model.tree(), tree, q.data());
    forwardVelocities(model.tree(), tree, q.data(), u.data());
}

}  // namespace neuromech
