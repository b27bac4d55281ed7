#pragma once
/// @file geometry_path.hpp
/// Muscle-tendon paths resolved against a Model: lengths, lengthening speeds and moment arms of
/// all paths at once, as OpenSim's GeometryPath computes them: straight segments between the
/// active path points and, where a PathWrap's surface (WrapCylinder, WrapSphere, WrapEllipsoid)
/// is crossed, the tangent points and the path on the surface (wrapping.hpp). For the speed and
/// the moment arms the tangent points are fixed on the surface's body (OpenSim's PathWrapPoint):
/// the speed is the sum of the straight segments' lengthening speeds, and the moment arms
/// r = -dl/du = J^T f are the generalized forces of a unit tension (OpenSim's MomentArmSolver),
/// plus the coordinate dependence of moving path points. Without wrapping, and for cylinders
/// and spheres (whose surface paths are shortest paths), these are the exact derivatives of the
/// length; for ellipsoids they are OpenSim's approximation.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "neuromech/multibody/data.hpp"
#include "neuromech/muscle/path_spec.hpp"
#include "neuromech/muscle/wrapping.hpp"

namespace neuromech {

/// The paths of a set of muscles, checked and resolved (body and coordinate indices).
class PathSet {
  public:
    /// Paths over the wrap objects of the model's spec (readWrapObjects(model.spec())).
    /// Throws std::invalid_argument naming the path (names[i]) and the point or wrap at fault: a
    /// point on a missing body, a condition or motion on a missing coordinate, fewer than 2
    /// points, a PathWrap naming a missing or unsupported wrap object (WrapTorus, obstacle sets),
    /// a wrap object on a missing body, a bad quadrant, method or range.
    PathSet(const Model& model, const std::vector<PathSpec>& paths,
            const std::vector<std::string>& names);
    /// Paths over the given wrap objects (PathWrapSpec::wrapObject names one of them).
    PathSet(const Model& model, const std::vector<PathSpec>& paths,
            const std::vector<std::string>& names, const std::vector<WrapObjectSpec>& wrapObjects);

    int size() const { return static_cast<int>(paths_.size()); }
    const std::vector<std::string>& names() const { return names_; }

    /// Lengths [m] at the pose in data into `lengths` [size()].
    void computeLengths(const Model& model, const Data& data,
                        Eigen::Ref<Eigen::VectorXd> lengths) const;
    /// Lengthening speeds [m/s] at the state in data (setState) into `speeds` [size()].
    void computeSpeeds(const Model& model, const Data& data,
                       Eigen::Ref<Eigen::VectorXd> speeds) const;
    /// Moment arms R [size() x nu], R(i, j) = -d l_i / d u_j [m or dimensionless], at the pose.
    void computeMomentArms(const Model& model, Data& data, Eigen::Ref<Eigen::MatrixXd> R) const;
    /// Lengths [size()] and moment arms [size() x nu] with one walk of each path's geometry.
    void computeLengthsAndMomentArms(const Model& model, Data& data,
                                     Eigen::Ref<Eigen::VectorXd> lengths,
                                     Eigen::Ref<Eigen::MatrixXd> R) const;
    /// Ground positions of path `i`'s current points at the pose in data [k x 3]: the active path
    /// points and the tangent points of its wraps, in order (OpenSim's current path).
    Eigen::MatrixXd activePoints(const Model& model, const Data& data, int i) const;
    /// The current points of path `i` at the pose in data, with bodies and wrap information
    /// (scratch of this PathSet: valid until its next call).
    const std::vector<WrappedPathPoint>& currentPath(const Model& model, const Data& data,
                                                     int i) const;
    /// Whether path `i` has PathWraps.
    bool wraps(int i) const { return !paths_.at(i).wraps.empty(); }

  private:
    void momentArms(const Model& model, Data& data, Eigen::Ref<Eigen::MatrixXd> R,
                    Eigen::Ref<Eigen::VectorXd>* lengths) const;
    struct Point {
        int body = 0;
        Eigen::Vector3d location = Eigen::Vector3d::Zero();
        int kind = 0;         // 0 fixed, 1 conditional, 2 moving
        int coordinate = -1;  // conditional
        double rangeMin = 0, rangeMax = 0;
        int axisCoordinate[3] = {-1, -1, -1};  // moving
        Function1D axisFunction[3];
    };
    struct Path {
        std::vector<Point> points;
        std::vector<PathWrapUse> wraps;
    };
    std::vector<Path> paths_;
    std::vector<std::string> names_;
    std::vector<WrapSurface> surfaces_;  // the wrap objects the paths use
    // Scratch: the current path (active points, then tangent points) and the active flags.
    mutable std::vector<WrappedPathPoint> current_;
    mutable std::vector<char> activeFlags_;
    // Scratch of the moment arms: one path's unit-tension wrench per body [numBodies] (ground
    // Plücker), whether it is in use, and the bodies in use.
    mutable std::vector<Vector6d> wrench_;
    mutable std::vector<char> wrenchUsed_;
    mutable std::vector<int> loaded_;

    void build(const Model& model, const std::vector<PathSpec>& paths,
               const std::vector<WrapObjectSpec>& wrapObjects,
               const std::vector<std::pair<std::string, std::string>>& unsupported);

    // Fills current_ with the path's current points at the pose in data.
    void gather(const Model& model, const Data& data, const Path& p) const;
    Eigen::Vector3d localLocation(const Point& pt, const Eigen::VectorXd& q) const;
};

}  // namespace neuromech
