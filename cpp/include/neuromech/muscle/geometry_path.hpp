#pragma once
/// @file geometry_path.hpp
/// Muscle-tendon paths resolved against a Model: lengths, lengthening speeds and moment arms of
/// all paths at once. Straight-line segments between the active path points (OpenSim's
/// GeometryPath without wrap objects; paths that wrap are rejected until wrapping lands).
/// Moment arms are exact: r = -dl/du from the station Jacobians (as OpenSim's MomentArmSolver,
/// which perturbs speeds), plus the coordinate dependence of moving path points.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/multibody/data.hpp"
#include "neuromech/muscle/path_spec.hpp"

namespace neuromech {

/// The paths of a set of muscles, checked and resolved (body and coordinate indices).
class PathSet {
public:
    /// Throws std::invalid_argument naming the path (names[i]) and point at fault: a point on a
    /// missing body, a condition or motion on a missing coordinate, fewer than 2 points, a wrap.
    PathSet(const Model& model, const std::vector<PathSpec>& paths, const std::vector<std::string>& names);

    int size() const { return static_cast<int>(paths_.size()); }
    const std::vector<std::string>& names() const { return names_; }

    /// Lengths [m] at the pose in data into `lengths` [size()].
    void computeLengths(const Model& model, const Data& data, Eigen::Ref<Eigen::VectorXd> lengths) const;
    /// Lengthening speeds [m/s] at the state in data (setState) into `speeds` [size()].
    void computeSpeeds(const Model& model, const Data& data, Eigen::Ref<Eigen::VectorXd> speeds) const;
    /// Moment arms R [size() x nu], R(i, j) = -d l_i / d u_j [m or dimensionless], at the pose.
    void computeMomentArms(const Model& model, Data& data, Eigen::Ref<Eigen::MatrixXd> R) const;
    /// Ground positions of path `i`'s active points, in order, at the pose in data [k x 3].
    Eigen::MatrixXd activePoints(const Model& model, const Data& data, int i) const;

private:
    struct Point {
        int body = 0;
        Eigen::Vector3d location = Eigen::Vector3d::Zero();
        int kind = 0;        // 0 fixed, 1 conditional, 2 moving
        int coordinate = -1;  // conditional
        double rangeMin = 0, rangeMax = 0;
        int axisCoordinate[3] = {-1, -1, -1};  // moving
        Function1D axisFunction[3];
    };
    struct Path {
        std::vector<Point> points;
    };
    std::vector<Path> paths_;
    std::vector<std::string> names_;
    // Scratch for active points: location in body, ground position, velocity.
    mutable std::vector<const Point*> active_;
    mutable std::vector<Eigen::Vector3d> local_, ground_;

    void gather(const Model& model, const Data& data, const Path& p) const;
    Eigen::Vector3d localLocation(const Point& pt, const Eigen::VectorXd& q) const;
};

}  // namespace neuromech
