// Support-consistent prioritized whole-body control (Sentis 2007; Sentis, Park & Khatib 2010).
#include "neuromech/control/support_consistent.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "neuromech/control/operational_space.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

std::vector<int> floatingBaseDofs(const Model& model) {
    std::vector<int> dofs;
    const RigidBodyTree& tree = model.tree();
    for (int b : tree.order()) {
        const TreeJoint& j = tree.joint(b);
        if (j.parent != 0) continue;
        for (int k = j.uStart; k < j.uStart + j.nu; ++k) dofs.push_back(k);
    }
    return dofs;
}

SupportConsistentControl::SupportConsistentControl(const Model& model,
                                                   std::vector<ContactPoint> contacts,
                                                   const std::vector<int>& taskDims,
                                                   const std::vector<int>& unactuated,
                                                   const PsdInverseOptions& options)
    : nu_(model.nu()), contacts_(std::move(contacts)), dims_(taskDims), options_(options) {
    if (taskDims.empty()) fail("SupportConsistentControl: no tasks");
    for (size_t i = 0; i < contacts_.size(); ++i) {
        const ContactPoint& c = contacts_[i];
        if (c.body < 1 || c.body >= model.numBodies())
            failIndex("SupportConsistentControl: contact point ", i, " has body index ", c.body,
                      " out of range [1, ", model.numBodies(), ")");
        if (!c.station.allFinite())
            fail("SupportConsistentControl: contact point ", i, " is not finite");
    }
    std::vector<bool> unact(nu_, false);
    for (int k : unactuated) {
        if (k < 0 || k >= nu_)
            failIndex("SupportConsistentControl: unactuated index ", k, " out of range [0, ", nu_,
                      ")");
        if (unact[k])
            fail("SupportConsistentControl: unactuated coordinate '", model.coordinateNames()[k],
                 "' listed twice");
        unact[k] = true;
    }
    for (int k = 0; k < nu_; ++k)
        if (!unact[k]) act_.push_back(k);
    na_ = static_cast<int>(act_.size());
    if (na_ == 0) fail("SupportConsistentControl: no actuated DoF");
    const int nc = static_cast<int>(contacts_.size());
    const int ms = 3 * nc;
    active_.assign(nc, true);
    contactInverse_ = PsdInverse(ms);
    phiInverseWs_ = PsdInverse(na_);
    rec_ = TaskPriorityRecursion(na_, taskDims);
    int maxm = 0;
    for (int m : taskDims) maxm = std::max(maxm, m);
    using M = Eigen::MatrixXd;
    using V = Eigen::VectorXd;
    Js_ = M::Zero(ms, nu_);
    Ls_ = M::Zero(ms, ms);
    LsInv_ = M::Zero(ms, ms);
    XsL_ = M::Zero(nu_, ms);
    Ns_ = M::Identity(nu_, nu_);
    UXs_ = M::Zero(na_, ms);
    UXsL_ = M::Zero(na_, ms);
    phi_ = M::Zero(na_, na_);
    phiInv_ = M::Zero(na_, na_);
    JsX_ = M::Zero(ms, maxm);
    jsdu_ = V::Zero(ms);
    vs_ = V::Zero(ms);
    dpos_.assign(contacts_.size(), Eigen::Vector3d::Zero());
    fs0_ = V::Zero(ms);
    fsAll_ = V::Zero(ms);
    rs_ = V::Zero(ms);
    UXsG_ = V::Zero(ms);
    qdd0_ = V::Zero(nu_);
    qdd_ = V::Zero(nu_);
    tau_ = V::Zero(nu_);
    forces_ = V::Zero(ms);
    offS_ = 1;
    offA_ = 1 + ms;
    int cols = offA_ + na_;
    for (int m : taskDims) {
        offT_.push_back(cols);
        cols += m;
    }
    B_ = RowMatrixXd::Zero(nu_, cols);
    for (size_t t = 0; t < taskDims.size(); ++t) {
        order_.push_back(static_cast<int>(t));
        psiT_.emplace_back(M::Zero(na_, taskDims[t]));
        jstar_.emplace_back(M::Zero(taskDims[t], na_));
        c_.emplace_back(V::Zero(taskDims[t]));
    }
}

void SupportConsistentControl::setContactActive(const std::vector<bool>& active) {
    if (active.size() != active_.size())
        fail("setContactActive: ", active.size(), " flags for ", active_.size(), " contact points");
    std::copy(active.begin(), active.end(), active_.begin());
}

void SupportConsistentControl::setPriorityOrder(const std::vector<int>& order) {
    checkPriorityOrder(order, static_cast<int>(dims_.size()));
    std::copy(order.begin(), order.end(), order_.begin());
}

void SupportConsistentControl::setSupportDamping(const Eigen::Vector3d& damping) {
    if (!(damping.array() >= 0).all() || !damping.allFinite())
        fail(
            "SupportConsistentControl: support damping must be finite and >= 0 [1/s] about each "
            "ground axis, got (",
            damping[0], ", ", damping[1], ", ", damping[2], ")");
    damping_ = damping;
}

void SupportConsistentControl::compute(const Model& model, Data& data,
                                       const std::vector<Task*>& tasks,
                                       const std::vector<Eigen::VectorXd>& xdd) {
    const int k = static_cast<int>(dims_.size());
    if (static_cast<int>(tasks.size()) != k || static_cast<int>(xdd.size()) != k)
        fail("SupportConsistentControl: ", tasks.size(), " tasks and ", xdd.size(),
             " accelerations given; expected ", k);
    for (int t = 0; t < k; ++t) {
        if (!tasks[t] || tasks[t]->dim() != dims_[t] || tasks[t]->nu() != nu_)
            fail("SupportConsistentControl: task ", t, " must have dimension ", dims_[t], " on ",
                 nu_, " speeds");
        checkSize("desired task acceleration", xdd[t].size(), dims_[t]);
    }
    computeControlDynamics(model, data);
    const RigidBodyTree& tree = model.tree();
    const RigidBodyTreeData& td = data.tree;

    // Contact Jacobian and Jsdot u of the points in contact.
    int ns = 0;
    for (size_t i = 0; i < contacts_.size(); ++i) {
        if (!active_[i]) continue;
        const ContactPoint& c = contacts_[i];
        stationJacobian(tree, td, c.body, c.station, Js_.middleRows(ns, 3));
        jsdu_.segment<3>(ns) = stationJdotU(td, c.body, c.station);
        ns += 3;
    }
    if ((damping_.array() > 0).any() && ns > 0) {
        // Baumgarte: the support's angular velocity w (least squares over the points' velocities
        // relative to their mean, v_i - vbar = w x d_i, d_i = r_i - rbar) braked about each
        // ground axis: desired point accelerations a_i = alpha x d_i, alpha = -D .* w, entering
        // as -(Jsdot u - a_i). A translating platform carrying the foot is not resisted.
        auto v = vs_.head(ns);
        v.noalias() = Js_.topRows(ns) * data.u;
        Eigen::Vector3d vbar = Eigen::Vector3d::Zero(), rbar = Eigen::Vector3d::Zero();
        const double n = static_cast<double>(ns / 3);
        int r = 0;
        for (size_t i = 0; i < contacts_.size(); ++i) {
            if (!active_[i]) continue;
            dpos_[i] = calcStationPosition(model, data, contacts_[i].body, contacts_[i].station);
            rbar += dpos_[i];
            vbar += v.segment<3>(r);
            r += 3;
        }
        rbar /= n;
        vbar /= n;
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        r = 0;
        for (size_t i = 0; i < contacts_.size(); ++i) {
            if (!active_[i]) continue;
            const Eigen::Vector3d d = dpos_[i] - rbar;
            A += d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose();
            b += d.cross(v.segment<3>(r) - vbar);
            r += 3;
        }
        // Pseudo-inverse (fixed size, no allocation): with fewer than three non-collinear points
        // the rotation about their line is not seen, and is left undamped.
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
        const Eigen::Vector3d& lam = eig.eigenvalues();
        const double tol = 1e-12 * std::max(1.0, lam.cwiseAbs().maxCoeff());
        Eigen::Vector3d inv = Eigen::Vector3d::Zero();
        for (int c = 0; c < 3; ++c)
            if (lam[c] > tol) inv[c] = 1.0 / lam[c];
        const Eigen::Vector3d w =
            eig.eigenvectors() * inv.asDiagonal() * (eig.eigenvectors().transpose() * b);
        const Eigen::Vector3d alpha = -damping_.cwiseProduct(w);
        r = 0;
        for (size_t i = 0; i < contacts_.size(); ++i) {
            if (!active_[i]) continue;
            jsdu_.segment<3>(r) -= alpha.cross(dpos_[i] - rbar);
            r += 3;
        }
    }
    ns_ = ns;
    auto Js = Js_.topRows(ns);
    auto Ls = Ls_.topLeftCorner(ns, ns);
    auto XsL = XsL_.leftCols(ns);
    auto UXs = UXs_.leftCols(ns);
    auto UXsL = UXsL_.leftCols(ns);

    // One solve for all right-hand sides: y = M^-1 (b + g), Xs = M^-1 Js^T, Xa = M^-1 U^T and
    // X_t = M^-1 J_t^T.
    for (int t = 0; t < k; ++t) tasks[t]->update(model, data);
    B_.col(0) = data.bias + data.gravity;
    B_.middleCols(offS_, ns) = Js.transpose();
    B_.middleCols(offA_, na_).setZero();
    for (int i = 0; i < na_; ++i) B_(act_[i], offA_ + i) = 1.0;
    for (int t = 0; t < k; ++t)
        B_.middleCols(offT_[t], dims_[t]) = tasks[t]->jacobian().transpose();
    solveMassMatrixRowMajor(model, data, B_);
    const auto y = B_.col(0);
    const auto Xs = B_.middleCols(offS_, ns);
    const auto Xa = B_.middleCols(offA_, na_);

    // Lambda_s = (Js Xs)^+; Jsbar = Xs Lambda_s; Ns = I - Jsbar Js.
    auto LsInv = LsInv_.topLeftCorner(ns, ns);
    LsInv.noalias() = Js * Xs;
    contactRank_ = contactInverse_.compute(LsInv, Ls, options_);
    XsL.noalias() = Xs * Ls;
    Ns_.setIdentity();
    Ns_.noalias() -= XsL * Js;
    // Free support-consistent motion (Gamma = 0): Fs0 = Lambda_s (Js y - Jsdot u),
    // qdd0 = -y + Xs Fs0.
    auto rs = rs_.head(ns);
    auto fs0 = fs0_.head(ns);
    rs = -jsdu_.head(ns);
    rs.noalias() += Js * y;
    fs0.noalias() = Ls * rs;
    qdd0_ = -y;
    qdd0_.noalias() += Xs * fs0;

    // Phi* = U Ns M^-1 U^T = U M^-1 U^T - (U Xs) Lambda_s (U Xs)^T.
    for (int i = 0; i < na_; ++i) {
        phi_.row(i) = Xa.row(act_[i]);
        UXs.row(i) = Xs.row(act_[i]);
        UXsL.row(i) = XsL.row(act_[i]);
    }
    phi_.noalias() -= UXsL * UXs.transpose();
    phiRank_ = phiInverseWs_.compute(phi_, phiInv_, options_);

    // Tasks: Psi^T = U Ns M^-1 J^T = U (X - Jsbar (Js X)), X = M^-1 J^T; J* = Psi Phi*^+;
    // c = Jdot u + J qdd0.
    for (int t = 0; t < k; ++t) {
        const Task& task = *tasks[t];
        const int m = dims_[t];
        auto X = B_.middleCols(offT_[t], m);
        auto JsX = JsX_.topLeftCorner(ns, m);
        JsX.noalias() = Js * X;
        X.noalias() -= XsL * JsX;  // now Ns M^-1 J^T
        for (int i = 0; i < na_; ++i) psiT_[t].row(i) = X.row(act_[i]);
        jstar_[t].noalias() = psiT_[t].transpose() * phiInv_;
        c_[t] = task.jdotU();
        c_[t].noalias() += task.jacobian() * qdd0_;
    }
    rec_.reset();
    for (int t : order_) rec_.addTask(t, jstar_[t], psiT_[t], c_[t], xdd[t], options_);

    // Torques, contact forces, accelerations.
    const Eigen::VectorXd& gamma = rec_.gamma();
    tau_.setZero();
    for (int i = 0; i < na_; ++i) tau_[act_[i]] = gamma[i];
    auto g = UXsG_.head(ns);
    g.noalias() = UXs.transpose() * gamma;  // Js M^-1 U^T Gamma
    auto fs = fsAll_.head(ns);
    fs = fs0;
    fs.noalias() -= Ls * g;
    qdd_ = qdd0_;
    qdd_.noalias() += B_.middleCols(offA_, na_) * gamma;
    qdd_.noalias() -= XsL * g;
    forces_.setZero();
    int r = 0;
    for (size_t i = 0; i < contacts_.size(); ++i) {
        if (!active_[i]) continue;
        forces_.segment<3>(3 * static_cast<int>(i)) = fs.segment<3>(r);
        r += 3;
    }
}

}  // namespace neuromech
