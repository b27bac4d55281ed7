#include "neuromech/contact/contact_force_jacobian.hpp"

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

ContactForceJacobianData::ContactForceJacobianData(const Model& model)
    : pointJacobian(Eigen::MatrixXd::Zero(3, model.nu())),
      centerJacobian(Eigen::MatrixXd::Zero(3, model.nu())),
      other(Eigen::MatrixXd::Zero(3, model.nu())),
      forceByPosition(Eigen::MatrixXd::Zero(3, model.nu())),
      forceByVelocity(Eigen::MatrixXd::Zero(3, model.nu())) {}

namespace {
// J [3 x nu] of the ground point `x` fixed to `body` minus that of the same point fixed to
// `base` (0 = ground: nothing to subtract).
void relativeJacobian(const Model& model, Data& data, int body, int base, const Eigen::Vector3d& x,
                      Eigen::MatrixXd& J, Eigen::MatrixXd& other) {
    const RigidBodyTreeData& k = data.tree;
    calcStationJacobian(model, data, body, k.R[body].transpose() * (x - k.p[body]), J);
    if (base != 0) {
        calcStationJacobian(model, data, base, k.R[base].transpose() * (x - k.p[base]), other);
        J -= other;
    }
}
}  // namespace

void computeContactForceJacobian(const Model& model, Data& data, const ContactSet& contact,
                                 double t, ContactForceJacobianData& w,
                                 Eigen::Ref<Eigen::MatrixXd> dQdq, Eigen::Ref<Eigen::MatrixXd> dQdu,
                                 Eigen::VectorXd* dQdt) {
    const int nu = model.nu();
    if (dQdq.rows() != nu || dQdq.cols() != nu || dQdu.rows() != nu || dQdu.cols() != nu)
        fail("computeContactForceJacobian: dQdq and dQdu must be ", nu, " x ", nu, ", got ",
             dQdq.rows(), " x ", dQdq.cols(), " and ", dQdu.rows(), " x ", dQdu.cols());
    if (contact.numBodies() != model.numBodies())
        fail("computeContactForceJacobian: the contact set was made for a model with ",
             contact.numBodies(), " bodies; '", model.name(), "' has ", model.numBodies());
    if (dQdt && dQdt->size() != nu)
        fail("computeContactForceJacobian: dQdt must have ", nu, " entries, got ", dQdt->size());
    dQdq.setZero();
    dQdu.setZero();
    if (dQdt) dQdt->setZero();
    const SupportSurfaceKinematics surface = contact.supportSurface().calcKinematics(t);
    constexpr double dx = 1e-7;  // [m]; depths are ~1e-4..1e-3 m
    constexpr double dv = 1e-7;  // [m/s]; transition velocities are ~1e-3..1e-1 m/s
    Eigen::Matrix3d byPosition, byVelocity;
    for (int i = 0; i < contact.numForces(); ++i) {
        const SphereHalfSpaceGeometry g = contact.calcGeometry(data, i, surface);
        const PointContactForce c = contact.calcForce(i, g);
        if (!c.active) continue;
        // dF/dx and dF/dv by central differences: translate the sphere's body, or add to its
        // velocity (every point of it moves, or moves faster, by the same amount).
        for (int j = 0; j < 3; ++j) {
            SphereHalfSpaceGeometry gp = g, gm = g;
            gp.center[j] += dx;
            gp.sphereMotion.origin[j] += dx;
            gm.center[j] -= dx;
            gm.sphereMotion.origin[j] -= dx;
            byPosition.col(j) =
                (contact.calcForce(i, gp).force - contact.calcForce(i, gm).force) / (2 * dx);
            gp = g;
            gm = g;
            gp.sphereMotion.velocity[j] += dv;
            gm.sphereMotion.velocity[j] -= dv;
            byVelocity.col(j) =
                (contact.calcForce(i, gp).force - contact.calcForce(i, gm).force) / (2 * dv);
        }
        const int body = contact.sphereBody(i), base = contact.halfSpaceBody(i);
        relativeJacobian(model, data, body, base, c.point, w.pointJacobian, w.other);
        relativeJacobian(model, data, body, base, g.center, w.centerJacobian, w.other);
        w.forceByPosition.noalias() = byPosition * w.centerJacobian;
        w.forceByVelocity.noalias() = byVelocity * w.pointJacobian;
        dQdq.noalias() += w.pointJacobian.transpose() * w.forceByPosition;
        dQdu.noalias() += w.pointJacobian.transpose() * w.forceByVelocity;
        if (dQdt && contact.onSupportSurface(i)) {
            // Moving the plane by v_s dt is moving the sphere by -v_s dt (relative motion).
            const Eigen::Vector3d dF =
                -(byPosition * surface.velocity + byVelocity * surface.acceleration);
            dQdt->noalias() += w.pointJacobian.transpose() * dF;
        }
    }
}

}  // namespace neuromech
