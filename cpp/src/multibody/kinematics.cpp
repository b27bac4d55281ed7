#include "neuromech/multibody/kinematics.hpp"

#include <Simbody.h>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"

namespace neuromech {

namespace {
void checkFinite(const char* what, VectorRef v, const Model& model) {
    for (int i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
            fail(what, "[", i, "] (coordinate '", model.coordinateNames()[i], "') is not finite: ",
                 v[i]);
}
void checkBody(const Model& model, int body) {
    if (body < 0 || body >= model.numBodies())
        failIndex("body index ", body, " out of range [0, ", model.numBodies(), ")");
}
}  // namespace

void setPosition(const Model& model, Data& data, VectorRef q) {
    checkSize("q", q.size(), model.nq());
    checkFinite("q", q, model);
    data.q = q;
    SimTK::Vector& sq = data.state.updQ();
    for (int i = 0; i < model.nq(); ++i) sq[model.stateQIndex(i)] = q[i];
    model.system().realize(data.state, SimTK::Stage::Position);
}

void setState(const Model& model, Data& data, VectorRef q, VectorRef u) {
    checkSize("u", u.size(), model.nu());
    checkFinite("u", u, model);
    setPosition(model, data, q);
    data.u = u;
    SimTK::Vector& su = data.state.updU();
    for (int i = 0; i < model.nu(); ++i) su[i] = u[i];
    model.system().realize(data.state, SimTK::Stage::Velocity);
}

Eigen::Isometry3d calcBodyTransform(const Model& model, const Data& data, int body) {
    checkBody(model, body);
    return fromSimTK(model.mobilizedBody(body).getBodyTransform(data.state));
}

Eigen::Vector3d calcStationPosition(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station) {
    checkBody(model, body);
    return fromSimTK(
        model.mobilizedBody(body).findStationLocationInGround(data.state, toSimTK(station)));
}

Eigen::Vector3d calcStationVelocity(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station) {
    checkBody(model, body);
    return fromSimTK(
        model.mobilizedBody(body).findStationVelocityInGround(data.state, toSimTK(station)));
}

void calcStationJacobian(const Model& model, Data& data, int body, const Eigen::Vector3d& station,
                         Eigen::MatrixXd& J) {
    checkBody(model, body);
    const int nu = model.nu();
    if (J.rows() != 3 || J.cols() != nu) J.resize(3, nu);
    // Row form: J^T e_k for each direction through the O(n) transpose operator.
    SimTK::Vector_<SimTK::Vec3> f(1);
    const SimTK::MobilizedBodyIndex mb = model.mobilizedBody(body).getMobilizedBodyIndex();
    for (int k = 0; k < 3; ++k) {
        f[0] = SimTK::Vec3(0);
        f[0][k] = 1.0;
        model.matter().multiplyByStationJacobianTranspose(data.state, mb, toSimTK(station), f[0],
                                                           data.sbTmp);
        for (int i = 0; i < nu; ++i) J(k, i) = data.sbTmp[i];
    }
}

Eigen::Vector3d calcStationJdotU(const Model& model, const Data& data, int body,
                                 const Eigen::Vector3d& station) {
    checkBody(model, body);
    return fromSimTK(model.matter().calcBiasForStationJacobian(
        data.state, model.mobilizedBody(body).getMobilizedBodyIndex(), toSimTK(station)));
}

void calcFrameJacobian(const Model& model, Data& data, int body, Eigen::MatrixXd& J) {
    checkBody(model, body);
    const int nu = model.nu();
    if (J.rows() != 6 || J.cols() != nu) J.resize(6, nu);
    const SimTK::MobilizedBodyIndex mb = model.mobilizedBody(body).getMobilizedBodyIndex();
    for (int k = 0; k < 6; ++k) {
        SimTK::SpatialVec F(SimTK::Vec3(0), SimTK::Vec3(0));
        F[k / 3][k % 3] = 1.0;
        model.matter().multiplyByFrameJacobianTranspose(data.state, mb, SimTK::Vec3(0), F,
                                                         data.sbTmp);
        for (int i = 0; i < nu; ++i) J(k, i) = data.sbTmp[i];
    }
}

void computeMarkerPositions(const Model& model, Data& data) {
    for (int k = 0; k < model.numMarkers(); ++k)
        data.markers.row(k) =
            calcStationPosition(model, data, model.markerBody(k), model.markerLocation(k)).transpose();
}

void computeCenterOfMass(const Model& model, Data& data, bool withVelocity) {
    const double mtot = model.totalMass();
    if (!(mtot > 0)) fail("the model has zero total mass; its mass center is undefined");
    const int nb = model.numBodies(), nu = model.nu();
    data.com.setZero();
    data.comJacobian.setZero(3, nu);
    data.comVelocity.setZero();
    data.comJdotU.setZero();
    for (int b = 1; b < nb; ++b) {
        const double w = model.bodyMass(b) / mtot;
        if (w == 0) continue;
        const Eigen::Vector3d c = model.bodyMassCenter(b);
        data.com += w * calcStationPosition(model, data, b, c);
        if (withVelocity) data.comVelocity += w * calcStationVelocity(model, data, b, c);
    }
    // Row k of the CoM Jacobian is J_com^T e_k = sum_b w_b J_b^T e_k: the generalized force of
    // forces w_b e_k at every body's mass center, one O(n) multi-station pass per direction
    // (instead of three passes per body). sbComBodies/sbComStations hold bodies 1..nb-1 in order;
    // sbJSDotu is the force scratch here, then the per-body Jdot*u below.
    SimTK::Vector_<SimTK::Vec3>& f = data.sbJSDotu;
    for (int k = 0; k < 3; ++k) {
        for (int b = 1; b < nb; ++b) {
            f[b - 1] = SimTK::Vec3(0);
            f[b - 1][k] = model.bodyMass(b) / mtot;
        }
        model.matter().multiplyByStationJacobianTranspose(data.state, data.sbComBodies,
                                                          data.sbComStations, f, data.sbTmp);
        for (int i = 0; i < nu; ++i) data.comJacobian(k, i) = data.sbTmp[i];
    }
    if (withVelocity) {
        model.matter().calcBiasForStationJacobian(data.state, data.sbComBodies, data.sbComStations,
                                                  data.sbJSDotu);
        for (int b = 1; b < nb; ++b)
            data.comJdotU += (model.bodyMass(b) / mtot) * fromSimTK(data.sbJSDotu[b - 1]);
    }
}

}  // namespace neuromech
