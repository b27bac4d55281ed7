#include "neuromech/muscle/path_reader.hpp"

#include <cstdlib>
#include <pugixml.hpp>
#include <sstream>

#include "neuromech/core/error.hpp"
#include "neuromech/io/xml_element.hpp"

namespace neuromech {

namespace {

std::string trim(const std::string& s) { return trimBlanks(s); }
std::string leaf(std::string path) {
    path = trim(path);
    while (!path.empty() && path.back() == '/') path.pop_back();
    const auto k = path.rfind('/');
    return k == std::string::npos ? path : path.substr(k + 1);
}
std::vector<double> numbers(const pugi::xml_node& n, const std::string& where) {
    std::vector<double> v;
    std::istringstream is(n.text().get());
    std::string w;
    while (is >> w) {
        char* end = nullptr;
        const double x = std::strtod(w.c_str(), &end);
        if (end == w.c_str() || *end)
            fail(where, ": <", n.name(), "> holds '", w, "', not a number");
        v.push_back(x);
    }
    return v;
}
Eigen::Vector3d vec3(const pugi::xml_node& parent, const char* name, const std::string& where,
                     const Eigen::Vector3d& def = Eigen::Vector3d::Zero()) {
    pugi::xml_node n = parent.child(name);
    if (!n) return def;
    auto v = numbers(n, where);
    if (v.size() != 3) fail(where, ": <", name, "> should hold 3 numbers, found ", v.size());
    return Eigen::Vector3d(v[0], v[1], v[2]);
}
pugi::xml_node objects(const pugi::xml_node& set) {
    pugi::xml_node o = set.child("objects");
    return o ? o : set;
}

// A function element (4.x: the function element itself, e.g. <SimmSpline name="x_location">,
// or a wrapper <x_location><SimmSpline/></x_location>).
FunctionSpec readFunction(const pugi::xml_node& holder, const std::string& where) {
    for (pugi::xml_node c : holder.children()) {
        if (c.type() != pugi::node_element) continue;
        const std::string t = c.name();
        if (t == "function") return readFunction(c, where);
        if (t == "Constant") {
            pugi::xml_node v = c.child("value");
            return FunctionSpec::constant(v ? numbers(v, where).at(0) : 0.0);
        }
        if (t == "LinearFunction") {
            auto k = c.child("coefficients") ? numbers(c.child("coefficients"), where)
                                             : std::vector<double>{1, 0};
            if (k.size() != 2)
                fail(where, ": LinearFunction needs 2 coefficients, found ", k.size());
            return FunctionSpec::linear(k[0], k[1]);
        }
        if (t == "SimmSpline" || t == "NaturalCubicSpline") {
            FunctionSpec f = FunctionSpec::simmSpline(numbers(c.child("x"), where),
                                                      numbers(c.child("y"), where));
            f.validate(where);
            return f;
        }
        if (t == "PolynomialFunction")
            return FunctionSpec::polynomial(numbers(c.child("coefficients"), where));
        if (t == "MultiplierFunction") {
            FunctionSpec inner = readFunction(c, where);
            pugi::xml_node s = c.child("scale");
            return FunctionSpec::multiplier(inner, s ? numbers(s, where).at(0) : 1.0);
        }
        fail(where, ": unsupported function type <", t, ">");
    }
    fail(where, ": <", holder.name(), "> holds no function");
}

// 4.x: <SimmSpline name="x_location"> directly under the point; older: <x_location><...>.
FunctionSpec locationFunction(const pugi::xml_node& p, const char* tag, const char* attach,
                              const std::string& where) {
    if (pugi::xml_node h = p.child(tag)) return readFunction(h, where);
    if (pugi::xml_node h = p.child(attach)) return readFunction(h, where);
    for (pugi::xml_node c : p.children())
        if (std::string(c.attribute("name").value()) == tag) {
            pugi::xml_document tmp;
            pugi::xml_node holder = tmp.append_child("holder");
            holder.append_copy(c);
            return readFunction(holder, where);
        }
    fail(where, ": MovingPathPoint has no <", tag, ">");
}

}  // namespace

PathSpec readPathXml(const std::string& elementXml, const std::string& where) {
    pugi::xml_document doc;
    if (!doc.load_buffer(elementXml.data(), elementXml.size()))
        fail(where, ": the element's XML could not be parsed");
    pugi::xml_node el = doc.document_element();
    pugi::xml_node gp = el.child("GeometryPath");
    if (!gp) fail(where, " has no <GeometryPath>");
    PathSpec path;
    pugi::xml_node pps = gp.child("PathPointSet");
    if (!pps) fail(where, " has no <PathPointSet> in its GeometryPath");
    for (pugi::xml_node p : objects(pps).children()) {
        if (p.type() != pugi::node_element) continue;
        PathPointSpec pt;
        pt.name = p.attribute("name").value();
        const std::string type = p.name();
        const std::string at = where + " path point '" + pt.name + "'";
        if (type == "PathPoint")
            pt.kind = PathPointSpec::Kind::Fixed;
        else if (type == "ConditionalPathPoint")
            pt.kind = PathPointSpec::Kind::Conditional;
        else if (type == "MovingPathPoint")
            pt.kind = PathPointSpec::Kind::Moving;
        else
            fail(at, ": unsupported path point type <", type,
                 ">; supported: PathPoint, ConditionalPathPoint, MovingPathPoint");
        std::string frame = p.child("socket_parent_frame").text().get();
        if (trim(frame).empty()) frame = p.child("body").text().get();
        pt.body = leaf(frame);
        if (pt.body.empty()) fail(at, " names no body (socket_parent_frame or body)");
        pt.location = vec3(p, "location", at);
        if (pt.kind == PathPointSpec::Kind::Conditional) {
            std::string c = p.child("socket_coordinate").text().get();
            if (trim(c).empty()) c = p.child("coordinate").text().get();
            pt.coordinate = leaf(c);
            if (pt.coordinate.empty()) fail(at, " (ConditionalPathPoint) names no coordinate");
            auto r = p.child("range") ? numbers(p.child("range"), at) : std::vector<double>{};
            if (r.size() != 2) fail(at, " (ConditionalPathPoint) needs a <range> of 2 numbers");
            pt.rangeMin = r[0];
            pt.rangeMax = r[1];
        }
        if (pt.kind == PathPointSpec::Kind::Moving) {
            auto coord = [&](const char* sock, const char* old) {
                std::string c = p.child(sock).text().get();
                if (trim(c).empty()) c = p.child(old).text().get();
                return leaf(c);
            };
            pt.xCoordinate = coord("socket_x_coordinate", "x_coordinate");
            pt.yCoordinate = coord("socket_y_coordinate", "y_coordinate");
            pt.zCoordinate = coord("socket_z_coordinate", "z_coordinate");
            auto fn = [&](const std::string& c, const char* tag, const char* attach, int axis) {
                if (c.empty()) return FunctionSpec::constant(pt.location[axis]);
                return locationFunction(p, tag, attach, at);
            };
            pt.xLocation = fn(pt.xCoordinate, "x_location", "XAttachment", 0);
            pt.yLocation = fn(pt.yCoordinate, "y_location", "YAttachment", 1);
            pt.zLocation = fn(pt.zCoordinate, "z_location", "ZAttachment", 2);
        }
        path.points.push_back(pt);
    }
    if (path.points.size() < 2)
        fail(where, " has ", path.points.size(), " path point(s); a path needs at least 2");
    if (pugi::xml_node pws = gp.child("PathWrapSet")) {
        for (pugi::xml_node w : objects(pws).children("PathWrap")) {
            PathWrapSpec ws;
            std::string obj = w.child("wrap_object").text().get();
            if (trim(obj).empty()) obj = w.child("socket_wrap_object").text().get();
            ws.wrapObject = leaf(obj);
            if (pugi::xml_node m = w.child("method")) ws.method = trim(m.text().get());
            if (pugi::xml_node r = w.child("range")) {
                auto v = numbers(r, where);
                if (v.size() == 2) {
                    ws.rangeBegin = static_cast<int>(v[0]);
                    ws.rangeEnd = static_cast<int>(v[1]);
                }
            }
            path.wraps.push_back(ws);
        }
    }
    return path;
}

std::vector<WrapObjectSpec> readWrapObjects(const ModelSpec& spec) {
    // Objects of other types (e.g. the obstacle sets WrapSphereObst, WrapDoubleCylinderObst) are
    // left out; PathSet names them when a path uses them.
    std::vector<WrapObjectSpec> out;
    for (const RawElementSpec& r : spec.wrapObjects) {
        WrapObjectSpec ws;
        if (r.type == "WrapCylinder")
            ws.shape = WrapObjectSpec::Shape::Cylinder;
        else if (r.type == "WrapSphere")
            ws.shape = WrapObjectSpec::Shape::Sphere;
        else if (r.type == "WrapEllipsoid")
            ws.shape = WrapObjectSpec::Shape::Ellipsoid;
        else if (r.type == "WrapTorus")
            ws.shape = WrapObjectSpec::Shape::Torus;
        else
            continue;
        const std::string where =
            message(spec.sourceFile, ":", r.line, ": wrap object <", r.type, ">");
        pugi::xml_document doc;
        if (!doc.load_buffer(r.xml.data(), r.xml.size())) fail(where, " could not be parsed");
        pugi::xml_node w = doc.document_element();
        ws.name = w.attribute("name").value();
        ws.body = r.name;
        ws.line = r.line;
        const std::string at = where + " '" + ws.name + "' on body '" + ws.body + "'";
        ws.translation = vec3(w, "translation", at);
        ws.xyzBodyRotation = vec3(w, "xyz_body_rotation", at);
        auto scalar = [&](const char* tag, double def) {
            pugi::xml_node n = w.child(tag);
            if (!n) return def;
            auto v = numbers(n, at);
            if (v.size() != 1) fail(at, ": <", tag, "> should hold 1 number, found ", v.size());
            return v[0];
        };
        // OpenSim's defaults: cylinder radius and length 1, sphere radius 0.05, ellipsoid 0.05^3.
        ws.radius = scalar("radius", ws.shape == WrapObjectSpec::Shape::Sphere ? 0.05 : 1.0);
        ws.length = scalar("length", 1.0);
        ws.innerRadius = scalar("inner_radius", 0.01);
        ws.outerRadius = scalar("outer_radius", 0.05);
        ws.dimensions = vec3(w, "dimensions", at, Eigen::Vector3d::Constant(0.05));
        if (pugi::xml_node q = w.child("quadrant")) ws.quadrant = trim(q.text().get());
        if (ws.quadrant.empty()) ws.quadrant = "all";
        if (pugi::xml_node a = w.child("active")) {
            const std::string v = trim(a.text().get());
            if (v == "false" || v == "0")
                ws.active = false;
            else if (v == "true" || v == "1")
                ws.active = true;
            else
                fail(at, ": <active> holds '", v, "', not true or false");
        }
        out.push_back(ws);
    }
    return out;
}

}  // namespace neuromech
