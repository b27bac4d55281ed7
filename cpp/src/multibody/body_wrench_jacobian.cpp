#include "neuromech/multibody/body_wrench_jacobian.hpp"

#include <cassert>

namespace neuromech {

// Featherstone (2008) sec. 5.3: tau_k = S_k . f summed over the bodies outboard of joint k; for
// one loaded body that is S_k . w along its chain to ground.
void addBodyWrenchGeneralizedForces(const Model& model, const Data& data, int body,
                                    const Vector6d& w, Eigen::Ref<Eigen::VectorXd> out) {
    assert(body >= 0 && body < model.numBodies() && out.size() == model.nu());
    const RigidBodyTree& tree = model.tree();
    const Matrix6Xd& S = data.tree.S;
    for (int b = body; b > 0;) {
        const TreeJoint& j = tree.joint(b);
        for (int k = j.uStart; k < j.uStart + j.nu; ++k) out[k] += S.col(k).dot(w);
        b = j.parent;
    }
}

}  // namespace neuromech
