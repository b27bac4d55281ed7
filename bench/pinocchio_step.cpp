// Pinocchio side of bench/bench_control.py, in C++: the support-consistent three-task step of
// cpp/src/control/support_consistent.cpp with Pinocchio's kernels (forward kinematics, joint and
// frame Jacobians, frame accelerations, nonLinearEffects, computeMinverse, CoM Jacobian) and dense
// Eigen algebra. Built by the bench script against the PyPI `pin` wheel's headers and library;
// reads the model the script saved (Pinocchio text serialization) and the states, prints the
// median step time [ns] and the torques/contact forces at every state.
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <vector>

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
// Pseudo-inverse of a symmetric PSD matrix (Cholesky when full rank, eigen-decomposition else).
MatrixXd pinvPsd(const MatrixXd& A, double tol = 1e-10) {
    Eigen::LLT<MatrixXd> llt(A);
    const double maxd = A.diagonal().maxCoeff();
    if (llt.info() == Eigen::Success &&
        llt.matrixL().toDenseMatrix().diagonal().minCoeff() > std::sqrt(tol * maxd))
        return llt.solve(MatrixXd::Identity(A.rows(), A.cols()));
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(A);
    VectorXd w = es.eigenvalues();
    for (int i = 0; i < w.size(); ++i) w[i] = w[i] > tol * w.maxCoeff() ? 1.0 / w[i] : 0.0;
    return es.eigenvectors() * w.asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::cerr << "usage: pinocchio_step MODEL.txt STATES.txt REPEATS\n";
        return 2;
    }
    pinocchio::Model model;
    model.loadFromText(argv[1]);
    pinocchio::Data data(model);
    std::ifstream in(argv[2]);
    int np, na;
    in >> np >> na;
    std::vector<int> act(na);
    for (int& a : act) in >> a;
    const int nv = model.nv;
    std::vector<VectorXd> Q(np, VectorXd(model.nq)), U(np, VectorXd(nv)), X(np, VectorXd(9));
    for (int i = 0; i < np; ++i) {
        for (int k = 0; k < model.nq; ++k) in >> Q[i][k];
        for (int k = 0; k < nv; ++k) in >> U[i][k];
        for (int k = 0; k < 9; ++k) in >> X[i][k];
    }
    const int repeats = std::atoi(argv[3]);
    std::vector<pinocchio::FrameIndex> contacts;
    for (const char* n : {"contact0", "contact1", "contact2"})
        contacts.push_back(model.getFrameId(n));
    const auto swing = model.getFrameId("swing"), torso = model.getFrameId("torso");
    const auto W = pinocchio::LOCAL_WORLD_ALIGNED;
    const VectorXd zero = VectorXd::Zero(nv);
    MatrixXd J6(6, nv), Js(9, nv), Jc(3, nv);
    VectorXd gamma(na), fs(9);

    auto step = [&](const VectorXd& q, const VectorXd& v, const VectorXd& xdd) {
        pinocchio::forwardKinematics(model, data, q, v, zero);
        pinocchio::computeJointJacobians(model, data, q);
        pinocchio::updateFramePlacements(model, data);
        const VectorXd nle = pinocchio::nonLinearEffects(model, data, q, v);
        pinocchio::computeMinverse(model, data, q);
        data.Minv.triangularView<Eigen::StrictlyLower>() =
            data.Minv.transpose().triangularView<Eigen::StrictlyLower>();
        const MatrixXd& Minv = data.Minv;
        Jc = pinocchio::jacobianCenterOfMass(model, data, false);
        pinocchio::centerOfMass(model, data, pinocchio::ACCELERATION, false);
        const Eigen::Vector3d ac = data.acom[0];
        VectorXd jsd(9);
        for (int k = 0; k < 3; ++k) {
            J6.setZero();
            pinocchio::getFrameJacobian(model, data, contacts[k], W, J6);
            Js.middleRows(3 * k, 3) = J6.topRows(3);
            jsd.segment<3>(3 * k) =
                pinocchio::getFrameClassicalAcceleration(model, data, contacts[k], W).linear();
        }
        J6.setZero();
        pinocchio::getFrameJacobian(model, data, swing, W, J6);
        const MatrixXd Jf = J6.topRows(3);
        const Eigen::Vector3d af =
            pinocchio::getFrameClassicalAcceleration(model, data, swing, W).linear();
        J6.setZero();
        pinocchio::getFrameJacobian(model, data, torso, W, J6);
        const MatrixXd Jt = J6.bottomRows(3);
        const Eigen::Vector3d at = pinocchio::getFrameAcceleration(model, data, torso, W).angular();

        const VectorXd y = Minv * nle;
        const MatrixXd Xs = Minv * Js.transpose();
        const MatrixXd Ls = pinvPsd(Js * Xs);
        const MatrixXd XsL = Xs * Ls;
        const VectorXd fs0 = Ls * (Js * y - jsd);
        const VectorXd qdd0 = -y + Xs * fs0;
        MatrixXd phi(na, na), UXs(na, 9), UXsL(na, 9);
        for (int i = 0; i < na; ++i) {
            for (int j = 0; j < na; ++j) phi(i, j) = Minv(act[i], act[j]);
            UXs.row(i) = Xs.row(act[i]);
            UXsL.row(i) = XsL.row(act[i]);
        }
        phi -= UXsL * UXs.transpose();
        const MatrixXd phinv = pinvPsd(phi);
        MatrixXd N = MatrixXd::Identity(na, na);
        gamma.setZero();
        const MatrixXd* Js_[3] = {&Jc, &Jf, &Jt};
        const Eigen::Vector3d jdu[3] = {ac, af, at};
        for (int t = 0; t < 3; ++t) {
            const MatrixXd& J = *Js_[t];
            MatrixXd Xt = Minv * J.transpose();
            Xt -= XsL * (Js * Xt);
            MatrixXd psiT(na, 3);
            for (int i = 0; i < na; ++i) psiT.row(i) = Xt.row(act[i]);
            const MatrixXd jstar = psiT.transpose() * phinv;
            const VectorXd c = jdu[t] + J * qdd0;
            const MatrixXd wjpt = N * psiT;
            const MatrixXd jp = jstar * N;
            const MatrixXd lam = pinvPsd(jstar * wjpt);
            const VectorXd f = lam * (xdd.segment<3>(3 * t) - c - psiT.transpose() * gamma);
            gamma += jp.transpose() * f;
            N -= (wjpt * lam) * jp;
        }
        fs = fs0 - Ls * (UXs.transpose() * gamma);
    };

    using Clock = std::chrono::steady_clock;
    std::vector<double> ns;
    for (int i = 0; i < np; ++i) step(Q[i], U[i], X[i]);  // warm-up
    for (int r = 0; r < repeats; ++r)
        for (int i = 0; i < np; ++i) {
            const auto t0 = Clock::now();
            step(Q[i], U[i], X[i]);
            ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
        }
    std::sort(ns.begin(), ns.end());
    std::cout.precision(17);
    std::cout << "median_ns " << ns[ns.size() / 2] << " q25_ns " << ns[ns.size() / 4] << " q75_ns "
              << ns[3 * ns.size() / 4] << "\n";
    for (int i = 0; i < np; ++i) {
        step(Q[i], U[i], X[i]);
        std::cout << "gamma";
        for (int k = 0; k < na; ++k) std::cout << " " << gamma[k];
        std::cout << "\nfs";
        for (int k = 0; k < 9; ++k) std::cout << " " << fs[k];
        std::cout << "\n";
    }
}
