#include "neuromech/muscle/muscle_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"
#include "neuromech/io/xml_element.hpp"
#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/path_reader.hpp"
#include "neuromech/muscle/thelen2003.hpp"

namespace neuromech {

const char* muscleModelName(MuscleModel m) {
    switch (m) {
        case MuscleModel::Thelen2003:
            return "Thelen2003Muscle";
        case MuscleModel::Millard2012Equilibrium:
            return "Millard2012EquilibriumMuscle";
        case MuscleModel::DeGrooteFregly2016:
            return "DeGrooteFregly2016Muscle";
    }
    return "?";
}

MuscleSpec defaultMuscleSpec(MuscleModel model) {
    MuscleSpec s;  // the field initializers are Thelen2003Muscle's defaults
    s.model = model;
    s.type = muscleModelName(model);
    s.maximumPennationAngle = std::acos(0.1);
    switch (model) {
        case MuscleModel::Thelen2003:
            break;
        case MuscleModel::Millard2012Equilibrium:
            s.activationTimeConstant = 0.010;
            s.deactivationTimeConstant = 0.040;
            s.minimumActivation = 0.01;
            s.fiberDamping = 0.1;
            break;
        case MuscleModel::DeGrooteFregly2016:
            s.activationTimeConstant = 0.015;
            s.deactivationTimeConstant = 0.060;
            s.defaultActivation = 0.5;
            s.minimumActivation = 0.0;
            s.fiberDamping = 0.0;
            break;
    }
    return s;
}

const std::vector<MuscleNumberProperty>& muscleNumberProperties(MuscleModel model,
                                                                const std::string& object) {
    static const std::vector<MuscleNumberProperty> thelen = {
        {"FmaxTendonStrain", &MuscleSpec::fMaxTendonStrain},
        {"FmaxMuscleStrain", &MuscleSpec::fMaxMuscleStrain},
        {"KshapeActive", &MuscleSpec::kShapeActive},
        {"KshapePassive", &MuscleSpec::kShapePassive},
        {"Af", &MuscleSpec::af},
        {"Flen", &MuscleSpec::flen},
        {"fv_linear_extrap_threshold", &MuscleSpec::fvLinearExtrapThreshold},
        {"maximum_pennation_angle", &MuscleSpec::maximumPennationAngle},
        {"minimum_activation", &MuscleSpec::minimumActivation},
        {"default_fiber_length", &MuscleSpec::defaultFiberLength},
    };
    static const std::vector<MuscleNumberProperty> millard = {
        {"fiber_damping", &MuscleSpec::fiberDamping},
        {"maximum_pennation_angle", &MuscleSpec::maximumPennationAngle},
        {"minimum_activation", &MuscleSpec::minimumActivation},
        {"default_fiber_length", &MuscleSpec::defaultFiberLength},
    };
    static const std::vector<MuscleNumberProperty> millardActiveForceLength = {
        {"min_norm_active_fiber_length", &MuscleSpec::activeForceLengthMinNormActiveFiberLength},
        {"transition_norm_fiber_length", &MuscleSpec::activeForceLengthTransitionNormFiberLength},
        {"max_norm_active_fiber_length", &MuscleSpec::activeForceLengthMaxNormActiveFiberLength},
        {"shallow_ascending_slope", &MuscleSpec::activeForceLengthShallowAscendingSlope},
        {"minimum_value", &MuscleSpec::activeForceLengthMinimumValue},
    };
    static const std::vector<MuscleNumberProperty> millardForceVelocity = {
        {"concentric_slope_at_vmax", &MuscleSpec::forceVelocityConcentricSlopeAtVmax},
        {"concentric_slope_near_vmax", &MuscleSpec::forceVelocityConcentricSlopeNearVmax},
        {"isometric_slope", &MuscleSpec::forceVelocityIsometricSlope},
        {"eccentric_slope_at_vmax", &MuscleSpec::forceVelocityEccentricSlopeAtVmax},
        {"eccentric_slope_near_vmax", &MuscleSpec::forceVelocityEccentricSlopeNearVmax},
        {"max_eccentric_velocity_force_multiplier",
         &MuscleSpec::forceVelocityMaxEccentricMultiplier},
        {"concentric_curviness", &MuscleSpec::forceVelocityConcentricCurviness},
        {"eccentric_curviness", &MuscleSpec::forceVelocityEccentricCurviness},
    };
    static const std::vector<MuscleNumberProperty> degroote = {
        {"default_normalized_tendon_force", &MuscleSpec::defaultNormalizedTendonForce},
        {"active_force_width_scale", &MuscleSpec::activeForceWidthScale},
        {"fiber_damping", &MuscleSpec::fiberDamping},
        {"passive_fiber_strain_at_one_norm_force", &MuscleSpec::passiveFiberStrainAtOneNormForce},
        {"tendon_strain_at_one_norm_force", &MuscleSpec::tendonStrainAtOneNormForce},
    };
    static const std::vector<MuscleNumberProperty> none;
    switch (model) {
        case MuscleModel::Thelen2003:
            return object.empty() ? thelen : none;
        case MuscleModel::Millard2012Equilibrium:
            if (object.empty()) return millard;
            if (object == "ActiveForceLengthCurve") return millardActiveForceLength;
            if (object == "ForceVelocityCurve") return millardForceVelocity;
            return none;
        case MuscleModel::DeGrooteFregly2016:
            return object.empty() ? degroote : none;
    }
    return none;
}

bool isSupportedMuscleType(const std::string& t) {
    return t == "Thelen2003Muscle" || t == "Millard2012EquilibriumMuscle" ||
           t == "DeGrooteFregly2016Muscle";
}

namespace {

// A property element's text, or "" when the element is absent or empty (OpenSim writes unset
// optional properties as empty elements).
std::string text(const pugi::xml_node& parent, const char* name) {
    return XmlElement{parent, ""}.text(name);
}

struct Props {
    pugi::xml_node node;
    std::string where;  // "file:line: Type 'name'" (+ " <Curve>")

    bool has(const char* name) const { return !text(node, name).empty(); }
    double number(const char* name, double def) const {
        const std::string t = text(node, name);
        return t.empty() ? def : parseXmlNumber(t, where, name);
    }
    bool boolean(const char* name, bool def) const {
        std::string t = text(node, name);
        if (t.empty()) return def;
        std::transform(t.begin(), t.end(), t.begin(),
                       [](unsigned char c) { return std::tolower(c); });
        if (t == "true" || t == "1") return true;
        if (t == "false" || t == "0") return false;
        fail(where, ": <", name, "> holds '", t, "', not true or false");
    }
    std::string string(const char* name, const std::string& def) const {
        const std::string t = text(node, name);
        return t.empty() ? def : t;
    }
    /// Reads each listed property into its field, in order; an absent one leaves the field as is.
    void numbers(const std::vector<MuscleNumberProperty>& fields, MuscleSpec& s) const {
        for (const MuscleNumberProperty& f : fields) s.*f.field = number(f.name, s.*f.field);
    }
    Props child(const char* name) const {
        return Props{node.child(name), where + " <" + name + ">"};
    }
};

// Millard's FiberForceLengthCurve and TendonForceLengthCurve: three optional properties, all
// given or all absent (OpenSim then uses fitted values).
void optionalTriple(const Props& p, const char* n1, const char* n2, const char* n3, double& v1,
                    double& v2, double& v3, double d1, double d2, double d3) {
    const int given = int(p.has(n1)) + int(p.has(n2)) + int(p.has(n3));
    if (given == 0) {
        v1 = d1;
        v2 = d2;
        v3 = d3;
    } else if (given == 3) {
        v1 = p.number(n1, d1);
        v2 = p.number(n2, d2);
        v3 = p.number(n3, d3);
    } else {
        fail(p.where, ": ", n1, ", ", n2, " and ", n3, " must all be given or all be absent");
    }
}

void checkCommon(const MuscleSpec& s, const std::string& where) {
    auto require = [&](bool ok, const char* prop, const char* what, double v) {
        if (!ok) fail(where, ": ", prop, " ", what, ", found ", v);
    };
    require(s.maxIsometricForce >= 0, "max_isometric_force", "must be >= 0", s.maxIsometricForce);
    require(s.optimalFiberLength > 0, "optimal_fiber_length", "must be > 0", s.optimalFiberLength);
    require(s.tendonSlackLength > 0, "tendon_slack_length", "must be > 0", s.tendonSlackLength);
    require(s.maxContractionVelocity > 0, "max_contraction_velocity", "must be > 0",
            s.maxContractionVelocity);
    require(s.pennationAngleAtOptimal >= 0 && s.pennationAngleAtOptimal < M_PI / 2,
            "pennation_angle_at_optimal", "must be in [0, pi/2) rad", s.pennationAngleAtOptimal);
}

}  // namespace

MuscleSpec readMuscleXml(const std::string& xml, const std::string& where, int formatVersion) {
    pugi::xml_document doc;
    if (!doc.load_buffer(xml.data(), xml.size()))
        fail(where, ": the element's XML could not be parsed");
    pugi::xml_node el = doc.document_element();
    const std::string type = el.name();
    MuscleModel model = MuscleModel::Thelen2003;
    if (type == "Thelen2003Muscle")
        model = MuscleModel::Thelen2003;
    else if (type == "Millard2012EquilibriumMuscle")
        model = MuscleModel::Millard2012Equilibrium;
    else if (type == "DeGrooteFregly2016Muscle")
        model = MuscleModel::DeGrooteFregly2016;
    else
        fail(where, ": unsupported muscle type <", type,
             ">; supported: Thelen2003Muscle, Millard2012EquilibriumMuscle, "
             "DeGrooteFregly2016Muscle");

    MuscleSpec s = defaultMuscleSpec(model);
    s.name = el.attribute("name").value();
    Props p{el, where};
    // OpenSim Muscle and PathActuator.
    if (p.has("appliesForce"))
        s.appliesForce = p.boolean("appliesForce", true);
    else if (p.has("isDisabled"))
        s.appliesForce = !p.boolean("isDisabled", false);
    s.maxIsometricForce = p.number("max_isometric_force", s.maxIsometricForce);
    s.optimalFiberLength = p.number("optimal_fiber_length", s.optimalFiberLength);
    s.tendonSlackLength = p.number("tendon_slack_length", s.tendonSlackLength);
    const char* pennationTag = (formatVersion <= 20301 && !p.has("pennation_angle_at_optimal"))
                                   ? "pennation_angle"
                                   : "pennation_angle_at_optimal";
    s.pennationAngleAtOptimal = p.number(pennationTag, s.pennationAngleAtOptimal);
    s.maxContractionVelocity = p.number("max_contraction_velocity", s.maxContractionVelocity);
    s.ignoreTendonCompliance = p.boolean("ignore_tendon_compliance", s.ignoreTendonCompliance);
    s.ignoreActivationDynamics =
        p.boolean("ignore_activation_dynamics", s.ignoreActivationDynamics);
    s.activationTimeConstant = p.number("activation_time_constant", s.activationTimeConstant);
    s.deactivationTimeConstant = p.number("deactivation_time_constant", s.deactivationTimeConstant);
    s.defaultActivation = p.number("default_activation", s.defaultActivation);
    checkCommon(s, where);

    switch (model) {
        case MuscleModel::Thelen2003:
            p.numbers(muscleNumberProperties(MuscleModel::Thelen2003), s);
            break;
        case MuscleModel::Millard2012Equilibrium: {
            p.numbers(muscleNumberProperties(MuscleModel::Millard2012Equilibrium), s);
            const Props fal = p.child("ActiveForceLengthCurve");
            fal.numbers(muscleNumberProperties(MuscleModel::Millard2012Equilibrium,
                                               "ActiveForceLengthCurve"),
                        s);
            const Props fv = p.child("ForceVelocityCurve");
            fv.numbers(
                muscleNumberProperties(MuscleModel::Millard2012Equilibrium, "ForceVelocityCurve"),
                s);
            const Props fpe = p.child("FiberForceLengthCurve");
            s.fiberForceLengthStrainAtZeroForce =
                fpe.number("strain_at_zero_force", s.fiberForceLengthStrainAtZeroForce);
            s.fiberForceLengthStrainAtOneNormForce =
                fpe.number("strain_at_one_norm_force", s.fiberForceLengthStrainAtOneNormForce);
            optionalTriple(
                fpe, "stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness",
                s.fiberForceLengthStiffnessAtLowForce, s.fiberForceLengthStiffnessAtOneNormForce,
                s.fiberForceLengthCurviness, 0.2,
                2.0 /
                    (s.fiberForceLengthStrainAtOneNormForce - s.fiberForceLengthStrainAtZeroForce),
                0.75);
            const Props fse = p.child("TendonForceLengthCurve");
            s.tendonStrainAtOneNormForce =
                fse.number("strain_at_one_norm_force", s.tendonStrainAtOneNormForce);
            optionalTriple(fse, "stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness",
                           s.tendonForceLengthStiffnessAtOneNormForce,
                           s.tendonForceLengthNormForceAtToeEnd, s.tendonForceLengthCurviness,
                           1.375 / s.tendonStrainAtOneNormForce, 2.0 / 3.0, 0.5);
            break;
        }
        case MuscleModel::DeGrooteFregly2016:
            p.numbers(muscleNumberProperties(MuscleModel::DeGrooteFregly2016), s);
            s.ignorePassiveFiberForce =
                p.boolean("ignore_passive_fiber_force", s.ignorePassiveFiberForce);
            s.tendonComplianceDynamicsMode =
                p.string("tendon_compliance_dynamics_mode", s.tendonComplianceDynamicsMode);
            s.activationDynamicsSmoothing =
                p.number("activation_dynamics_smoothing", s.activationDynamicsSmoothing);
            break;
    }
    s.path = readPathXml(xml, where);
    return s;
}

std::vector<MuscleSpec> readMuscles(const ModelSpec& spec) {
    std::vector<MuscleSpec> out;
    const std::string file = spec.sourceFile.empty() ? std::string("<model>") : spec.sourceFile;
    for (const RawElementSpec& f : spec.forces) {
        if (f.type.find("Muscle") == std::string::npos) continue;  // actuators, contact, ligaments
        const std::string prefix = message(file, ":", f.line, ": ");
        const std::string where = message(prefix, f.type, " '", f.name, "'");
        if (!isSupportedMuscleType(f.type))
            fail(where,
                 ": unsupported muscle type; supported: Thelen2003Muscle, "
                 "Millard2012EquilibriumMuscle, DeGrooteFregly2016Muscle");
        MuscleSpec s = readMuscleXml(f.xml, where, spec.formatVersion);
        s.line = f.line;
        try {  // the model-specific checks (curve parameters, OpenSim's property bounds)
            switch (s.model) {
                case MuscleModel::Thelen2003:
                    (void)Thelen2003Muscle(s);
                    break;
                case MuscleModel::Millard2012Equilibrium:
                    (void)Millard2012Muscle(s);
                    break;
                case MuscleModel::DeGrooteFregly2016:
                    (void)DeGroote2016Muscle(s);
                    break;
            }
        } catch (const std::invalid_argument& e) {
            fail(prefix, e.what());
        }
        out.push_back(std::move(s));
    }
    return out;
}

}  // namespace neuromech
