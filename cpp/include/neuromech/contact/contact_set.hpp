#pragma once
/// @file contact_set.hpp
/// The contact model of a multibody Model: contact spheres and half-spaces fixed to bodies (or
/// carried by a moving SupportSurface), HuntCrossleyForce and SmoothSphereHalfSpaceForce
/// elements between them, read from an .osim ModelSpec or added in code, and their body forces
/// with per-group (per-foot) force, moment and center of pressure.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/contact/hunt_crossley.hpp"
#include "neuromech/contact/smooth_sphere_half_space.hpp"
#include "neuromech/contact/support_surface.hpp"
#include "neuromech/multibody/dynamics.hpp"

namespace neuromech {

/// OpenSim ContactSphere: a sphere fixed to a body.
struct ContactSphereSpec {
    std::string name;
    std::string body;                                    ///< body name ("ground" allowed)
    Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< center in the body frame [m]
    double radius = 0.0;                                 ///< [m], > 0
    int line = 0;
};

/// OpenSim ContactHalfSpace: the region x > 0 of a frame fixed to a body (outward normal -x).
struct ContactHalfSpaceSpec {
    std::string name;
    std::string body = "ground";
    Eigen::Vector3d location = Eigen::Vector3d::Zero();     ///< frame origin in the body [m]
    Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  ///< body-fixed X-Y-Z angles [rad]
    /// Carried by the ContactSet's SupportSurface (translates with it); body must be ground.
    bool onSupportSurface = false;
    int line = 0;
};

/// Which contact model a force element uses.
enum class ContactForceModel { HuntCrossley, SmoothSphereHalfSpace };

/// One sphere-half-space force element. An OpenSim HuntCrossleyForce holding several spheres
/// and half-spaces becomes one element per sphere-half-space pair, named "force/sphere".
/// Differences from Simbody in that case (none when each force holds one sphere and one
/// half-space, as OpenSim's gait models do): every pair is evaluated, whereas Simbody's
/// HuntCrossleyForceImpl::calcForce returns at the first contact whose force is <= 0 and skips
/// the rest; sphere-sphere contacts within one force are not modelled.
struct ContactForceSpec {
    std::string name;
    ContactForceModel model = ContactForceModel::HuntCrossley;
    std::string sphere;                      ///< ContactSphereSpec name
    std::string halfSpace;                   ///< ContactHalfSpaceSpec name
    HuntCrossleyParameters huntCrossley;     ///< when model == HuntCrossley
    SmoothSphereHalfSpaceParameters smooth;  ///< when model == SmoothSphereHalfSpace
    /// Output group (e.g. "foot_r"); empty: the sphere's body name.
    std::string group;
    int line = 0;
};

/// The contact description of a model.
struct ContactSpec {
    std::vector<ContactSphereSpec> spheres;
    std::vector<ContactHalfSpaceSpec> halfSpaces;
    std::vector<ContactForceSpec> forces;
};

/// Reads the ContactGeometrySet (ContactSphere, ContactHalfSpace) and the HuntCrossleyForce
/// and SmoothSphereHalfSpaceForce elements of a ModelSpec (other forces are ignored; disabled
/// forces are skipped). Errors name the file, line and element.
ContactSpec readContactSpec(const ModelSpec& spec);

/// Placement of five contact spheres under one foot, from the foot's length: heel, lateral
/// midfoot, first and fifth metatarsal heads on the hindfoot body (calcaneus), hallux on the
/// toes body. Frames as OpenSim's gait models: x anterior, y up, z to the right.
struct FootSpheresPlacement {
    std::string calcaneus;  ///< hindfoot body, e.g. "calcn_r"
    std::string toes;       ///< toes body, e.g. "toes_r" (may equal calcaneus)
    /// Origin of the toes frame in the calcaneus frame [m] (the mtp joint).
    Eigen::Vector3d toesOrigin = Eigen::Vector3d::Zero();
    double footLength = 0.25;  ///< heel to toe tip [m]
    double footWidth = 0.09;   ///< across the metatarsal heads [m]
    double heelOffset = 0.0;   ///< x of the back of the heel in the calcaneus frame [m]
    double soleHeight = 0.0;   ///< y of the sole in the calcaneus frame [m]
    double radius = 0.02;      ///< sphere radius [m]
    bool right = true;         ///< right foot: lateral is +z
};

/// Adds five spheres (names prefix + "_heel", "_midfoot", "_met1", "_met5", "_toe") and one
/// force each against `halfSpace` (which must be in `contact`), all in output group `group`;
/// the fractions of footLength are 0.12, 0.45, 0.72, 0.72, 0.93 from the heel. `force` gives
/// the model and parameters of every force (its names, sphere, half-space and group are set).
void addFootContactSpheres(ContactSpec& contact, const FootSpheresPlacement& placement,
                           const std::string& prefix, const std::string& halfSpace,
                           const ContactForceSpec& force, const std::string& group);

/// Outputs of the contacts at one instant (filled by computeContactForces).
struct ContactData {
    std::vector<PointContactForce> contacts;  ///< one per force element, force on the sphere
    /// Per group, on the model (the sum over its contacts), in ground: force [N], moment about
    /// the ground origin [N m], center of pressure on its half-space's plane [m] (NaN when the
    /// normal force is below 1e-9 N).
    Eigen::MatrixXd groupForce, groupMoment, groupCenterOfPressure;  ///< [ng x 3]
    SupportSurfaceKinematics surface;  ///< support-surface kinematics at that time
    double potentialEnergy = 0.0;      ///< elastic energy of all contacts [J]
};

/// A ContactSpec resolved against a Model: body indices, sphere and half-space frames, groups.
/// Immutable; per-thread results go to a ContactData.
class ContactSet {
  public:
    /// Checks every reference and parameter: a sphere on a missing body, a negative stiffness,
    /// a radius <= 0, an unknown sphere or half-space name, or a surface-borne half-space on a
    /// body other than ground throws std::invalid_argument naming the element.
    ContactSet(const Model& model, const ContactSpec& spec, const SupportSurface& surface = {});
    int numForces() const { return static_cast<int>(pairs_.size()); }
    /// Number of bodies (with ground) of the model it was made for.
    int numBodies() const { return numBodies_; }
    int numGroups() const { return static_cast<int>(groups_.size()); }
    const std::vector<std::string>& forceNames() const { return forceNames_; }
    const std::vector<std::string>& groupNames() const { return groups_; }
    const ContactSpec& spec() const { return spec_; }
    const SupportSurface& supportSurface() const { return surface_; }
    /// Workspace sized for this set.
    ContactData makeData() const;
    /// Body index of force i's sphere (its force acts there).
    int sphereBody(int force) const { return pairs_.at(force).sphereBody; }
    /// Body index of force i's half-space (0 = ground or the support surface).
    int halfSpaceBody(int force) const { return pairs_.at(force).halfSpaceBody; }
    /// Whether force i's half-space is carried by the support surface.
    bool onSupportSurface(int force) const { return pairs_.at(force).onSurface; }

    /// The geometry and motion of force `force`'s sphere and half-space at the state in `data`
    /// (after setState) and the support surface's kinematics `surface` (calcKinematics(t)).
    SphereHalfSpaceGeometry calcGeometry(const Data& data, int force,
                                         const SupportSurfaceKinematics& surface) const;
    /// Force `force`'s contact model evaluated on geometry `g` (force on the sphere).
    PointContactForce calcForce(int force, const SphereHalfSpaceGeometry& g) const;

    /// Computes every contact at time t [s] and the state in `data` (after setState), into
    /// `out`; adds the body forces to `forces` [nb x 6] when non-null (the support surface
    /// and ground receive none). Allocation-free.
    void computeForces(const Model& model, const Data& data, double t, ContactData& out,
                       BodyForces* forces) const;

  private:
    struct Pair {
        ContactForceModel model;
        int sphereBody, halfSpaceBody, group;
        Eigen::Vector3d sphereCenter;  // in the sphere body frame
        double radius;
        Eigen::Vector3d planeOrigin, planeNormal;  // in the half-space body frame
        bool onSurface;
        HuntCrossleyParameters hc;
        SmoothSphereHalfSpaceParameters smooth;
    };
    ContactSpec spec_;
    SupportSurface surface_;
    std::vector<Pair> pairs_;
    std::vector<std::string> forceNames_, groups_;
    std::vector<int> groupPlane_;
    int numBodies_ = 0;  // a force of each group, whose plane holds the COP
};

}  // namespace neuromech
