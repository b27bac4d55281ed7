#include <Simbody.h>

#include <algorithm>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/model.hpp"

namespace neuromech {

ModelSpec lockCoordinates(const ModelSpec& spec, const std::vector<std::string>& names,
                          const std::vector<double>& values) {
    if (!values.empty() && values.size() != names.size())
        fail("lockCoordinates: ", names.size(), " coordinate names but ", values.size(),
             " values; give one value per name or none");
    ModelSpec out = spec;
    // The pose at which the frozen joints are welded: defaults with the locked values.
    std::shared_ptr<const Model> full = Model::build(spec);
    Eigen::VectorXd q = full->defaultQ();
    for (size_t i = 0; i < names.size(); ++i) {
        const int qi = full->coordinateIndex(names[i]);
        if (!values.empty()) {
            if (!std::isfinite(values[i]))
                fail("lockCoordinates: value for '", names[i], "' is not finite");
            q[qi] = values[i];
        }
    }
    Data data(*full);
    setPosition(*full, data, q);

    for (size_t i = 0; i < names.size(); ++i) {
        const std::string& name = names[i];
        const double value = q[full->coordinateIndex(name)];
        for (JointSpec& j : out.joints) {
            auto it = std::find_if(j.coordinates.begin(), j.coordinates.end(),
                                   [&](const CoordinateSpec& c) { return c.name == name; });
            if (it == j.coordinates.end()) continue;
            for (const CouplerSpec& cs : out.couplers)
                if (cs.enabled && (cs.dependentCoordinate == name ||
                                   std::count(cs.independentCoordinates.begin(),
                                              cs.independentCoordinates.end(), name)))
                    fail("lockCoordinates: coordinate '", name, "' takes part in constraint '",
                         cs.name, "'; unlock it or remove the constraint first");
            const bool last = j.coordinates.size() == 1;
            if (last) {
                // Freeze the whole joint: weld its child frame at the current relative pose.
                const int pb = full->bodyIndex(j.parentFrame.body);
                const int cb = full->bodyIndex(j.childFrame.body);
                const Eigen::Isometry3d X_GF =
                    calcBodyTransform(*full, data, pb) * frameTransform(j.parentFrame);
                const Eigen::Isometry3d X_GM =
                    calcBodyTransform(*full, data, cb) * frameTransform(j.childFrame);
                const Eigen::Isometry3d X_PF2 =
                    frameTransform(j.parentFrame) * (X_GF.inverse() * X_GM);
                j.parentFrame.translation = X_PF2.translation();
                j.parentFrame.orientation = bodyFixedXYZFromRotation(X_PF2.linear());
                j.type = JointType::Weld;
                j.coordinates.clear();
                for (auto& ax : j.spatialTransform) {
                    ax.coordinates.clear();
                    ax.function = FunctionSpec::constant(0.0);
                }
            } else if (j.type == JointType::Custom) {
                for (auto& ax : j.spatialTransform) {
                    if (std::find(ax.coordinates.begin(), ax.coordinates.end(), name) ==
                        ax.coordinates.end())
                        continue;
                    ax.function = FunctionSpec::constant(Function1D(ax.function).value(value));
                    ax.coordinates.clear();
                }
                j.coordinates.erase(it);
            } else {
                fail("lockCoordinates: coordinate '", name, "' belongs to joint '", j.name,
                     "', whose type allows locking all of its coordinates together only");
            }
            break;
        }
    }
    // A passive force on a locked coordinate does no work: the weld carries it.
    out.forces.erase(std::remove_if(out.forces.begin(), out.forces.end(),
                                    [&](const RawElementSpec& f) {
                                        return isCoordinateForce(f) &&
                                               std::count(names.begin(), names.end(),
                                                          coordinateForceCoordinate(f));
                                    }),
                     out.forces.end());
    return out;
}

}  // namespace neuromech
