#include "neuromech/contact/contact_set.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <pugixml.hpp>
#include <sstream>

#include "neuromech/core/error.hpp"
#include "neuromech/io/xml_element.hpp"
#include "neuromech/multibody/frame_math.hpp"

namespace neuromech {

namespace {

using Element = XmlElement;

std::string frameBody(const Element& e, const ModelSpec& spec) {
    std::string frame = e.text("socket_frame");
    if (frame.empty()) frame = e.text("body_name");
    if (frame.empty()) frame = e.text("socket_frame_connectee_name");
    if (frame.empty()) fail(e.where, ": names no frame (<socket_frame> or <body_name>)");
    std::string name = frame;
    if (name.rfind("/bodyset/", 0) == 0) name = name.substr(9);
    if (name == "/ground") name = "ground";
    if (!name.empty() && name[0] == '/')
        fail(e.where, ": frame '", frame,
             "' is not a body or ground (offset frames are not supported)");
    if (name != "ground" && spec.findBody(name) < 0)
        fail(e.where, ": frame '", frame, "' names body '", name, "', which is not in the BodySet");
    return name;
}

// "/contactgeometryset/heel_r", "heel_r" -> "heel_r".
std::string geometryName(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

void collect(pugi::xml_node n, const char* tag, std::vector<pugi::xml_node>& out) {
    for (pugi::xml_node c : n.children()) {
        if (c.type() != pugi::node_element) continue;
        if (std::string(c.name()) == tag)
            out.push_back(c);
        else
            collect(c, tag, out);
    }
}

}  // namespace

ContactSpec readContactSpec(const ModelSpec& spec) {
    ContactSpec cs;
    for (const RawElementSpec& raw : spec.contactGeometry) {
        pugi::xml_document doc;
        const Element e = parseRawElement(doc, raw, spec);
        if (raw.type == "ContactSphere") {
            ContactSphereSpec s;
            s.name = raw.name;
            s.line = raw.line;
            s.body = frameBody(e, spec);
            s.location = e.vec3("location");
            s.radius = e.number("radius", 0.0);
            if (!(s.radius > 0)) fail(e.where, ": <radius> must be > 0, got ", s.radius);
            cs.spheres.push_back(s);
        } else if (raw.type == "ContactHalfSpace") {
            ContactHalfSpaceSpec h;
            h.name = raw.name;
            h.line = raw.line;
            h.body = frameBody(e, spec);
            h.location = e.vec3("location");
            h.orientation = e.vec3("orientation");
            cs.halfSpaces.push_back(h);
        }  // other geometry (meshes, cylinders) is not used by these forces
    }
    auto isSphere = [&](const std::string& n) {
        return std::any_of(cs.spheres.begin(), cs.spheres.end(),
                           [&](auto& s) { return s.name == n; });
    };
    auto isHalfSpace = [&](const std::string& n) {
        return std::any_of(cs.halfSpaces.begin(), cs.halfSpaces.end(),
                           [&](auto& h) { return h.name == n; });
    };
    for (const RawElementSpec& raw : spec.forces) {
        if (raw.type != "SmoothSphereHalfSpaceForce" && raw.type != "HuntCrossleyForce") continue;
        pugi::xml_document doc;
        const Element e = parseRawElement(doc, raw, spec);
        if (e.disabled()) continue;
        if (raw.type == "SmoothSphereHalfSpaceForce") {
            ContactForceSpec f;
            f.name = raw.name;
            f.line = raw.line;
            f.model = ContactForceModel::SmoothSphereHalfSpace;
            f.sphere = geometryName(e.text("socket_sphere"));
            f.halfSpace = geometryName(e.text("socket_half_space"));
            if (!isSphere(f.sphere))
                fail(e.where, ": socket_sphere '", e.text("socket_sphere"),
                     "' is not a ContactSphere of the model");
            if (!isHalfSpace(f.halfSpace))
                fail(e.where, ": socket_half_space '", e.text("socket_half_space"),
                     "' is not a ContactHalfSpace of the model");
            SmoothSphereHalfSpaceParameters& p = f.smooth;
            p.stiffness = e.number("stiffness", p.stiffness);
            p.dissipation = e.number("dissipation", p.dissipation);
            p.staticFriction = e.number("static_friction", p.staticFriction);
            p.dynamicFriction = e.number("dynamic_friction", p.dynamicFriction);
            p.viscousFriction = e.number("viscous_friction", p.viscousFriction);
            p.transitionVelocity = e.number("transition_velocity", p.transitionVelocity);
            p.constantContactForce = e.number(
                "derivative_smoothing", e.number("constant_contact_force", p.constantContactForce));
            p.hertzSmoothing = e.number("hertz_smoothing", p.hertzSmoothing);
            p.huntCrossleySmoothing = e.number("hunt_crossley_smoothing", p.huntCrossleySmoothing);
            checkSmoothSphereHalfSpaceParameters(p, e.where.c_str());
            cs.forces.push_back(f);
            continue;
        }
        // HuntCrossleyForce: materials per geometry, then one element per sphere-half-space pair.
        const double vt = e.number("transition_velocity", 0.01);
        std::vector<pugi::xml_node> params;
        collect(e.node, "HuntCrossleyForce::ContactParameters", params);
        std::vector<std::pair<std::string, HuntCrossleyMaterial>> geoms;
        for (pugi::xml_node pn : params) {
            const Element pe{pn, e.where};
            HuntCrossleyMaterial m;
            m.stiffness = pe.number("stiffness", 0.0);
            m.dissipation = pe.number("dissipation", 0.0);
            m.staticFriction = pe.number("static_friction", 0.0);
            m.dynamicFriction = pe.number("dynamic_friction", 0.0);
            m.viscousFriction = pe.number("viscous_friction", 0.0);
            std::istringstream is(pe.text("geometry"));
            for (std::string g; is >> g;) {
                g = geometryName(g);
                if (!isSphere(g) && !isHalfSpace(g))
                    fail(e.where, ": geometry '", g,
                         "' is not a ContactSphere or ContactHalfSpace of the model");
                geoms.emplace_back(g, m);
            }
        }
        std::vector<ContactForceSpec> pairs;
        for (const auto& [hs, hm] : geoms) {
            if (!isHalfSpace(hs)) continue;
            for (const auto& [sp, sm] : geoms) {
                if (!isSphere(sp)) continue;
                ContactForceSpec f;
                f.name = raw.name;
                f.line = raw.line;
                f.model = ContactForceModel::HuntCrossley;
                f.sphere = sp;
                f.halfSpace = hs;
                f.huntCrossley.sphere = sm;
                f.huntCrossley.halfSpace = hm;
                f.huntCrossley.transitionVelocity = vt;
                checkHuntCrossleyParameters(f.huntCrossley, e.where.c_str());
                pairs.push_back(f);
            }
        }
        if (pairs.size() > 1)
            for (auto& f : pairs) f.name += "/" + f.sphere;
        cs.forces.insert(cs.forces.end(), pairs.begin(), pairs.end());
    }
    return cs;
}

void addFootContactSpheres(ContactSpec& contact, const FootSpheresPlacement& p,
                           const std::string& prefix, const std::string& halfSpace,
                           const ContactForceSpec& force, const std::string& group) {
    if (!(p.footLength > 0))
        fail("addFootContactSpheres: footLength must be > 0, got ", p.footLength);
    if (!(p.radius > 0)) fail("addFootContactSpheres: radius must be > 0, got ", p.radius);
    if (!(p.footWidth >= 0))
        fail("addFootContactSpheres: footWidth must be >= 0, got ", p.footWidth);
    const double lat = p.right ? 1.0 : -1.0;  // lateral direction along z
    const double y = p.soleHeight + p.radius, L = p.footLength, w = 0.5 * p.footWidth - p.radius;
    struct Site {
        const char* suffix;
        double fraction, side;
        bool onToes;
    };
    const Site sites[] = {{"_heel", 0.12, 0.0, false},
                          {"_midfoot", 0.45, 0.6, false},
                          {"_met1", 0.72, -1.0, false},
                          {"_met5", 0.72, 1.0, false},
                          {"_toe", 0.93, -0.5, true}};
    for (const Site& s : sites) {
        ContactSphereSpec sp;
        sp.name = prefix + s.suffix;
        Eigen::Vector3d c(p.heelOffset + s.fraction * L, y, lat * s.side * w);
        if (s.onToes && p.toes != p.calcaneus) {
            sp.body = p.toes;
            c -= p.toesOrigin;  // toes frame parallel to the calcaneus frame at the default pose
        } else {
            sp.body = p.calcaneus;
        }
        sp.location = c;
        sp.radius = p.radius;
        contact.spheres.push_back(sp);
        ContactForceSpec f = force;
        f.name = sp.name;
        f.sphere = sp.name;
        f.halfSpace = halfSpace;
        f.group = group;
        contact.forces.push_back(f);
    }
}

ContactSet::ContactSet(const Model& model, const ContactSpec& spec, const SupportSurface& surface)
    : spec_(spec), surface_(surface), numBodies_(model.numBodies()) {
    auto bodyOf = [&](const std::string& body, const std::string& what) {
        if (body == "ground") return 0;
        const auto& names = model.bodyNames();
        const auto it = std::find(names.begin(), names.end(), body);
        if (it == names.end())
            fail(what, " is on body '", body, "', which is not in the model '", model.name(), "'");
        return static_cast<int>(it - names.begin());
    };
    std::map<std::string, int> groupIndex;
    for (const ContactForceSpec& f : spec.forces) {
        const std::string what = message("contact force '", f.name, "'");
        const auto sp = std::find_if(spec.spheres.begin(), spec.spheres.end(),
                                     [&](auto& s) { return s.name == f.sphere; });
        if (sp == spec.spheres.end()) fail(what, ": no contact sphere named '", f.sphere, "'");
        const auto hs = std::find_if(spec.halfSpaces.begin(), spec.halfSpaces.end(),
                                     [&](auto& h) { return h.name == f.halfSpace; });
        if (hs == spec.halfSpaces.end())
            fail(what, ": no contact half-space named '", f.halfSpace, "'");
        Pair p;
        p.model = f.model;
        p.sphereBody = bodyOf(sp->body, message("contact sphere '", sp->name, "'"));
        p.halfSpaceBody = bodyOf(hs->body, message("contact half-space '", hs->name, "'"));
        if (!(sp->radius > 0) || !std::isfinite(sp->radius))
            fail("contact sphere '", sp->name, "': radius must be > 0, got ", sp->radius);
        if (hs->onSupportSurface && p.halfSpaceBody != 0)
            fail("contact half-space '", hs->name,
                 "': only a half-space on ground can ride the support surface");
        p.sphereCenter = sp->location;
        p.radius = sp->radius;
        const Eigen::Matrix3d R = rotationBodyFixedXYZ(hs->orientation);
        p.planeOrigin = hs->location;
        p.planeNormal = -R.col(0);
        p.onSurface = hs->onSupportSurface;
        p.hc = f.huntCrossley;
        p.smooth = f.smooth;
        if (f.model == ContactForceModel::HuntCrossley)
            checkHuntCrossleyParameters(p.hc, what.c_str());
        else
            checkSmoothSphereHalfSpaceParameters(p.smooth, what.c_str());
        const std::string g = f.group.empty() ? sp->body : f.group;
        auto it = groupIndex.find(g);
        if (it == groupIndex.end()) {
            it = groupIndex.emplace(g, static_cast<int>(groups_.size())).first;
            groups_.push_back(g);
            groupPlane_.push_back(static_cast<int>(pairs_.size()));
        }
        p.group = it->second;
        pairs_.push_back(p);
        forceNames_.push_back(f.name);
    }
}

ContactData ContactSet::makeData() const {
    ContactData d;
    d.contacts.resize(pairs_.size());
    d.groupForce = Eigen::MatrixXd::Zero(numGroups(), 3);
    d.groupMoment = Eigen::MatrixXd::Zero(numGroups(), 3);
    d.groupCenterOfPressure = Eigen::MatrixXd::Zero(numGroups(), 3);
    return d;
}

SphereHalfSpaceGeometry ContactSet::calcGeometry(const Data& data, int force,
                                                 const SupportSurfaceKinematics& surface) const {
    const Pair& p = pairs_.at(force);
    const RigidBodyTreeData& k = data.tree;
    SphereHalfSpaceGeometry g;
    g.center = k.p[p.sphereBody] + k.R[p.sphereBody] * p.sphereCenter;
    g.radius = p.radius;
    g.planePoint = k.p[p.halfSpaceBody] + k.R[p.halfSpaceBody] * p.planeOrigin;
    g.normal = k.R[p.halfSpaceBody] * p.planeNormal;
    g.sphereMotion.origin = k.p[p.sphereBody];
    g.sphereMotion.velocity = stationVelocity(k, p.sphereBody, Eigen::Vector3d::Zero());
    g.sphereMotion.angularVelocity = k.v[p.sphereBody].head<3>();
    g.halfSpaceMotion.origin = k.p[p.halfSpaceBody];
    if (p.halfSpaceBody != 0) {
        g.halfSpaceMotion.velocity = stationVelocity(k, p.halfSpaceBody, Eigen::Vector3d::Zero());
        g.halfSpaceMotion.angularVelocity = k.v[p.halfSpaceBody].head<3>();
    }
    if (p.onSurface) {
        g.planePoint += surface.position;
        g.halfSpaceMotion.velocity += surface.velocity;
    }
    return g;
}

PointContactForce ContactSet::calcForce(int force, const SphereHalfSpaceGeometry& g) const {
    const Pair& p = pairs_.at(force);
    return p.model == ContactForceModel::HuntCrossley ? calcHuntCrossleyForce(p.hc, g)
                                                      : calcSmoothSphereHalfSpaceForce(p.smooth, g);
}

void ContactSet::computeForces(const Model& model, const Data& data, double t, ContactData& out,
                               BodyForces* forces) const {
    if (static_cast<int>(out.contacts.size()) != numForces() ||
        out.groupForce.rows() != numGroups())
        fail(
            "ContactSet::computeForces: the ContactData was not made by this ContactSet "
            "(makeData)");
    if (model.numBodies() != numBodies_)
        fail("ContactSet::computeForces: the set was made for a model with ", numBodies_,
             " bodies; '", model.name(), "' has ", model.numBodies());
    if (forces && forces->rows() != model.numBodies())
        fail("ContactSet::computeForces: body forces have ", forces->rows(),
             " rows, the model has ", model.numBodies(), " bodies");
    out.surface = surface_.calcKinematics(t);
    out.groupForce.setZero();
    out.groupMoment.setZero();
    out.potentialEnergy = 0.0;
    const RigidBodyTreeData& k = data.tree;
    for (size_t i = 0; i < pairs_.size(); ++i) {
        const Pair& p = pairs_[i];
        const SphereHalfSpaceGeometry g = calcGeometry(data, static_cast<int>(i), out.surface);
        PointContactForce& c = out.contacts[i] = calcForce(static_cast<int>(i), g);
        if (!c.active) continue;
        out.potentialEnergy += c.potentialEnergy;
        out.groupForce.row(p.group) += c.force.transpose();
        out.groupMoment.row(p.group) += c.point.cross(c.force).transpose();
        if (forces) {
            const Eigen::Vector3d r = c.point - k.p[p.sphereBody];
            forces->row(p.sphereBody).head<3>() += r.cross(c.force).transpose();
            forces->row(p.sphereBody).tail<3>() += c.force.transpose();
            if (p.halfSpaceBody != 0) {
                const Eigen::Vector3d r2 = c.point - k.p[p.halfSpaceBody];
                forces->row(p.halfSpaceBody).head<3>() -= r2.cross(c.force).transpose();
                forces->row(p.halfSpaceBody).tail<3>() -= c.force.transpose();
            }
        }
    }
    // Center of pressure on each group's plane: r = p0 + n x M_p0 / (n . F).
    for (int gi = 0; gi < numGroups(); ++gi) {
        const Pair& p = pairs_[groupPlane_[gi]];
        Eigen::Vector3d p0 = k.p[p.halfSpaceBody] + k.R[p.halfSpaceBody] * p.planeOrigin;
        if (p.onSurface) p0 += out.surface.position;
        const Eigen::Vector3d n = k.R[p.halfSpaceBody] * p.planeNormal;
        const Eigen::Vector3d F = out.groupForce.row(gi).transpose();
        const Eigen::Vector3d M0 = out.groupMoment.row(gi).transpose() - p0.cross(F);
        const double fn = n.dot(F);
        if (std::abs(fn) > 1e-9)
            out.groupCenterOfPressure.row(gi) = (p0 + n.cross(M0) / fn).transpose();
        else
            out.groupCenterOfPressure.row(gi).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
}

}  // namespace neuromech
