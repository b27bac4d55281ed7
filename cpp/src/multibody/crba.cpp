// Mass matrix of the rigid-body tree by the composite-rigid-body algorithm and its sparse
// L^T D L factorization (Featherstone 2008, sec. 6.2 and 6.5), in ground coordinates.
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

void compositeRigidBody(const RigidBodyTree& tree, RigidBodyTreeData& d,
                        Eigen::Ref<Eigen::MatrixXd> M) {
    // In ground coordinates composite inertias add without transforms; M_ij = S_i^T Ic_j S_j for
    // i an ancestor (or self) of j (Featherstone 2008, sec. 6.2).
    updateBodyInertias(tree, d);
    const std::vector<int>& order = tree.order();
    for (int b : order) d.composite[b] = d.inertia[b];
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int b = *it;
        const TreeJoint& j = tree.joint(b);
        if (j.nu > 0) {
            for (int k = j.uStart; k < j.uStart + j.nu; ++k) {
                const Vector6d F = d.composite[b] * d.S.col(k);
                for (int a = b; a > 0; a = tree.joint(a).parent) {
                    const TreeJoint& ja = tree.joint(a);
                    for (int i = ja.uStart; i < ja.uStart + ja.nu; ++i) {
                        const double mik = d.S.col(i).dot(F);
                        M(i, k) = mik;
                        M(k, i) = mik;
                    }
                }
            }
        }
        if (j.parent > 0) d.composite[j.parent] += d.composite[b];
    }
}

void factorMassMatrix(const RigidBodyTree& tree, RigidBodyTreeData& d, const Eigen::MatrixXd& M) {
    // L^T D L factorization with the DoF parent array lambda (Featherstone 2008, sec. 6.5):
    // fill-in stays inside the ancestor pattern, so only (k, lambda^n(k)) entries are touched.
    const std::vector<int>& lambda = tree.dofParent();
    Eigen::MatrixXd& H = d.LD;
    H = M;
    const int n = tree.nu();
    for (int k = n - 1; k >= 0; --k) {
        const double Dk = H(k, k);
        for (int i = lambda[k]; i >= 0; i = lambda[i]) {
            const double a = H(k, i) / Dk;
            for (int j = i; j >= 0; j = lambda[j]) H(i, j) -= a * H(k, j);
            H(k, i) = a;
        }
    }
    d.factorValid = true;
}

void solveMassMatrix(const RigidBodyTree& tree, const RigidBodyTreeData& d,
                     Eigen::Ref<Eigen::VectorXd> x) {
    // M = L^T D L: solve L^T y = x (leaves to root), y /= D, then L x = y (root to leaves).
    const std::vector<int>& lambda = tree.dofParent();
    const Eigen::MatrixXd& L = d.LD;
    const int n = tree.nu();
    for (int i = n - 1; i >= 0; --i)
        for (int j = lambda[i]; j >= 0; j = lambda[j]) x[j] -= L(i, j) * x[i];
    for (int i = 0; i < n; ++i) x[i] /= L(i, i);
    for (int i = 0; i < n; ++i)
        for (int j = lambda[i]; j >= 0; j = lambda[j]) x[i] -= L(i, j) * x[j];
}

}  // namespace neuromech
