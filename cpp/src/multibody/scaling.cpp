#include "neuromech/multibody/scaling.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
// Multiplies the output of a function by s (translation functions scale with segment length).
void scaleFunction(FunctionSpec& f, double s) {
    switch (f.type) {
        case FunctionSpec::Type::Constant:
            f.value *= s;
            break;
        case FunctionSpec::Type::Linear:
            f.slope *= s;
            f.intercept *= s;
            break;
        case FunctionSpec::Type::SimmSpline:
        case FunctionSpec::Type::NaturalCubicSpline:
            for (double& y : f.y) y *= s;
            break;
        case FunctionSpec::Type::Polynomial:
            for (double& c : f.coeffs) c *= s;
            break;
        case FunctionSpec::Type::Multiplier:
            f.scale *= s;
            break;
    }
}
}  // namespace

ModelSpec scaleModel(const ModelSpec& spec, const ScaleFactors& factors) {
    auto positive = [](double v, const std::string& what) {
        if (!std::isfinite(v) || v <= 0)
            fail(what, " scale factor is ", v, "; expected a finite value > 0");
    };
    positive(factors.length, "uniform length");
    positive(factors.mass, "uniform mass");
    for (const auto* m : {&factors.bodyLength, &factors.bodyMass})
        for (const auto& [name, v] : *m) {
            if (spec.findBody(name) < 0 && name != "ground")
                failIndex("scale factor given for body '", name, "', which is not in the model");
            positive(v, "body '" + name + "'");
        }
    auto lengthOf = [&](const std::string& body) {
        if (body == "ground") return 1.0;
        auto it = factors.bodyLength.find(body);
        return factors.length * (it == factors.bodyLength.end() ? 1.0 : it->second);
    };
    auto massOf = [&](const std::string& body) {
        auto it = factors.bodyMass.find(body);
        return factors.mass * (it == factors.bodyMass.end() ? 1.0 : it->second);
    };

    ModelSpec out = spec;
    for (BodySpec& b : out.bodies) {
        const double s = lengthOf(b.name), k = massOf(b.name);
        b.mass *= k;
        b.massCenter *= s;
        b.inertia *= k * s * s;
    }
    for (JointSpec& j : out.joints) {
        const double sp = lengthOf(j.parentFrame.body), sc = lengthOf(j.childFrame.body);
        j.parentFrame.translation *= sp;
        j.childFrame.translation *= sc;
        // CustomJoint translations are expressed in the parent frame: scale with the parent.
        // An axis whose function is the identity of its coordinate (LinearFunction 1, 0) is a
        // translational degree of freedom: the coordinate stays in meters and is not scaled
        // (as OpenSim's SpatialTransform::scale); its default value is scaled below.
        if (j.type == JointType::Custom)
            for (int a = 3; a < 6; ++a) {
                FunctionSpec& f = j.spatialTransform[a].function;
                const bool dof = f.type == FunctionSpec::Type::Linear && f.slope == 1.0 &&
                                 f.intercept == 0.0 &&
                                 j.spatialTransform[a].coordinates.size() == 1;
                if (!dof) scaleFunction(f, sp);
            }
        for (CoordinateSpec& c : j.coordinates)
            if (!c.rotational) {
                c.defaultValue *= sc;
                c.defaultSpeed *= sc;
            }
    }
    for (MarkerSpec& m : out.markers) m.location *= lengthOf(m.body);
    return out;
}

}  // namespace neuromech
