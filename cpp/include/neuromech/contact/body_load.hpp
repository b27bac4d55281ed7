#pragma once
/// @file body_load.hpp
/// Loads applied to bodies from data or from a law, for forward simulation: measured external
/// loads (ExternalLoads: force plates) and a spring-damper that holds a body point to a measured
/// trajectory (the seed-003 set-up: measured GRF on the foot plus a spring-damper on the pelvis).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "neuromech/contact/external_loads.hpp"
#include "neuromech/core/natural_cubic_spline.hpp"
#include "neuromech/multibody/dynamics.hpp"

namespace neuromech {

/// A load on the model's bodies at time t and the state in a Data (after setState).
class BodyLoad {
  public:
    virtual ~BodyLoad() = default;
    /// Name used in messages.
    virtual std::string name() const = 0;
    /// Adds this load to `forces` [nb x 6] (rows: torque about the body origin; force, in ground).
    virtual void addBodyForces(const Model& model, const Data& data, double t,
                               BodyForces& forces) const = 0;
};

/// Measured external loads (an OpenSim ExternalLoads file and its data) as a BodyLoad.
class ExternalLoadsBodyLoad : public BodyLoad {
  public:
    explicit ExternalLoadsBodyLoad(std::shared_ptr<const ExternalLoads> loads,
                                   std::string name = "external_loads")
        : loads_(std::move(loads)), name_(std::move(name)) {}
    std::string name() const override { return name_; }
    void addBodyForces(const Model& model, const Data& data, double t,
                       BodyForces& forces) const override {
        loads_->addBodyForces(model, data, t, forces);
    }

  private:
    std::shared_ptr<const ExternalLoads> loads_;
    std::string name_;
};

/// A linear spring-damper (stiffness k [N/m], damping c [N s/m], both >= 0) pulling a point fixed
/// on a body toward a reference trajectory r(t) in ground: F = k (r(t) - p) + c (r'(t) - v_p),
/// applied at the point. r(t) is a natural cubic spline through samples (times [n], positions
/// [n x 3]); a single sample is a fixed point.
class PointTrackingSpringDamper : public BodyLoad {
  public:
    /// Throws std::invalid_argument on a missing body, negative k or c, bad sample sizes.
    PointTrackingSpringDamper(const Model& model, std::string name, const std::string& body,
                              const Eigen::Vector3d& point, double stiffness, double damping,
                              const Eigen::VectorXd& times, const Eigen::MatrixXd& positions);
    std::string name() const override { return name_; }
    void addBodyForces(const Model& model, const Data& data, double t,
                       BodyForces& forces) const override;
    /// Reference position and velocity at time t [m, m/s].
    void calcReference(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity) const;

  private:
    std::string name_;
    int body_ = 0;
    Eigen::Vector3d point_;
    double k_ = 0, c_ = 0;
    bool fixed_ = false;
    Eigen::Vector3d fixedPoint_ = Eigen::Vector3d::Zero();
    NaturalCubicSpline spline_;
};

}  // namespace neuromech
