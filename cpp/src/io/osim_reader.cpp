#include "neuromech/io/osim_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <set>
#include <sstream>

#include "neuromech/core/error.hpp"
#include "neuromech/io/xml_element.hpp"
#include "neuromech/multibody/frame_math.hpp"

namespace neuromech {

namespace {

// OpenSim upgrades a format < 30505 joint (location_in_parent / orientation_in_parent and the
// child pair) into two PhysicalOffsetFrames by printing the parsed Vec3 into the XML with a default
// std::ostream, i.e. 6 significant digits (%g), and reading it back (Joint::updateFromXMLNode,
// XMLDocument::addPhysicalOffsetFrame30505_30517). Every OpenSim 4.x result on a 3.x file uses
// these rounded offsets (e.g. -0.072437806 becomes -0.0724378, 6e-9 m), so the reader applies the
// same rounding to give the same numbers.
double roundAsOpenSimUpgrade(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", x);
    return std::strtod(buf, nullptr);
}
Eigen::Vector3d roundAsOpenSimUpgrade(const Eigen::Vector3d& v) {
    return Eigen::Vector3d(roundAsOpenSimUpgrade(v.x()), roundAsOpenSimUpgrade(v.y()),
                           roundAsOpenSimUpgrade(v.z()));
}

// Reader state: the source text's line index for messages and the element tables.
class OsimParser {
  public:
    OsimParser(const std::string& text, std::string source, const OsimReadOptions& opts)
        : text_(text), source_(std::move(source)), opts_(opts) {
        for (size_t i = 0; i < text_.size(); ++i)
            if (text_[i] == '\n') newlines_.push_back(i);
    }

    ModelSpec parse();

  private:
    const std::string& text_;
    std::string source_;
    OsimReadOptions opts_;
    std::vector<size_t> newlines_;
    ModelSpec spec_;
    int version_ = 0;
    // Offset frames by name, from anywhere in the document, and per joint.
    std::multimap<std::string, FrameSpec> frames_;

    int line(const pugi::xml_node& n) const {
        const auto off = static_cast<size_t>(std::max<ptrdiff_t>(0, n.offset_debug()));
        return static_cast<int>(std::upper_bound(newlines_.begin(), newlines_.end(), off) -
                                newlines_.begin()) +
               1;
    }
    std::string at(const pugi::xml_node& n) const { return message(source_, ":", line(n)); }
    std::string describe(const pugi::xml_node& n) const {
        std::string s = message("<", n.name(), ">");
        if (n.attribute("name")) s += message(" '", n.attribute("name").value(), "'");
        return s;
    }
    void unknown(const pugi::xml_node& n, const std::string& context) {
        const std::string msg = message(at(n), ": unknown element ", describe(n), " in ", context);
        if (opts_.strict)
            throw std::invalid_argument(msg + " (pass strict=False to skip it with a warning)");
        spec_.warnings.push_back(msg + "; skipped");
    }

    // Scalar and vector values with errors that name the element and line.
    std::vector<double> numbers(const pugi::xml_node& n) const {
        std::vector<double> v;
        std::string s = n.text().get();
        const char* p = s.c_str();
        while (*p) {
            while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
            if (!*p) break;
            char* end = nullptr;
            const double x = std::strtod(p, &end);
            if (end == p)
                fail(at(n), ": element <", n.name(), "> should hold numbers, found '", s, "'");
            v.push_back(x);
            p = end;
        }
        return v;
    }
    double number(const pugi::xml_node& parent, const char* name, double def) const {
        pugi::xml_node n = parent.child(name);
        if (!n) return def;
        auto v = numbers(n);
        if (v.size() != 1)
            fail(at(n), ": element <", name, "> should hold 1 number, found ", v.size());
        return v[0];
    }
    Eigen::Vector3d vec3(const pugi::xml_node& parent, const char* name,
                         const Eigen::Vector3d& def = Eigen::Vector3d::Zero()) const {
        pugi::xml_node n = parent.child(name);
        if (!n) return def;
        auto v = numbers(n);
        if (v.size() != 3)
            fail(at(n), ": element <", name, "> should hold 3 numbers, found ", v.size());
        return Eigen::Vector3d(v[0], v[1], v[2]);
    }
    bool boolean(const pugi::xml_node& parent, const char* name, bool def) const {
        pugi::xml_node n = parent.child(name);
        if (!n) return def;
        std::string s = trim(n.text().get());
        std::transform(s.begin(), s.end(), s.begin(), ::tolower);
        if (s == "true" || s == "1") return true;
        if (s == "false" || s == "0") return false;
        fail(at(n), ": element <", name, "> should be true or false, found '", s, "'");
    }
    static std::string trim(const std::string& s) { return trimBlanks(s); }
    static std::vector<std::string> words(const std::string& s) {
        std::istringstream is(s);
        std::vector<std::string> w;
        for (std::string x; is >> x;) w.push_back(x);
        return w;
    }
    // Last component of a component path ("/bodyset/pelvis" -> "pelvis").
    static std::string leaf(std::string path) {
        path = trim(path);
        while (!path.empty() && path.back() == '/') path.pop_back();
        const auto k = path.rfind('/');
        return k == std::string::npos ? path : path.substr(k + 1);
    }
    // Children of a Set element: under <objects> when present, else direct.
    static pugi::xml_node objects(const pugi::xml_node& set) {
        pugi::xml_node o = set.child("objects");
        return o ? o : set;
    }

    FunctionSpec function(const pugi::xml_node& n, const std::string& context);
    FunctionSpec functionIn(const pugi::xml_node& holder, const std::string& context);
    void readBodies(const pugi::xml_node& model);
    void readBody(const pugi::xml_node& b);
    void readJoint(const pugi::xml_node& j, const std::string& childBody30);
    void readCoordinates(const pugi::xml_node& j, JointSpec& js);
    void collectFrames(const pugi::xml_node& root);
    FrameSpec resolveFrame(const std::string& path, const pugi::xml_node& joint,
                           const pugi::xml_node& where, const std::string& what);
    void readConstraints(const pugi::xml_node& set);
    void readMarkers(const pugi::xml_node& set);
    void keepRaw(const pugi::xml_node& set, std::vector<RawElementSpec>& out);
    void noteUnappliedForces(const pugi::xml_node& set, bool forcesOnly);
    void readWrapObjects(const pugi::xml_node& body);
};

FunctionSpec OsimParser::function(const pugi::xml_node& n, const std::string& context) {
    const std::string type = n.name();
    FunctionSpec f;
    if (type == "Constant") {
        f = FunctionSpec::constant(number(n, "value", 0.0));
    } else if (type == "LinearFunction") {
        std::vector<double> c = n.child("coefficients") ? numbers(n.child("coefficients"))
                                                        : std::vector<double>{1.0, 0.0};
        if (c.size() != 2)
            fail(at(n), ": ", context,
                 " LinearFunction needs 2 coefficients (slope intercept), found ", c.size());
        f = FunctionSpec::linear(c[0], c[1]);
    } else if (type == "SimmSpline" || type == "NaturalCubicSpline") {
        auto x = n.child("x") ? numbers(n.child("x")) : std::vector<double>{};
        auto y = n.child("y") ? numbers(n.child("y")) : std::vector<double>{};
        // OpenSim maps the old NaturalCubicSpline onto SimmSpline; both are FMM splines.
        f = FunctionSpec::simmSpline(x, y);
        if (type == "NaturalCubicSpline") f.type = FunctionSpec::Type::NaturalCubicSpline;
    } else if (type == "PolynomialFunction") {
        f = FunctionSpec::polynomial(n.child("coefficients") ? numbers(n.child("coefficients"))
                                                             : std::vector<double>{0.0});
    } else if (type == "MultiplierFunction") {
        pugi::xml_node inner = n.child("function");
        FunctionSpec innerSpec = inner ? functionIn(inner, context) : FunctionSpec::constant(0.0);
        // 4.x stores the inner function directly as a child element.
        if (!inner)
            for (pugi::xml_node c : n.children())
                if (c.type() == pugi::node_element && std::string(c.name()) != "scale")
                    innerSpec = function(c, context);
        f = FunctionSpec::multiplier(innerSpec, number(n, "scale", 1.0));
    } else {
        fail(at(n), ": ", context, " uses function type <", type,
             ">; supported: Constant, LinearFunction, SimmSpline, NaturalCubicSpline, "
             "PolynomialFunction, MultiplierFunction");
    }
    try {
        f.validate(context);
    } catch (const std::invalid_argument& e) {
        fail(at(n), ": ", e.what());
    }
    return f;
}

// A function stored either directly (<LinearFunction name="function">) or wrapped in <function>.
FunctionSpec OsimParser::functionIn(const pugi::xml_node& holder, const std::string& context) {
    for (pugi::xml_node c : holder.children()) {
        if (c.type() != pugi::node_element) continue;
        const std::string nm = c.name();
        if (nm == "function") return functionIn(c, context);
        if (nm == "Constant" || nm == "LinearFunction" || nm == "SimmSpline" ||
            nm == "NaturalCubicSpline" || nm == "PolynomialFunction" ||
            nm == "MultiplierFunction" || nm.find("Function") != std::string::npos ||
            nm.find("Spline") != std::string::npos) {
            if (nm == "coefficients") continue;
            return function(c, context);
        }
    }
    fail(at(holder), ": ", context, " has no function");
}

void OsimParser::collectFrames(const pugi::xml_node& root) {
    for (const pugi::xpath_node& xn : root.select_nodes("//PhysicalOffsetFrame")) {
        pugi::xml_node f = xn.node();
        FrameSpec fs;
        fs.name = f.attribute("name").value();
        std::string parent = f.child("socket_parent").text().get();
        if (parent.empty()) {
            // 3.05xx layout: <connectors><Connector_PhysicalFrame_ name="parent"><connectee_name>
            for (pugi::xml_node c : f.child("connectors").children())
                if (std::string(c.attribute("name").value()) == "parent")
                    parent = c.child("connectee_name").text().get();
        }
        fs.body = leaf(parent);
        fs.translation = vec3(f, "translation");
        fs.orientation = vec3(f, "orientation");
        frames_.emplace(fs.name, fs);
    }
}

FrameSpec OsimParser::resolveFrame(const std::string& path, const pugi::xml_node& joint,
                                   const pugi::xml_node& where, const std::string& what) {
    const std::string name = leaf(path);
    if (name.empty()) fail(at(where), ": ", what, " names no frame");
    // Frames defined inside the joint take precedence (their names repeat across joints).
    if (joint) {
        for (pugi::xml_node f : joint.child("frames").children("PhysicalOffsetFrame"))
            if (name == f.attribute("name").value()) {
                FrameSpec fs;
                fs.name = name;
                std::string parent = f.child("socket_parent").text().get();
                if (parent.empty())
                    for (pugi::xml_node c : f.child("connectors").children())
                        if (std::string(c.attribute("name").value()) == "parent")
                            parent = c.child("connectee_name").text().get();
                fs.translation = vec3(f, "translation");
                fs.orientation = vec3(f, "orientation");
                // The offset frame may itself sit on another offset frame.
                FrameSpec base = resolveFrame(parent, pugi::xml_node(), f, "frame '" + name + "'");
                if (base.translation.isZero() && base.orientation.isZero()) {
                    fs.body = base.body;
                    return fs;
                }
                fail(at(f), ": frame '", name, "' is attached to offset frame '", base.name,
                     "'; chains of offset frames are not supported yet");
            }
    }
    if (name == "ground" || spec_.findBody(name) >= 0 ||
        std::any_of(spec_.bodies.begin(), spec_.bodies.end(),
                    [&](const BodySpec& b) { return b.name == name; })) {
        FrameSpec fs;
        fs.name = name;
        fs.body = name;
        return fs;
    }
    auto range = frames_.equal_range(name);
    if (range.first != range.second) {
        if (std::next(range.first) != range.second)
            fail(at(where), ": ", what, " refers to frame '", name,
                 "', which is defined more than once; use a full path");
        const FrameSpec& f = range.first->second;
        if (f.body != "ground" && spec_.findBody(f.body) < 0)
            fail(at(where), ": frame '", name, "' is attached to '", f.body,
                 "', which is not a body of the model");
        return f;
    }
    fail(at(where), ": ", what, " refers to '", path,
         "', which is neither a body nor a frame of the model");
}

void OsimParser::readBody(const pugi::xml_node& b) {
    BodySpec bs;
    bs.name = b.attribute("name").value();
    bs.line = line(b);
    if (bs.name.empty()) fail(at(b), ": <Body> has no name attribute");
    bs.mass = number(b, "mass", 0.0);
    bs.massCenter = vec3(b, "mass_center");
    const char* names[6] = {"inertia_xx", "inertia_yy", "inertia_zz",
                            "inertia_xy", "inertia_xz", "inertia_yz"};
    bool components = false;
    for (const char* n : names) components = components || b.child(n);
    if (version_ < 30500 && (components || !b.child("inertia"))) {
        // OpenSim's 3.x upgrade (Body::updateFromXMLNode): the six components become one
        // <inertia> printed at 6 significant digits; a missing moment defaults to 1 (products to
        // 0), which OpenSim then zeroes on a massless body.
        for (int i = 0; i < 6; ++i)
            bs.inertia[i] =
                roundAsOpenSimUpgrade(number(b, names[i], i < 3 && bs.mass != 0 ? 1.0 : 0.0));
    } else if (b.child("inertia")) {
        auto v = numbers(b.child("inertia"));
        if (v.size() != 6)
            fail(at(b.child("inertia")), ": body '", bs.name,
                 "' <inertia> should hold 6 numbers (Ixx Iyy Izz Ixy Ixz Iyz), found ", v.size());
        for (int i = 0; i < 6; ++i) bs.inertia[i] = v[i];
    } else {
        for (int i = 0; i < 6; ++i) bs.inertia[i] = number(b, names[i], 0.0);
    }
    spec_.bodies.push_back(bs);
}

void OsimParser::readWrapObjects(const pugi::xml_node& body) {
    pugi::xml_node set = body.child("WrapObjectSet");
    if (!set) return;
    for (pugi::xml_node w : objects(set).children()) {
        if (w.type() != pugi::node_element) continue;
        RawElementSpec r;
        r.type = w.name();
        r.name = body.attribute("name").value();
        r.line = line(w);
        std::ostringstream os;
        w.print(os, "", pugi::format_raw);
        r.xml = os.str();
        spec_.wrapObjects.push_back(r);
    }
}

void OsimParser::readCoordinates(const pugi::xml_node& j, JointSpec& js) {
    pugi::xml_node holder = j.child("coordinates");
    if (!holder) holder = j.child("CoordinateSet");
    if (!holder) return;
    for (pugi::xml_node c : objects(holder).children("Coordinate")) {
        CoordinateSpec cs;
        cs.name = c.attribute("name").value();
        cs.line = line(c);
        if (cs.name.empty()) fail(at(c), ": <Coordinate> has no name attribute");
        cs.defaultValue = number(c, "default_value", 0.0);
        cs.defaultSpeed = number(c, "default_speed_value", 0.0);
        if (c.child("range")) {
            auto r = numbers(c.child("range"));
            if (r.size() != 2)
                fail(at(c.child("range")), ": coordinate '", cs.name,
                     "' <range> should hold 2 numbers, found ", r.size());
            cs.rangeMin = r[0];
            cs.rangeMax = r[1];
        }
        cs.clamped = boolean(c, "clamped", false);
        cs.locked = boolean(c, "locked", false);
        cs.prescribed = boolean(c, "prescribed", false);
        pugi::xml_node pf = c.child("prescribed_function");
        if (pf && pf.first_child()) {
            cs.prescribedFunction =
                functionIn(pf, "coordinate '" + cs.name + "' prescribed_function");
            if (!c.child("prescribed")) cs.prescribed = true;
        }
        std::string mt = trim(c.child("motion_type").text().get());
        if (mt == "translational") cs.rotational = false;
        js.coordinates.push_back(cs);
    }
}

void OsimParser::readJoint(const pugi::xml_node& j, const std::string& childBody30) {
    static const std::map<std::string, JointType> types = {
        {"WeldJoint", JointType::Weld},     {"PinJoint", JointType::Pin},
        {"SliderJoint", JointType::Slider}, {"BallJoint", JointType::Ball},
        {"FreeJoint", JointType::Free},     {"UniversalJoint", JointType::Universal},
        {"PlanarJoint", JointType::Planar}, {"GimbalJoint", JointType::Gimbal},
        {"CustomJoint", JointType::Custom}};
    const std::string type = j.name();
    auto it = types.find(type);
    if (it == types.end()) {
        fail(
            at(j), ": joint ", describe(j), " has unsupported type <", type,
            ">; supported: WeldJoint, PinJoint, SliderJoint, BallJoint, FreeJoint, UniversalJoint, "
            "PlanarJoint, GimbalJoint, CustomJoint");
    }
    JointSpec js;
    js.type = it->second;
    js.name = j.attribute("name").value();
    js.line = line(j);
    const std::string what = "joint '" + js.name + "'";

    if (version_ < 30505 && !childBody30.empty()) {
        // 3.x: the joint lives inside its child body; frames are location/orientation pairs.
        const std::string parent = trim(j.child("parent_body").text().get());
        if (parent.empty()) fail(at(j), ": ", what, " has no <parent_body>");
        js.parentFrame.name = parent + "_offset";
        js.parentFrame.body = parent;
        js.parentFrame.translation = vec3(j, "location_in_parent");
        js.parentFrame.orientation = vec3(j, "orientation_in_parent");
        js.childFrame.name = childBody30 + "_offset";
        js.childFrame.body = childBody30;
        js.childFrame.translation =
            vec3(j, j.child("location_in_child") ? "location_in_child" : "location");
        js.childFrame.orientation =
            vec3(j, j.child("orientation_in_child") ? "orientation_in_child" : "orientation");
        for (FrameSpec* f : {&js.parentFrame, &js.childFrame}) {
            f->translation = roundAsOpenSimUpgrade(f->translation);
            f->orientation = roundAsOpenSimUpgrade(f->orientation);
        }
        if (boolean(j, "reverse", false)) std::swap(js.parentFrame, js.childFrame);
    } else {
        std::string pPath = j.child("socket_parent_frame").text().get();
        std::string cPath = j.child("socket_child_frame").text().get();
        if (pPath.empty() || cPath.empty()) {
            for (pugi::xml_node c : j.child("connectors").children()) {
                const std::string nm = c.attribute("name").value();
                if (nm == "parent_frame" || nm == "parent_body")
                    pPath = c.child("connectee_name").text().get();
                if (nm == "child_frame" || nm == "child_body")
                    cPath = c.child("connectee_name").text().get();
            }
        }
        if (trim(pPath).empty())
            fail(at(j), ": ", what, " has no parent frame (socket_parent_frame)");
        if (trim(cPath).empty())
            fail(at(j), ": ", what, " has no child frame (socket_child_frame)");
        js.parentFrame = resolveFrame(pPath, j, j, what + " parent frame");
        js.childFrame = resolveFrame(cPath, j, j, what + " child frame");
        if (version_ < 30514 && boolean(j, "reverse", false))
            std::swap(js.parentFrame, js.childFrame);
    }
    readCoordinates(j, js);

    // Motion types of built-in joints.
    auto setRot = [&](std::initializer_list<bool> rot) {
        size_t k = 0;
        for (bool r : rot)
            if (k < js.coordinates.size()) js.coordinates[k++].rotational = r;
    };
    switch (js.type) {
        case JointType::Slider:
            setRot({false});
            break;
        case JointType::Planar:
            setRot({true, false, false});
            break;
        case JointType::Free:
            setRot({true, true, true, false, false, false});
            break;
        case JointType::Custom:
            break;
        default:
            setRot({true, true, true});
            break;
    }

    if (js.type == JointType::Custom) {
        pugi::xml_node st = j.child("SpatialTransform");
        if (!st) fail(at(j), ": CustomJoint '", js.name, "' has no <SpatialTransform>");
        static const char* axisNames[6] = {"rotation1",    "rotation2",    "rotation3",
                                           "translation1", "translation2", "translation3"};
        static const Eigen::Vector3d defaults[6] = {
            Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
            Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
        std::vector<std::string> order;  // coordinates in order of first appearance
        for (int a = 0; a < 6; ++a) {
            TransformAxisSpec& ax = js.spatialTransform[a];
            pugi::xml_node tn;
            for (pugi::xml_node t : st.children("TransformAxis"))
                if (std::string(t.attribute("name").value()) == axisNames[a]) tn = t;
            ax.axis = defaults[a];
            if (!tn) {
                ax.function = FunctionSpec::constant(0.0);
                continue;
            }
            ax.coordinates = words(tn.child("coordinates").text().get());
            ax.axis = vec3(tn, "axis", defaults[a]);
            const std::string ctx = what + " " + axisNames[a];
            bool hasFunction = false;
            for (pugi::xml_node c : tn.children())
                if (c.type() == pugi::node_element && std::string(c.name()) != "coordinates" &&
                    std::string(c.name()) != "axis")
                    hasFunction = true;
            if (hasFunction)
                ax.function = functionIn(tn, ctx);
            else if (ax.coordinates.size() == 1)
                ax.function = FunctionSpec::linear(1.0, 0.0);
            else if (ax.coordinates.empty())
                ax.function = FunctionSpec::constant(0.0);
            else
                fail(at(tn), ": ", ctx, " has several coordinates but no function");
            for (const auto& c : ax.coordinates) {
                if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
                if (a < 3)
                    for (auto& cs : js.coordinates)
                        if (cs.name == c) cs.rotational = true;
            }
        }
        // Coordinates not listed in the joint: created by the transform (OpenSim does the same).
        for (const auto& c : order) {
            bool found = false;
            for (const auto& cs : js.coordinates) found = found || cs.name == c;
            if (!found) {
                CoordinateSpec cs;
                cs.name = c;
                cs.line = js.line;
                js.coordinates.push_back(cs);
            }
        }
        // Translational unless it drives a rotation axis (3.x gives motion_type explicitly).
        for (auto& cs : js.coordinates) {
            bool rot = false;
            for (int a = 0; a < 3; ++a)
                for (const auto& c : js.spatialTransform[a].coordinates) rot = rot || c == cs.name;
            cs.rotational = rot;
        }
        // Mobility order is the order of appearance in the transform.
        std::vector<CoordinateSpec> sorted;
        for (const auto& c : order)
            for (const auto& cs : js.coordinates)
                if (cs.name == c) sorted.push_back(cs);
        for (const auto& cs : js.coordinates)
            if (std::find(order.begin(), order.end(), cs.name) == order.end()) {
                std::string used;  // name what the axes do use: typically a misspelling
                for (const auto& c : order) used += (used.empty() ? "'" : ", '") + c + "'";
                fail(at(j), ": ", what, " defines coordinate '", cs.name,
                     "' but no transform axis uses it (the axes use ",
                     used.empty() ? std::string("no coordinate") : used, ")");
            }
        js.coordinates = sorted;
        // 3.x files may leave rotation/translation triads incomplete: OpenSim's upgrade fills
        // them with independent axes.
        if (version_ < 30500) {
            for (int s = 0; s <= 3; s += 3) {
                Eigen::Vector3d v1 = js.spatialTransform[s].axis,
                                v2 = js.spatialTransform[s + 1].axis;
                const auto& a0 = v1;
                if (a0.cross(v2).norm() < 1e-5) {
                    js.spatialTransform[s + 1].axis = js.spatialTransform[s + 2].axis;
                    v2 = js.spatialTransform[s + 1].axis;
                    js.spatialTransform[s + 2].axis = v2.cross(v1).normalized();
                }
            }
        }
    }
    spec_.joints.push_back(js);
}

void OsimParser::readConstraints(const pugi::xml_node& set) {
    for (pugi::xml_node c : objects(set).children()) {
        if (c.type() != pugi::node_element) continue;
        const std::string type = c.name();
        if (type == "CoordinateCouplerConstraint") {
            CouplerSpec cs;
            cs.name = c.attribute("name").value();
            cs.line = line(c);
            cs.enabled = !boolean(c, "isDisabled", false) && boolean(c, "isEnforced", true);
            cs.dependentCoordinate = trim(c.child("dependent_coordinate_name").text().get());
            cs.independentCoordinates = words(c.child("independent_coordinate_names").text().get());
            pugi::xml_node fn = c.child("coupled_coordinates_function");
            if (!fn)
                fail(at(c), ": CoordinateCouplerConstraint '", cs.name,
                     "' has no coupled_coordinates_function");
            cs.function = functionIn(fn, "CoordinateCouplerConstraint '" + cs.name + "'");
            if (c.child("scale_factor")) {
                const double s = number(c, "scale_factor", 1.0);
                if (s != 1.0) cs.function = FunctionSpec::multiplier(cs.function, s);
            }
            spec_.couplers.push_back(cs);
        } else {
            unknown(c, "ConstraintSet (supported: CoordinateCouplerConstraint)");
        }
    }
}

void OsimParser::readMarkers(const pugi::xml_node& set) {
    for (pugi::xml_node m : objects(set).children()) {
        if (m.type() != pugi::node_element) continue;
        if (std::string(m.name()) != "Marker") {
            unknown(m, "MarkerSet");
            continue;
        }
        MarkerSpec ms;
        ms.name = m.attribute("name").value();
        ms.line = line(m);
        std::string frame = m.child("socket_parent_frame").text().get();
        if (frame.empty()) frame = m.child("body").text().get();
        if (trim(frame).empty()) fail(at(m), ": marker '", ms.name, "' names no body");
        FrameSpec f = resolveFrame(frame, pugi::xml_node(), m, "marker '" + ms.name + "'");
        const Eigen::Vector3d loc = vec3(m, "location");
        // A marker on an offset frame: express it in the body frame.
        const Eigen::Matrix3d R = rotationBodyFixedXYZ(f.orientation);
        ms.body = f.body;
        ms.location = f.translation + R * loc;
        ms.fixed = boolean(m, "fixed", false);
        spec_.markers.push_back(ms);
    }
}

void OsimParser::keepRaw(const pugi::xml_node& set, std::vector<RawElementSpec>& out) {
    for (pugi::xml_node e : objects(set).children()) {
        if (e.type() != pugi::node_element) continue;
        RawElementSpec r;
        r.type = e.name();
        r.name = e.attribute("name").value();
        r.line = line(e);
        std::ostringstream os;
        e.print(os, "", pugi::format_raw);
        r.xml = os.str();
        out.push_back(r);
    }
}

void OsimParser::noteUnappliedForces(const pugi::xml_node& set, bool forcesOnly) {
    // The force elements some module applies (muscles, foot contact, passive coordinate forces),
    // and the actuators that apply nothing without a control (neuromech's controllers take their
    // place).
    static const std::set<std::string> applied = {
        "Thelen2003Muscle",         "Millard2012EquilibriumMuscle",
        "DeGrooteFregly2016Muscle", "SmoothSphereHalfSpaceForce",
        "HuntCrossleyForce",        "CoordinateLimitForce",
        "SpringGeneralizedForce",   "ExpressionBasedCoordinateForce"};
    static const std::set<std::string> controlled = {
        "CoordinateActuator", "ActivationCoordinateActuator", "PointActuator",
        "TorqueActuator",     "PointToPointActuator",         "BodyActuator"};
    // Under <components> (forcesOnly false) only the elements whose type names a force.
    const auto forceLike = [](const std::string& t) {
        for (const char* w : {"Force", "Muscle", "Ligament", "Spring", "Damper", "Bushing"})
            if (t.find(w) != std::string::npos) return true;
        return false;
    };
    for (pugi::xml_node e : objects(set).children()) {
        if (e.type() != pugi::node_element || std::string(e.name()) == "groups" ||
            applied.count(e.name()) || controlled.count(e.name()) ||
            (!forcesOnly && !forceLike(e.name())))
            continue;
        // Disabled as the modules that build the elements read it (XmlElement::disabled).
        if (XmlElement{e, ""}.disabled()) continue;
        spec_.warnings.push_back(message(
            at(e), ": ", describe(e),
            " is kept but not applied: neuromech's simulations and static optimization leave it "
            "out (inverse dynamics asks for it in forces_to_exclude), while OpenSim applies it, so "
            "their results differ where it acts"));
    }
}

ModelSpec OsimParser::parse() {
    pugi::xml_document doc;
    pugi::xml_parse_result res = doc.load_buffer(
        text_.data(), text_.size(), pugi::parse_default | pugi::parse_ws_pcdata_single);
    if (!res) {
        const auto off = static_cast<size_t>(std::max<ptrdiff_t>(0, res.offset));
        const int ln = static_cast<int>(std::upper_bound(newlines_.begin(), newlines_.end(), off) -
                                        newlines_.begin()) +
                       1;
        fail(source_, ":", ln, ": XML parse error: ", res.description(),
             text_.empty() ? " (the file is empty)" : "");
    }
    pugi::xml_node root = doc.document_element();
    pugi::xml_node model;
    if (std::string(root.name()) == "OpenSimDocument") {
        version_ = root.attribute("Version").as_int(0);
        model = root.child("Model");
        if (!model) fail(at(root), ": <OpenSimDocument> holds no <Model>");
    } else if (std::string(root.name()) == "Model") {
        model = root;
        version_ = 0;
    } else {
        fail(at(root), ": the root element is <", root.name(),
             ">; an OpenSim model file starts with <OpenSimDocument Version=...><Model>");
    }
    if (version_ < 30000)
        fail(at(root), ": this model file has format version ", version_,
             " (OpenSim 2.x or older); neuromech reads formats 30000 to 40600. Upgrade it by "
             "opening it in OpenSim 3.3 or 4.x and saving it (File > Save Model As), or with "
             "opensim-cmd convert.");
    if (version_ > 40600) {
        const std::string msg = message(at(root), ": format version ", version_,
                                        " is newer than the newest neuromech knows (40600)");
        if (opts_.strict) fail(msg, " (pass strict=False to try reading it anyway)");
        spec_.warnings.push_back(msg);
    }
    spec_.formatVersion = version_;
    spec_.sourceFile = source_;
    spec_.name = model.attribute("name").value();
    spec_.gravity = vec3(model, "gravity", Eigen::Vector3d(0, -9.80665, 0));

    static const std::set<std::string> known = {
        "Ground",           "gravity",           "credits",        "publications",
        "length_units",     "force_units",       "BodySet",        "JointSet",
        "ConstraintSet",    "ForceSet",          "MarkerSet",      "ContactGeometrySet",
        "ControllerSet",    "ComponentSet",      "ProbeSet",       "defaults",
        "FrameGeometry",    "attached_geometry", "components",     "assembly_accuracy",
        "validatedMarkers", "WrapObjectSet",     "frame_geometry", "geometry",
        "FrameSet"};
    for (pugi::xml_node c : model.children())
        if (c.type() == pugi::node_element && !known.count(c.name())) unknown(c, "<Model>");

    // Bodies (ground in the 3.x layout is a Body named ground).
    std::vector<std::pair<pugi::xml_node, std::string>> joints30;
    if (pugi::xml_node bs = model.child("BodySet")) {
        for (pugi::xml_node b : objects(bs).children()) {
            if (b.type() != pugi::node_element) continue;
            if (std::string(b.name()) != "Body") {
                unknown(b, "BodySet");
                continue;
            }
            const std::string nm = b.attribute("name").value();
            readWrapObjects(b);
            if (nm == "ground") continue;
            readBody(b);
            if (pugi::xml_node jh = b.child("Joint"))
                for (pugi::xml_node j : jh.children())
                    if (j.type() == pugi::node_element) joints30.emplace_back(j, nm);
        }
    }
    if (pugi::xml_node g = model.child("Ground")) readWrapObjects(g);
    collectFrames(model);
    for (auto& [j, child] : joints30) readJoint(j, child);
    if (pugi::xml_node js = model.child("JointSet"))
        for (pugi::xml_node j : objects(js).children())
            if (j.type() == pugi::node_element) readJoint(j, "");
    if (pugi::xml_node cs = model.child("ConstraintSet")) readConstraints(cs);
    if (pugi::xml_node ms = model.child("MarkerSet")) readMarkers(ms);
    if (pugi::xml_node fs = model.child("ForceSet")) {
        keepRaw(fs, spec_.forces);
        noteUnappliedForces(fs, true);
    }
    // 4.x models may also list forces (muscles, contact) directly under <components>.
    if (pugi::xml_node cs = model.child("components")) {
        keepRaw(cs, spec_.forces);
        noteUnappliedForces(cs, false);
    }
    // Controllers in the model file are not run: simulate() takes its controller.
    if (pugi::xml_node cs = model.child("ControllerSet"))
        for (pugi::xml_node c : objects(cs).children())
            if (c.type() == pugi::node_element && std::string(c.name()) != "groups")
                spec_.warnings.push_back(
                    message(at(c), ": ", describe(c),
                            " is not run: neuromech's simulations take their controller as an "
                            "argument (neuromech.simulate(model, controller, ...))"));
    if (pugi::xml_node cg = model.child("ContactGeometrySet")) keepRaw(cg, spec_.contactGeometry);

    // References that the builder would also catch, reported here with lines.
    for (const JointSpec& j : spec_.joints)
        for (const FrameSpec* f : {&j.parentFrame, &j.childFrame})
            if (f->body != "ground" && spec_.findBody(f->body) < 0)
                fail(source_, ":", j.line, ": joint '", j.name, "' refers to body '", f->body,
                     "', which is not in the BodySet");
    return spec_;
}

}  // namespace

ModelSpec readOsimString(const std::string& xml, const std::string& sourceName,
                         const OsimReadOptions& options) {
    OsimParser p(xml, sourceName, options);
    return p.parse();
}

ModelSpec readOsim(const std::string& path, const OsimReadOptions& options) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open model file '", path, "'");
    std::stringstream ss;
    ss << in.rdbuf();
    return readOsimString(ss.str(), path, options);
}

}  // namespace neuromech
