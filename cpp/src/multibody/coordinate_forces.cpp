#include "neuromech/multibody/coordinate_forces.hpp"

#include <cmath>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"
#include "neuromech/io/xml_element.hpp"

namespace neuromech {

namespace {

constexpr double kDegree = M_PI / 180.0;

// The model coordinate named by an element's <coordinate>.
int coordinateOf(const XmlElement& e, const std::vector<std::string>& names) {
    const std::string c = e.text("coordinate");
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == c) return static_cast<int>(i);
    fail(e.where, ": <coordinate> '", c, "' is not a coordinate of the model");
}

void require(bool ok, const std::string& where, const char* what, double value) {
    if (!ok) fail(where, ": ", what, ", found ", value);
}

}  // namespace

std::vector<std::string> CoordinateForces::elementNames() const {
    std::vector<std::string> names;
    for (const auto& p : limits) names.push_back(p.name);
    for (const auto& p : springs) names.push_back(p.name);
    for (const auto& p : expressions) names.push_back(p.name);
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

double calcExpressionCoordinateForce(const ExpressionCoordinateForceParams& p, double q,
                                     double qdot) {
    const double x[2] = {q, qdot};
    return p.expression.evaluate(x);
}

bool isCoordinateForce(const RawElementSpec& element) {
    return element.type == "CoordinateLimitForce" || element.type == "SpringGeneralizedForce" ||
           element.type == "ExpressionBasedCoordinateForce";
}

std::string coordinateForceCoordinate(const RawElementSpec& element) {
    pugi::xml_document doc;
    if (!doc.load_buffer(element.xml.data(), element.xml.size())) return "";
    return trimBlanks(doc.document_element().child("coordinate").text().get());
}

CoordinateForces readCoordinateForces(const ModelSpec& spec,
                                      const std::vector<std::string>& coordinateNames,
                                      const std::vector<bool>& rotational) {
    CoordinateForces out;
    for (const RawElementSpec& raw : spec.forces) {
        if (!isCoordinateForce(raw)) continue;
        pugi::xml_document doc;
        const XmlElement e = parseRawElement(doc, raw, spec);
        if (e.disabled()) continue;
        const std::string& where = e.where;
        const int c = coordinateOf(e, coordinateNames);
        if (raw.type == "ExpressionBasedCoordinateForce") {
            // OpenSim's default expression is "0.0"; its variables are q and qdot.
            const std::string text = e.text("expression");
            out.expressions.push_back(ExpressionCoordinateForceParams{
                raw.name, c, Expression(text.empty() ? "0.0" : text, {"q", "qdot"}, where),
                raw.line});
            continue;
        }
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
    for (const auto& p : forces.expressions) {
        if (!mask || (*mask)[k])
            out[p.coordinate] += calcExpressionCoordinateForce(p, q[p.coordinate], u[p.coordinate]);
        ++k;
    }
}

namespace {

// Central differences of one element's force f(q, qdot) in q and in qdot.
template <class F>
void addDiagonalJacobian(int c, double q, double u, const F& f, Eigen::Ref<Eigen::MatrixXd> dFdq,
                         Eigen::Ref<Eigen::MatrixXd> dFdu) {
    const double hq = 1e-6 * (1.0 + std::abs(q)), hu = 1e-6 * (1.0 + std::abs(u));
    dFdq(c, c) += (f(q + hq, u) - f(q - hq, u)) / (2.0 * hq);
    dFdu(c, c) += (f(q, u + hu) - f(q, u - hu)) / (2.0 * hu);
}

}  // namespace

void addCoordinateForceJacobian(const CoordinateForces& forces,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& u,
                                Eigen::Ref<Eigen::MatrixXd> dFdq,
                                Eigen::Ref<Eigen::MatrixXd> dFdu) {
    for (const auto& p : forces.limits)
        addDiagonalJacobian(
            p.coordinate, q[p.coordinate], u[p.coordinate],
            [&](double x, double v) { return calcCoordinateLimitForce(p, x, v); }, dFdq, dFdu);
    for (const auto& p : forces.springs)
        addDiagonalJacobian(
            p.coordinate, q[p.coordinate], u[p.coordinate],
            [&](double x, double v) { return calcSpringGeneralizedForce(p, x, v); }, dFdq, dFdu);
    for (const auto& p : forces.expressions)
        addDiagonalJacobian(
            p.coordinate, q[p.coordinate], u[p.coordinate],
            [&](double x, double v) { return calcExpressionCoordinateForce(p, x, v); }, dFdq, dFdu);
}

}  // namespace neuromech
