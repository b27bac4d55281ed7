#include "neuromech/multibody/kinematics.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

namespace {
void checkFinite(const char* what, VectorRef v, const Model& model) {
    for (int i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
            fail(what, "[", i, "] (coordinate '", model.coordinateNames()[i],
                 "') is not finite: ", v[i]);
}
void checkVelocity(const Data& data, const char* what) {
    if (!data.tree.velocityValid)
        fail(what, " needs velocities: call setState(q, u) after the last setPosition(q)");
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
    forwardKinematics(model.tree(), data.tree, data.q.data());
    data.state.set(data.q, nullptr);
}

void setState(const Model& model, Data& data, VectorRef q, VectorRef u) {
    checkSize("q", q.size(), model.nq());
    checkSize("u", u.size(), model.nu());
    checkFinite("q", q, model);
    checkFinite("u", u, model);
    data.q = q;
    data.u = u;
    forwardKinematics(model.tree(), data.tree, data.q.data());
    forwardVelocities(model.tree(), data.tree, data.q.data(), data.u.data());
    data.state.set(data.q, &data.u);
}

Eigen::Isometry3d calcBodyTransform(const Model& model, const Data& data, int body) {
    checkBody(model, body);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = data.tree.R[body];
    X.translation() = data.tree.p[body];
    return X;
}

Eigen::Vector3d calcStationPosition(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station) {
    checkBody(model, body);
    return data.tree.p[body] + data.tree.R[body] * station;
}

Eigen::Vector3d calcStationVelocity(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station) {
    checkBody(model, body);
    checkVelocity(data, "calcStationVelocity");
    return stationVelocity(data.tree, body, station);
}

void calcStationJacobian(const Model& model, Data& data, int body, const Eigen::Vector3d& station,
                         Eigen::MatrixXd& J) {
    checkBody(model, body);
    const int nu = model.nu();
    if (J.rows() != 3 || J.cols() != nu) J.resize(3, nu);
    stationJacobian(model.tree(), data.tree, body, station, J);
}

Eigen::Vector3d calcStationJdotU(const Model& model, const Data& data, int body,
                                 const Eigen::Vector3d& station) {
    checkBody(model, body);
    checkVelocity(data, "calcStationJdotU");
    return stationJdotU(data.tree, body, station);
}

void calcFrameJacobian(const Model& model, Data& data, int body, Eigen::MatrixXd& J) {
    checkBody(model, body);
    const int nu = model.nu();
    if (J.rows() != 6 || J.cols() != nu) J.resize(6, nu);
    frameJacobian(model.tree(), data.tree, body, J);
}

void computeMarkerPositions(const Model& model, Data& data) {
    const RigidBodyTreeData& t = data.tree;
    for (int k = 0; k < model.numMarkers(); ++k) {
        const int b = model.markerBody(k);
        data.markers.row(k) = (t.p[b] + t.R[b] * model.markerLocation(k)).transpose();
    }
}

void computeCenterOfMass(const Model& model, Data& data, bool withVelocity) {
    const double mtot = model.totalMass();
    if (!(mtot > 0)) fail("the model has zero total mass; its mass center is undefined");
    if (withVelocity) {
        checkVelocity(data, "computeCenterOfMass(withVelocity = true)");
        centerOfMass(model.tree(), data.tree, data.com, &data.comJacobian, &data.comVelocity,
                     &data.comJdotU);
    } else {
        centerOfMass(model.tree(), data.tree, data.com, &data.comJacobian, nullptr, nullptr);
        data.comVelocity.setZero();
        data.comJdotU.setZero();
    }
}

}  // namespace neuromech
