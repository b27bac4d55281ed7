#include "neuromech/contact/external_loads.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

ExternalLoads::ExternalLoads(const Model& model, const ExternalLoadsSpec& spec,
                             const TimeSeriesTable& table) {
    std::vector<int> columns;
    auto where = [&](const ExternalForceSpec& f) {
        return message(spec.sourceFile, ":", f.line, ": ExternalForce '", f.name, "'");
    };
    auto body = [&](const ExternalForceSpec& f, const std::string& name, const char* what) {
        for (int b = 0; b < model.numBodies(); ++b)
            if (model.bodyNames()[b] == name) return b;
        fail(where(f), " ", what, " '", name, "' is not a body of model '", model.name(), "'");
    };
    auto triple = [&](const ExternalForceSpec& f, const std::string& prefix, const char* what) {
        if (prefix.empty()) return -1;
        const int first = static_cast<int>(columns.size());
        for (const char* ax : {"x", "y", "z"}) {
            const std::string label = prefix + ax;
            int c = -1;
            for (int i = 0; i < table.numColumns(); ++i)
                if (table.labels[i] == label) c = i;
            if (c < 0)
                fail(where(f), " ", what, " identifier '", prefix, "': data file ",
                     table.sourceFile, " has no column '", label, "'");
            columns.push_back(c);
        }
        return first;
    };
    for (const ExternalForceSpec& f : spec.forces) {
        if (f.disabled) continue;
        Force F;
        F.name = f.name;
        F.body = body(f, f.appliedToBody, "applied_to_body");
        F.forceFrame = body(f, f.forceExpressedIn, "force_expressed_in_body");
        F.pointFrame = body(f, f.pointExpressedIn, "point_expressed_in_body");
        F.force = triple(f, f.forceIdentifier, "force");
        F.point = F.force >= 0 ? triple(f, f.pointIdentifier, "point") : -1;
        F.torque = triple(f, f.torqueIdentifier, "torque");
        forces_.push_back(F);
    }
    Eigen::MatrixXd y(table.numRows(), columns.size());
    for (size_t j = 0; j < columns.size(); ++j) y.col(j) = table.data.col(columns[j]);
    if (!y.allFinite()) fail(table.sourceFile, ": the load columns contain non-finite values");
    if (!columns.empty()) spline_ = NaturalCubicSpline(table.time, y);
    values_.resize(columns.size());
}

void ExternalLoads::addBodyForces(const Model& model, const Data& data, double t,
                                  BodyForces& out) const {
    if (out.rows() != model.numBodies())
        fail("addBodyForces: forces has ", out.rows(), " rows, expected ", model.numBodies());
    if (values_.size() == 0) return;
    spline_.evaluate(t, 0, values_);
    for (const Force& F : forces_) {
        const Eigen::Matrix3d R = calcBodyTransform(model, data, F.forceFrame).linear();
        Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
        Eigen::Vector3d pointInBody = Eigen::Vector3d::Zero();
        if (F.force >= 0) force = R * values_.segment<3>(F.force);
        if (F.torque >= 0) torque = R * values_.segment<3>(F.torque);
        if (F.point >= 0) {
            // Point given in its frame -> ground -> the applied-to body's frame.
            const Eigen::Vector3d pG = calcBodyTransform(model, data, F.pointFrame) *
                                       Eigen::Vector3d(values_.segment<3>(F.point));
            pointInBody = calcBodyTransform(model, data, F.body).inverse() * pG;
        }  // no point: the body origin, as OpenSim's ExternalForce
        addPointForce(model, data, out, F.body, pointInBody, force, torque);
    }
}

}  // namespace neuromech
