#pragma once
/// @file external_loads.hpp
/// Measured loads (OpenSim ExternalLoads: force, point of application, torque per body) sampled
/// at any time and turned into body forces for inverse or forward dynamics.
#include <string>
#include <vector>

#include "neuromech/core/natural_cubic_spline.hpp"
#include "neuromech/io/external_loads.hpp"
#include "neuromech/io/table.hpp"
#include "neuromech/multibody/dynamics.hpp"

namespace neuromech {

/// ExternalLoads resolved against a model and a data table: body indices, column indices and
/// interpolating splines of the columns (natural cubic, as OpenSim's GCVSpline of degree 3).
class ExternalLoads {
  public:
    /// Checks every body and column name; errors name the ExternalForce, its line and the column.
    ExternalLoads(const Model& model, const ExternalLoadsSpec& spec, const TimeSeriesTable& data);
    /// Adds the loads at time t [s] to `forces` [nb x 6] (rows: torque, force in ground at body
    /// origins), using the pose in `data`. `forces` must already have nb rows.
    void addBodyForces(const Model& model, const Data& data, double t, BodyForces& forces) const;
    int numForces() const { return static_cast<int>(forces_.size()); }

  private:
    struct Force {
        std::string name;
        int body = 0, forceFrame = 0, pointFrame = 0;
        int force = -1, point = -1, torque = -1;  // first of 3 columns in the spline, or -1
    };
    std::vector<Force> forces_;
    NaturalCubicSpline spline_;
    mutable Eigen::VectorXd values_;
};

}  // namespace neuromech
