#pragma once
/// @file model.hpp
/// The immutable multibody Model built from a ModelSpec: neuromech's RigidBodyTree, on which the
/// kinematic and dynamic kernels run (free functions into a Data workspace, see data.hpp), and the
/// equivalent Simbody system (the reference in the tests, and for code not yet ported).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "neuromech/multibody/coordinate_forces.hpp"
#include "neuromech/multibody/model_spec.hpp"

namespace SimTK {
class MultibodySystem;
class SimbodyMatterSubsystem;
class MobilizedBody;
class State;
}  // namespace SimTK

namespace neuromech {

class RigidBodyTree;

/// A built model. Immutable: every query is const, and several Data objects can use one Model
/// from several threads. Body index 0 is ground; bodies 1..nb follow the spec order.
class Model {
  public:
    /// Builds the Simbody system. Throws std::invalid_argument naming the element at fault.
    static std::shared_ptr<const Model> build(const ModelSpec& spec);
    ~Model();
    Model(const Model&) = delete;
    Model& operator=(const Model&) = delete;

    /// The description this model was built from.
    const ModelSpec& spec() const { return spec_; }
    const std::string& name() const { return spec_.name; }
    /// Number of generalized coordinates q (== number of speeds u: Euler angles are used).
    int nq() const { return nq_; }
    /// Where coordinate i's value sits in the Simbody state's q vector: i, plus one for each
    /// Ball or Free joint before it (Simbody keeps their unused fourth quaternion slot in
    /// Euler-angle mode). Speeds need no map: u[i] is coordinate i.
    int stateQIndex(int coordinate) const { return stateQIndex_[coordinate]; }
    /// Number of generalized speeds u.
    int nu() const { return nu_; }
    /// Number of bodies including ground.
    int numBodies() const { return static_cast<int>(bodyNames_.size()); }
    int numMarkers() const { return static_cast<int>(spec_.markers.size()); }
    /// Total mass [kg].
    double totalMass() const { return totalMass_; }
    /// Gravity in ground [m/s^2].
    const Eigen::Vector3d& gravity() const { return spec_.gravity; }

    /// Coordinate names in q order.
    const std::vector<std::string>& coordinateNames() const { return coordNames_; }
    /// Whether coordinate i is rotational (radians) or translational (meters).
    const std::vector<bool>& coordinateIsRotational() const { return coordRotational_; }
    /// Body names, index 0 = "ground".
    const std::vector<std::string>& bodyNames() const { return bodyNames_; }
    /// Marker names in spec order.
    const std::vector<std::string>& markerNames() const { return markerNames_; }
    /// Joint names in spec order.
    std::vector<std::string> jointNames() const;

    /// Index of a coordinate in q; throws std::out_of_range listing close names.
    int coordinateIndex(const std::string& name) const;
    /// Index of a body (0 = ground); throws std::out_of_range.
    int bodyIndex(const std::string& name) const;
    /// Index of a marker; throws std::out_of_range.
    int markerIndex(const std::string& name) const;

    /// Default q and u from the coordinates' default values.
    const Eigen::VectorXd& defaultQ() const { return defaultQ_; }
    const Eigen::VectorXd& defaultU() const { return defaultU_; }
    /// Coordinate ranges (min, max) in q order.
    const Eigen::VectorXd& rangeMin() const { return rangeMin_; }
    const Eigen::VectorXd& rangeMax() const { return rangeMax_; }

    /// The passive coordinate forces of the file (CoordinateLimitForce, SpringGeneralizedForce),
    /// which the dynamics kernels apply with gravity (coordinate_forces.hpp).
    const CoordinateForces& coordinateForces() const { return coordForces_; }

    /// Body mass [kg], mass center in the body frame [m], central inertia in the body frame.
    double bodyMass(int body) const;
    Eigen::Vector3d bodyMassCenter(int body) const;
    /// Marker body index and location in that body's frame [m].
    int markerBody(int marker) const { return markerBody_.at(marker); }
    const Eigen::Vector3d& markerLocation(int marker) const { return markerLocation_.at(marker); }

    /// neuromech's own kinematic tree (rigid_body_tree.hpp), built with the Simbody system from
    /// the same spec and topology; the kernels of kinematics.hpp and dynamics.hpp run on it.
    const RigidBodyTree& tree() const;

    /// Simbody internals (the reference implementation in the tests, and code not yet ported).
    const SimTK::MultibodySystem& system() const;
    const SimTK::SimbodyMatterSubsystem& matter() const;
    const SimTK::MobilizedBody& mobilizedBody(int body) const;
    /// The state every Data starts from: realized to Model stage with Euler angles for Ball and
    /// Free joints (one u per coordinate; q indexed through stateQIndex). Use it, not
    /// system().getDefaultState(), whose Ball and Free joints use quaternions.
    const SimTK::State& defaultState() const;

    /// Human-readable summary: counts, names, mass.
    std::string summary() const;

  private:
    Model() = default;
    struct Impl;
    std::unique_ptr<Impl> impl_;
    ModelSpec spec_;
    int nq_ = 0, nu_ = 0;
    double totalMass_ = 0.0;
    std::vector<std::string> coordNames_, bodyNames_, markerNames_;
    std::vector<bool> coordRotational_;
    std::unordered_map<std::string, int> coordIndex_, bodyIndex_, markerIndex_;
    Eigen::VectorXd defaultQ_, defaultU_, rangeMin_, rangeMax_;
    std::vector<int> markerBody_, stateQIndex_;
    std::vector<Eigen::Vector3d> markerLocation_;
    CoordinateForces coordForces_;
};

using ModelPtr = std::shared_ptr<const Model>;

/// Returns a copy of `spec` in which the named coordinates are removed from the model: each is
/// frozen at `values[i]` (or its default value when `values` is empty). Joints that lose all
/// their coordinates become welds; the passive coordinate forces on them are removed (a welded
/// coordinate does no work). Used for the 19-DoF balance model (hip rotation, mtp locked).
ModelSpec lockCoordinates(const ModelSpec& spec, const std::vector<std::string>& names,
                          const std::vector<double>& values = {});

}  // namespace neuromech
