#include "neuromech/multibody/coordinate_forces.hpp"

#include <cmath>
#include <cstdlib>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {

constexpr double kDegree = M_PI / 180.0;

std::string trimmed(const char* s) {
    std::string t(s);
    const auto b = t.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return t.substr(b, t.find_last_not_of(" \t\r\n") - b + 1);
}

// One raw ForceSet element: its properties, with "file:line: Type 'name'" in messages.
struct ForceElement {
    pugi::xml_node node;
    std::string where;

    std::string text(const char* tag) const { return trimmed(node.child(tag).text().get()); }
    double number(const char* tag, double def) const {
        const std::string t = text(tag);
        if (t.empty()) return def;
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end) fail(where, ": <", tag, "> holds '", t, "', not a number");
        if (!std::isfinite(v)) fail(where, ": <", tag, "> must be finite, found ", t);
        return v;
    }
    bool off() const { return text("appliesForce") == "false" || text("isDisabled") == "true"; }
    int coordinate(const std::vector<std::string>& names) const {
        const std::string c = text("coordinate");
        for (size_t i = 0; i < names.size(); ++i)
            if (names[i] == c) return static_cast<int>(i);
        fail(where, ": <coordinate> '", c, "' is not a coordinate of the model");
    }
};

void require(bool ok, const std::string& where, const char* what, double value) {
    if (!ok) fail(where, ": ", what, ", found ", value);
}

}  // namespace

std::vector<std::string> CoordinateForces::elementNames() const {
    std::vector<std::string> names;
    for (const auto& p : limits) names.push_back(p.name);
    for (const auto& p : springs) names.push_back(p.name);
    return names;
}

double calcQuinticStep(double x) {
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

double calcCoordinateLimitForce(const CoordinateLimitForceParams& p, double q, double qdot) {
    // OpenSim's CoordinateLimitForce::calcLimitForce, with its Simbody step functions written out.
    const double up = calcQuinticStep((q - p.upperLimit) / p.transition);
    const double low = calcQuinticStep((p.lowerLimit - q) / p.transition);
    return -p.upperStiffness * up * (q - p.upperLimit) +
           p.lowerStiffness * low * (p.lowerLimit - q) - p.damping * (up + low) * qdot;
}

double calcSpringGeneralizedForce(const SpringGeneralizedForceParams& p, double q, double qdot) {
    return -p.stiffness * (q - p.restLength) - p.viscosity * qdot;
}

bool isCoordinateForce(const RawElementSpec& element) {
    return element.type == "CoordinateLimitForce" || element.type == "SpringGeneralizedForce";
}

std::string coordinateForceCoordinate(const RawElementSpec& element) {
    pugi::xml_document doc;
    if (!doc.load_buffer(element.xml.data(), element.xml.size())) return "";
    return trimmed(doc.document_element().child("coordinate").text().get());
}

CoordinateForces readCoordinateForces(const ModelSpec& spec,
                                      const std::vector<std::string>& coordinateNames,
                                      const std::vector<bool>& rotational) {
    CoordinateForces out;
    for (const RawElementSpec& raw : spec.forces) {
        if (!isCoordinateForce(raw)) continue;
        const std::string where =
            (spec.sourceFile.empty() ? std::string("<model>") : spec.sourceFile) + ":" +
            std::to_string(raw.line) + ": " + raw.type + " '" + raw.name + "'";
        pugi::xml_document doc;
        if (!doc.load_buffer(raw.xml.data(), raw.xml.size()))
            fail(where, ": the element's XML could not be parsed");
        const ForceElement e{doc.document_element(), where};
        if (e.off()) continue;
        const int c = e.coordinate(coordinateNames);
        if (raw.type == "SpringGeneralizedForce") {
            SpringGeneralizedForceParams p;
            p.name = raw.name;
            p.coordinate = c;
            p.line = raw.line;
            p.stiffness = e.number("stiffness", 0.0);
            p.restLength = e.number("rest_length", 0.0);
            p.viscosity = e.number("viscosity", 0.0);
            out.springs.push_back(p);
            continue;
        }
        // The file's limits and transition are in degrees, stiffness and damping per degree, for
        // rotational coordinates (OpenSim's _w); translational ones are in meters.
        const double w = rotational[c] ? kDegree : 1.0;
        CoordinateLimitForceParams p;
        p.name = raw.name;
        p.coordinate = c;
        p.line = raw.line;
        const double kUp = e.number("upper_stiffness", 1.0),
                     kLow = e.number("lower_stiffness", 1.0);
        const double damping = e.number("damping", 0.001), transition = e.number("transition", 0.1);
        // OpenSim divides by both stiffnesses (the damping's onset), so zero is not allowed.
        require(kUp > 0, where, "upper_stiffness must be > 0", kUp);
        require(kLow > 0, where, "lower_stiffness must be > 0", kLow);
        require(damping >= 0, where, "damping must be >= 0", damping);
        require(transition > 0, where, "transition must be > 0", transition);
        p.upperStiffness = kUp / w;
        p.lowerStiffness = kLow / w;
        p.damping = damping / w;
        p.transition = transition * w;
        p.upperLimit = e.number("upper_limit", 0.0) * w;
        p.lowerLimit = e.number("lower_limit", 0.0) * w;
        if (p.lowerLimit > p.upperLimit)
            fail(where, ": lower_limit ", p.lowerLimit / w, " is above upper_limit ",
                 p.upperLimit / w);
        out.limits.push_back(p);
    }
    return out;
}

void addCoordinateForces(const CoordinateForces& forces, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& u,
                         Eigen::Ref<Eigen::VectorXd> out, const std::vector<bool>* mask) {
    if (mask)
        checkSize("coordinate force mask", static_cast<Eigen::Index>(mask->size()), forces.size());
    int k = 0;
    for (const auto& p : forces.limits) {
        if (!mask || (*mask)[k])
            out[p.coordinate] += calcCoordinateLimitForce(p, q[p.coordinate], u[p.coordinate]);
        ++k;
    }
    for (const auto& p : forces.springs) {
        if (!mask || (*mask)[k])
            out[p.coordinate] += calcSpringGeneralizedForce(p, q[p.coordinate], u[p.coordinate]);
        ++k;
    }
}

}  // namespace neuromech
