#pragma once
/// @file optim_fixtures.hpp
/// Shared helper of the static optimization tests: a model's muscles as static optimization
/// takes them (their specs, one PathSet of their paths, path rows 0..n-1 and the maximum
/// isometric forces).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/multibody/model.hpp"
#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/muscle_reader.hpp"

namespace neuromech::test {

/// Every muscle of a model, in its order.
struct MuscleTable {
    std::vector<MuscleSpec> specs;
    PathSet paths;
    std::vector<int> rows;         ///< path row of muscle j: j
    Eigen::VectorXd fmax;          ///< maximum isometric forces [N]
    std::vector<int> coordinates;  ///< every speed index 0..nu-1 (a reserve on each)
};

/// The MuscleTable of `model`'s muscles (readMuscles).
inline MuscleTable muscleTable(const Model& model) {
    std::vector<MuscleSpec> specs = readMuscles(model.spec());
    std::vector<PathSpec> paths;
    std::vector<std::string> names;
    for (const MuscleSpec& s : specs) paths.push_back(s.path), names.push_back(s.name);
    const int nm = static_cast<int>(specs.size());
    std::vector<int> rows(nm);
    Eigen::VectorXd fmax(nm);
    for (int j = 0; j < nm; ++j) rows[j] = j, fmax[j] = specs[j].maxIsometricForce;
    PathSet ps(model, paths, names);
    std::vector<int> coordinates(model.nu());
    for (int c = 0; c < model.nu(); ++c) coordinates[c] = c;
    return MuscleTable{std::move(specs), std::move(ps), std::move(rows), std::move(fmax),
                       std::move(coordinates)};
}

}  // namespace neuromech::test
