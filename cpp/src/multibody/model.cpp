#include "neuromech/multibody/model.hpp"

#include <Simbody.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

struct Model::Impl {
    SimTK::MultibodySystem system;
    SimTK::SimbodyMatterSubsystem matter{system};
    std::vector<SimTK::MobilizedBodyIndex> mobods;  // by our body index (0 = ground)
    SimTK::State defaultState;  // realized to Model stage with Euler angles (as OpenSim)
    RigidBodyTree tree;         // the same bodies and mobilizers for neuromech's own kernels
};

Model::~Model() = default;

namespace {

std::string where(const ModelSpec& spec, int line) {
    std::string s =
        spec.sourceFile.empty() ? std::string("model '") + spec.name + "'" : spec.sourceFile;
    if (line > 0) s += message(":", line);
    return s;
}

// Checks a body's mass properties: finite, mass >= 0, inertia symmetric positive semi-definite
// and satisfying the triangle inequality (a physical rigid body).
void validateBody(const ModelSpec& spec, const BodySpec& b) {
    const std::string at = where(spec, b.line) + ": body '" + b.name + "'";
    if (!std::isfinite(b.mass) || b.mass < 0)
        fail(at, " has mass ", b.mass, "; expected a finite value >= 0 kg");
    if (!b.massCenter.allFinite()) fail(at, " has a non-finite mass_center");
    if (!b.inertia.allFinite()) fail(at, " has a non-finite inertia");
    Eigen::Matrix3d I = inertiaMatrix(b.inertia);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
    const Eigen::Vector3d ev = es.eigenvalues();
    const double scale = std::max(1e-12, ev.cwiseAbs().maxCoeff());
    if (ev.minCoeff() < -1e-9 * scale)
        fail(at, " has an inertia that is not positive semi-definite (principal moments ", ev(0),
             ", ", ev(1), ", ", ev(2), " kg m^2); expected all >= 0");
    const double tol = 1e-9 * scale;
    if (ev(0) + ev(1) < ev(2) - tol || ev(0) + ev(2) < ev(1) - tol || ev(1) + ev(2) < ev(0) - tol)
        fail(at, " has principal moments ", ev(0), ", ", ev(1), ", ", ev(2),
             " kg m^2 that violate the triangle inequality of a rigid body");
    if (b.mass == 0 && ev.maxCoeff() > 0) fail(at, " is massless but has a non-zero inertia");
}

int expectedCoordinates(const JointSpec& j) {
    switch (j.type) {
        case JointType::Weld:
            return 0;
        case JointType::Pin:
        case JointType::Slider:
            return 1;
        case JointType::Universal:
            return 2;
        case JointType::Ball:
        case JointType::Gimbal:
        case JointType::Planar:
            return 3;
        case JointType::Free:
            return 6;
        case JointType::Custom:
            return -1;
    }
    return -1;
}

// The tree's joint model of a spec joint type (the same Simbody mobilizer).
JointModel jointModelOf(JointType t) {
    switch (t) {
        case JointType::Weld:
            return JointModel::Weld;
        case JointType::Pin:
            return JointModel::Pin;
        case JointType::Slider:
            return JointModel::Slider;
        case JointType::Ball:
            return JointModel::Ball;
        case JointType::Free:
            return JointModel::Free;
        case JointType::Universal:
            return JointModel::Universal;
        case JointType::Planar:
            return JointModel::Planar;
        case JointType::Gimbal:
            return JointModel::Gimbal;
        case JointType::Custom:
            return JointModel::Custom;
    }
    return JointModel::Weld;
}

// Constraint function x0 - f(x1): OpenSim's CoordinateCouplerConstraint residual.
class CouplerResidual : public SimTK::Function {
  public:
    explicit CouplerResidual(const FunctionSpec& f) : f_(f) {}
    double calcValue(const SimTK::Vector& x) const override { return x[0] - f_.value(x[1]); }
    double calcDerivative(const SimTK::Array_<int>& c, const SimTK::Vector& x) const override {
        if (c.size() == 1) return c[0] == 0 ? 1.0 : -f_.derivative(x[1], 1);
        for (int k : c)
            if (k != 1) return 0.0;
        return -f_.derivative(x[1], static_cast<int>(c.size()));
    }
    int getArgumentSize() const override { return 2; }
    int getMaxDerivativeOrder() const override { return 3; }

  private:
    Function1D f_;
};

}  // namespace

std::shared_ptr<const Model> Model::build(const ModelSpec& spec) {
    std::shared_ptr<Model> m(new Model());
    m->spec_ = spec;
    m->impl_ = std::make_unique<Impl>();
    Impl& impl = *m->impl_;
    const int nb = static_cast<int>(spec.bodies.size());

    if (!spec.gravity.allFinite()) fail(where(spec, 0), ": gravity is not finite");
    // Bodies: unique names, valid mass properties.
    m->bodyNames_.push_back("ground");
    m->bodyIndex_["ground"] = 0;
    for (const BodySpec& b : spec.bodies) {
        if (b.name.empty()) fail(where(spec, b.line), ": a body has no name");
        if (m->bodyIndex_.count(b.name))
            fail(where(spec, b.line), ": duplicate body name '", b.name, "'");
        validateBody(spec, b);
        m->bodyIndex_[b.name] = static_cast<int>(m->bodyNames_.size());
        m->bodyNames_.push_back(b.name);
    }
    auto bodyOf = [&](const std::string& name, const std::string& what, int line) {
        auto it = m->bodyIndex_.find(name);
        if (it == m->bodyIndex_.end())
            fail(where(spec, line), ": ", what, " refers to body '", name,
                 "', which is not in the model");
        return it->second;
    };

    // Joints: references, coordinate counts, unique coordinate names.
    std::set<std::string> coordSeen, jointSeen;
    for (const JointSpec& j : spec.joints) {
        const std::string at = "joint '" + j.name + "'";
        if (!jointSeen.insert(j.name).second)
            fail(where(spec, j.line), ": duplicate joint name '", j.name, "'");
        bodyOf(j.parentFrame.body, at + " parent frame", j.line);
        bodyOf(j.childFrame.body, at + " child frame", j.line);
        if (j.parentFrame.body == j.childFrame.body)
            fail(where(spec, j.line), ": ", at, " connects body '", j.parentFrame.body,
                 "' to itself");
        for (const FrameSpec* f : {&j.parentFrame, &j.childFrame})
            if (!f->translation.allFinite() || !f->orientation.allFinite())
                fail(where(spec, j.line), ": ", at, " frame '", f->name,
                     "' has a non-finite offset");
        const int expected = expectedCoordinates(j);
        const int n = static_cast<int>(j.coordinates.size());
        if (expected >= 0 && n != expected)
            fail(where(spec, j.line), ": ", at, " has ", n, " coordinates; this joint type needs ",
                 expected);
        if (j.type == JointType::Custom) {
            if (n < 1 || n > 6)
                fail(where(spec, j.line), ": ", at, " (CustomJoint) has ", n,
                     " coordinates; expected 1 to 6");
            for (int a = 0; a < 6; ++a) {
                const TransformAxisSpec& ax = j.spatialTransform[a];
                if (ax.coordinates.size() > 1)
                    fail(where(spec, j.line), ": ", at, " transform axis ", a, " depends on ",
                         ax.coordinates.size(),
                         " coordinates; only single-coordinate functions are supported");
                for (const auto& c : ax.coordinates) {
                    bool found = false;
                    for (const auto& cs : j.coordinates) found = found || cs.name == c;
                    if (!found)
                        fail(where(spec, j.line), ": ", at, " transform axis ", a,
                             " uses coordinate '", c, "', which the joint does not define");
                }
                if (!ax.axis.allFinite() || ax.axis.norm() < 1e-12)
                    fail(where(spec, j.line), ": ", at, " transform axis ", a,
                         " is not a valid axis");
                ax.function.validate(where(spec, j.line) + ": " + at + " transform axis " +
                                     std::to_string(a));
            }
            for (int s = 0; s <= 3; s += 3) {
                const auto& a0 = j.spatialTransform[s].axis;
                const auto& a1 = j.spatialTransform[s + 1].axis;
                const auto& a2 = j.spatialTransform[s + 2].axis;
                if (a0.cross(a1).norm() < 1e-5 || a0.cross(a2).norm() < 1e-5 ||
                    a1.cross(a2).norm() < 1e-5)
                    fail(where(spec, j.line), ": ", at, " has collinear ",
                         s == 0 ? "rotation" : "translation", " axes");
            }
        }
        for (const CoordinateSpec& c : j.coordinates) {
            if (c.name.empty())
                fail(where(spec, c.line), ": ", at, " has a coordinate with no name");
            if (!coordSeen.insert(c.name).second)
                fail(where(spec, c.line), ": duplicate coordinate name '", c.name, "'");
            if (!std::isfinite(c.defaultValue) || !std::isfinite(c.defaultSpeed))
                fail(where(spec, c.line), ": coordinate '", c.name, "' has a non-finite default");
            if (c.rangeMin > c.rangeMax)
                fail(where(spec, c.line), ": coordinate '", c.name, "' has range [", c.rangeMin,
                     ", ", c.rangeMax, "]; expected min <= max");
        }
    }

    // Tree topology: every body reached from ground exactly once.
    std::vector<int> attached(nb + 1, -1);  // joint that attaches each body
    attached[0] = -2;
    std::vector<int> order;  // joints in build order
    std::vector<bool> reversedTopo(spec.joints.size(), false), used(spec.joints.size(), false);
    bool progress = true;
    while (progress) {
        progress = false;
        for (size_t k = 0; k < spec.joints.size(); ++k) {
            if (used[k]) continue;
            const int p = m->bodyIndex_[spec.joints[k].parentFrame.body];
            const int c = m->bodyIndex_[spec.joints[k].childFrame.body];
            const bool pIn = attached[p] != -1, cIn = attached[c] != -1;
            if (pIn && cIn)
                fail(where(spec, spec.joints[k].line), ": joint '", spec.joints[k].name,
                     "' closes a kinematic loop between '", spec.joints[k].parentFrame.body,
                     "' and '", spec.joints[k].childFrame.body,
                     "'; loops must be modeled with a constraint");
            if (!pIn && !cIn) continue;
            used[k] = true;
            reversedTopo[k] = !pIn;
            attached[pIn ? c : p] = static_cast<int>(k);
            order.push_back(static_cast<int>(k));
            progress = true;
        }
    }
    for (int b = 1; b <= nb; ++b)
        if (attached[b] == -1)
            fail(where(spec, spec.bodies[b - 1].line), ": body '", spec.bodies[b - 1].name,
                 "' is not connected to ground by any chain of joints");
    for (size_t k = 0; k < spec.joints.size(); ++k)
        if (!used[k])
            fail(where(spec, spec.joints[k].line), ": joint '", spec.joints[k].name,
                 "' is not connected to ground");

    // Build mobilized bodies in tree order, and the same tree for neuromech's kernels.
    int numCoordinates = 0;
    for (const JointSpec& j : spec.joints) numCoordinates += static_cast<int>(j.coordinates.size());
    impl.tree = RigidBodyTree(nb + 1, numCoordinates, spec.gravity);
    std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> coordMobod;  // per coordinate: mobility
    impl.mobods.assign(nb + 1, SimTK::MobilizedBodyIndex());
    impl.mobods[0] = SimTK::GroundIndex;
    auto rigidBody = [&](int b) {
        const BodySpec& bs = spec.bodies[b - 1];
        const SimTK::Vec3 com(bs.massCenter.x(), bs.massCenter.y(), bs.massCenter.z());
        SimTK::Inertia Icom(SimTK::Vec3(bs.inertia[0], bs.inertia[1], bs.inertia[2]),
                            SimTK::Vec3(bs.inertia[3], bs.inertia[4], bs.inertia[5]));
        return SimTK::Body::Rigid(
            SimTK::MassProperties(bs.mass, com, Icom.shiftFromMassCenter(-com, bs.mass)));
    };
    for (int k : order) {
        const JointSpec& j = spec.joints[k];
        const bool rev = reversedTopo[k];
        const int pb = m->bodyIndex_[j.parentFrame.body], cb = m->bodyIndex_[j.childFrame.body];
        const int inbBody = reversedTopo[k] ? cb : pb, outBody = reversedTopo[k] ? pb : cb;
        SimTK::Transform X_inb =
            toSimTK(frameTransform(reversedTopo[k] ? j.childFrame : j.parentFrame));
        SimTK::Transform X_out =
            toSimTK(frameTransform(reversedTopo[k] ? j.parentFrame : j.childFrame));
        SimTK::MobilizedBody& inb = impl.matter.updMobilizedBody(impl.mobods[inbBody]);
        const SimTK::Body::Rigid body = rigidBody(outBody);
        const auto dir = rev ? SimTK::MobilizedBody::Reverse : SimTK::MobilizedBody::Forward;
        SimTK::MobilizedBodyIndex idx;
        switch (j.type) {
            case JointType::Weld:
                idx = SimTK::MobilizedBody::Weld(inb, X_inb, body, X_out).getMobilizedBodyIndex();
                break;
            case JointType::Pin:
                idx =
                    SimTK::MobilizedBody::Pin(inb, X_inb, body, X_out, dir).getMobilizedBodyIndex();
                break;
            case JointType::Slider:
                idx = SimTK::MobilizedBody::Slider(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Ball:
                idx = SimTK::MobilizedBody::Ball(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Free:
                idx = SimTK::MobilizedBody::Free(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Universal:
                idx = SimTK::MobilizedBody::Universal(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Planar:
                idx = SimTK::MobilizedBody::Planar(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Gimbal:
                idx = SimTK::MobilizedBody::Gimbal(inb, X_inb, body, X_out, dir)
                          .getMobilizedBodyIndex();
                break;
            case JointType::Custom: {
                // OpenSim CustomJoint: Simbody FunctionBased mobilizer, 3 rotations then 3
                // translations.
                std::vector<const SimTK::Function*> fns(6);
                std::vector<std::vector<int>> idxs(6);
                std::vector<SimTK::Vec3> axes(6);
                for (int a = 0; a < 6; ++a) {
                    const TransformAxisSpec& ax = j.spatialTransform[a];
                    for (const auto& cn : ax.coordinates)
                        for (size_t ci = 0; ci < j.coordinates.size(); ++ci)
                            if (j.coordinates[ci].name == cn)
                                idxs[a].push_back(static_cast<int>(ci));
                    fns[a] = makeSimTKFunction(ax.function, static_cast<int>(idxs[a].size()));
                    axes[a] = SimTK::Vec3(ax.axis.x(), ax.axis.y(), ax.axis.z());
                }
                SimTK::Array_<const SimTK::Function*> sfns(fns);
                SimTK::Array_<SimTK::Array_<int>> sidx;
                for (auto& v : idxs) sidx.push_back(SimTK::Array_<int>(v));
                SimTK::Array_<SimTK::Vec3> saxes(axes);
                idx = SimTK::MobilizedBody::FunctionBased(inb, X_inb, body, X_out,
                                                          static_cast<int>(j.coordinates.size()),
                                                          sfns, sidx, saxes, dir)
                          .getMobilizedBodyIndex();
                break;
            }
        }
        impl.mobods[outBody] = idx;
        {
            TreeJoint tj;
            tj.body = outBody;
            tj.parent = inbBody;
            tj.reversed = rev;
            tj.uStart = static_cast<int>(m->coordNames_.size());
            tj.nu = static_cast<int>(j.coordinates.size());
            const Eigen::Isometry3d X_PF = frameTransform(rev ? j.childFrame : j.parentFrame);
            const Eigen::Isometry3d X_BM = frameTransform(rev ? j.parentFrame : j.childFrame);
            tj.R_PF = X_PF.linear();
            tj.p_PF = X_PF.translation();
            tj.R_MB = X_BM.linear().transpose();
            tj.p_MB = -(tj.R_MB * X_BM.translation());
            const BodySpec& bs = spec.bodies[outBody - 1];
            tj.mass = bs.mass;
            tj.com = bs.massCenter;
            tj.inertiaCom = inertiaMatrix(bs.inertia);
            tj.type = jointModelOf(j.type);
            if (j.type == JointType::Custom) {
                for (int a = 0; a < 6; ++a) {
                    const TransformAxisSpec& ax = j.spatialTransform[a];
                    tj.functions[a] = Function1D(ax.function);
                    for (const auto& cn : ax.coordinates)
                        for (size_t ci = 0; ci < j.coordinates.size(); ++ci)
                            if (j.coordinates[ci].name == cn)
                                tj.coordinate[a] = static_cast<int>(ci);
                    // Simbody normalizes the axes (FunctionBasedImpl: Arot, Atrans).
                    (a < 3 ? tj.axesRot : tj.axesTrans).col(a % 3) = ax.axis.normalized();
                }
            }
            impl.tree.addJoint(std::move(tj));
        }
        for (size_t ci = 0; ci < j.coordinates.size(); ++ci)
            coordMobod.emplace_back(idx, static_cast<int>(ci));
        for (const CoordinateSpec& c : j.coordinates) {
            m->coordIndex_[c.name] = static_cast<int>(m->coordNames_.size());
            m->coordNames_.push_back(c.name);
            m->coordRotational_.push_back(c.rotational);
        }
    }

    impl.tree.finalize();

    // Coordinate couplers: q_dep - f(q_indep) = 0.
    auto coordLocation = [&](const std::string& name, const CouplerSpec& cs) {
        for (int k : order) {
            const JointSpec& j = spec.joints[k];
            for (size_t ci = 0; ci < j.coordinates.size(); ++ci)
                if (j.coordinates[ci].name == name) {
                    const int b = reversedTopo[k] ? m->bodyIndex_[j.parentFrame.body]
                                                  : m->bodyIndex_[j.childFrame.body];
                    return std::make_pair(impl.mobods[b],
                                          SimTK::MobilizerQIndex(static_cast<int>(ci)));
                }
        }
        fail(where(spec, cs.line), ": CoordinateCouplerConstraint '", cs.name,
             "' refers to coordinate '", name, "', which is not in the model");
    };
    for (const CouplerSpec& cs : spec.couplers) {
        if (!cs.enabled) continue;
        if (cs.independentCoordinates.size() != 1)
            fail(where(spec, cs.line), ": CoordinateCouplerConstraint '", cs.name, "' has ",
                 cs.independentCoordinates.size(),
                 " independent coordinates; only one is supported");
        cs.function.validate(where(spec, cs.line) + ": CoordinateCouplerConstraint '" + cs.name +
                             "'");
        SimTK::Array_<SimTK::MobilizedBodyIndex> bodies;
        SimTK::Array_<SimTK::MobilizerQIndex> qs;
        for (const std::string& n : {cs.dependentCoordinate, cs.independentCoordinates[0]}) {
            auto loc = coordLocation(n, cs);
            bodies.push_back(loc.first);
            qs.push_back(loc.second);
        }
        SimTK::Constraint::CoordinateCoupler(impl.matter, new CouplerResidual(cs.function), bodies,
                                             qs);
    }

    // Markers.
    std::set<std::string> markerSeen;
    for (const MarkerSpec& mk : spec.markers) {
        if (!markerSeen.insert(mk.name).second)
            fail(where(spec, mk.line), ": duplicate marker name '", mk.name, "'");
        if (!mk.location.allFinite())
            fail(where(spec, mk.line), ": marker '", mk.name, "' has a non-finite location");
        m->markerIndex_[mk.name] = static_cast<int>(m->markerNames_.size());
        m->markerNames_.push_back(mk.name);
        m->markerBody_.push_back(bodyOf(mk.body, "marker '" + mk.name + "'", mk.line));
        m->markerLocation_.push_back(mk.location);
    }

    // Ball and Free mobilizers use Euler angles (body-fixed X-Y-Z) instead of quaternions, as in
    // OpenSim (Model::initializeState): one q per coordinate. The flag is a Model-stage variable of
    // a state, so it is set on a kept copy of the System's default state (which stays in
    // quaternions). In Euler-angle mode Simbody still allocates a mobilizer's maximum number of q
    // (4 for Ball, 7 for Free) and leaves the last one unused, so the state's q vector is longer
    // than the coordinate list and coordinate i's value sits at stateQIndex_[i] (OpenSim's state
    // has the same gaps). Speeds have no gaps: u follows the coordinate order exactly.
    impl.system.realizeTopology();
    impl.defaultState = impl.system.getDefaultState();
    SimTK::State& s = impl.defaultState;
    impl.matter.setUseEulerAngles(s, true);
    impl.system.realizeModel(s);
    m->nq_ = static_cast<int>(m->coordNames_.size());
    m->nu_ = s.getNU();
    if (m->nu_ != m->nq_ || s.getNQ() < m->nq_)
        fail(where(spec, 0), ": internal: ", s.getNQ(), " q and ", m->nu_, " u for ", m->nq_,
             " coordinates");
    const int q0 = s.getQStart(impl.matter.getMySubsystemIndex());
    const int u0 = s.getUStart(impl.matter.getMySubsystemIndex());
    m->stateQIndex_.resize(m->nq_);
    for (int i = 0; i < m->nq_; ++i) {
        const SimTK::MobilizedBody& mb = impl.matter.getMobilizedBody(coordMobod[i].first);
        m->stateQIndex_[i] = q0 + mb.getFirstQIndex(s) + coordMobod[i].second;
        if (u0 + mb.getFirstUIndex(s) + coordMobod[i].second != i)
            fail(where(spec, 0), ": internal: coordinate '", m->coordNames_[i],
                 "' is not at its place in the state's u");
    }

    m->defaultQ_.resize(m->nq_);
    m->defaultU_.resize(m->nu_);
    m->rangeMin_.resize(m->nq_);
    m->rangeMax_.resize(m->nq_);
    for (int k : order)
        for (const CoordinateSpec& c : spec.joints[k].coordinates) {
            const int i = m->coordIndex_[c.name];
            m->defaultQ_[i] = c.defaultValue;
            m->defaultU_[i] = c.defaultSpeed;
            m->rangeMin_[i] = c.rangeMin;
            m->rangeMax_[i] = c.rangeMax;
        }
    for (const BodySpec& b : spec.bodies) m->totalMass_ += b.mass;
    m->coordForces_ = readCoordinateForces(spec, m->coordNames_, m->coordRotational_);
    return m;
}

std::vector<std::string> Model::jointNames() const {
    std::vector<std::string> names;
    for (const auto& j : spec_.joints) names.push_back(j.name);
    return names;
}

namespace {
int lookup(const std::unordered_map<std::string, int>& map, const std::string& name,
           const char* kind, const std::vector<std::string>& all) {
    auto it = map.find(name);
    if (it != map.end()) return it->second;
    std::string list;
    for (size_t i = 0; i < all.size() && i < 40; ++i) list += (i ? ", " : "") + all[i];
    failIndex("no ", kind, " named '", name, "' in the model; it has: ", list,
              all.size() > 40 ? ", ..." : "");
}
}  // namespace

int Model::coordinateIndex(const std::string& name) const {
    return lookup(coordIndex_, name, "coordinate", coordNames_);
}
int Model::bodyIndex(const std::string& name) const {
    return lookup(bodyIndex_, name, "body", bodyNames_);
}
int Model::markerIndex(const std::string& name) const {
    return lookup(markerIndex_, name, "marker", markerNames_);
}

double Model::bodyMass(int body) const {
    if (body < 0 || body >= numBodies())
        failIndex("body index ", body, " out of range [0, ", numBodies(), ")");
    return body == 0 ? 0.0 : spec_.bodies[body - 1].mass;
}
Eigen::Vector3d Model::bodyMassCenter(int body) const {
    if (body < 0 || body >= numBodies())
        failIndex("body index ", body, " out of range [0, ", numBodies(), ")");
    return body == 0 ? Eigen::Vector3d::Zero() : spec_.bodies[body - 1].massCenter;
}

const SimTK::MultibodySystem& Model::system() const { return impl_->system; }
const RigidBodyTree& Model::tree() const { return impl_->tree; }
const SimTK::State& Model::defaultState() const { return impl_->defaultState; }
const SimTK::SimbodyMatterSubsystem& Model::matter() const { return impl_->matter; }
const SimTK::MobilizedBody& Model::mobilizedBody(int body) const {
    if (body < 0 || body >= numBodies())
        failIndex("body index ", body, " out of range [0, ", numBodies(), ")");
    return impl_->matter.getMobilizedBody(impl_->mobods[body]);
}

std::string Model::summary() const {
    std::ostringstream os;
    os << "neuromech.Model '" << spec_.name << "'";
    if (!spec_.sourceFile.empty()) os << " from " << spec_.sourceFile;
    os << "\n  bodies: " << numBodies() - 1 << " (+ ground), total mass " << totalMass_ << " kg";
    os << "\n  joints: " << spec_.joints.size() << ", coordinates (q): " << nq_;
    os << "\n  markers: " << spec_.markers.size()
       << ", forces kept for later modules: " << spec_.forces.size();
    if (!coordForces_.empty()) {
        os << "\n  passive coordinate forces (applied in the dynamics):";
        for (const std::string& n : coordForces_.elementNames()) os << " " << n;
    }
    os << "\n  gravity: [" << spec_.gravity.transpose() << "] m/s^2";
    os << "\n  coordinates:";
    for (size_t i = 0; i < coordNames_.size(); ++i)
        os << (i % 6 ? " " : "\n    ") << coordNames_[i];
    return os.str();
}

}  // namespace neuromech
