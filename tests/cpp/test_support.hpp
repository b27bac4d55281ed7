#pragma once
/// @file test_support.hpp
/// Shared helpers for the GoogleTest suite: locating the reference OpenSim models, loading and
/// caching them, seeded random poses, and finite-difference helpers.
///
/// Reference data lives in $NEUROMECH_SHARED_DATA/opensim (default NEUROMECH_SOURCE_DIR
/// "/../shared/data/opensim"). A test that needs a missing file skips with a message saying where
/// it looked, except when the environment variable CI is set: there it fails.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/model.hpp"

#ifndef NEUROMECH_SOURCE_DIR
#error "NEUROMECH_SOURCE_DIR must be defined by the build (CMakeLists.txt)"
#endif

namespace neuromech::test {

/// $NEUROMECH_SHARED_DATA, or the default next to the source tree.
inline std::string sharedDataDir() {
    if (const char* env = std::getenv("NEUROMECH_SHARED_DATA"); env && *env) return env;
    return std::string(NEUROMECH_SOURCE_DIR) + "/../shared/data";
}

/// Full path of a file under sharedDataDir()/opensim, e.g.
/// "gait2392/gait2392_thelen2003muscle.osim".
inline std::string opensimFile(const std::string& relative) {
    return sharedDataDir() + "/opensim/" + relative;
}

inline bool fileExists(const std::string& path) { return std::ifstream(path).good(); }

inline bool runningInCI() {
    const char* ci = std::getenv("CI");
    return ci && *ci;
}

/// Reads a reference model spec (cached per path). Returns nullptr when the file is missing;
/// use NM_REQUIRE_SPEC / NM_REQUIRE_MODEL, which skip (or fail in CI) in that case.
inline std::shared_ptr<const ModelSpec> referenceSpec(const std::string& relative) {
    static std::map<std::string, std::shared_ptr<const ModelSpec>> cache;
    auto it = cache.find(relative);
    if (it != cache.end()) return it->second;
    const std::string path = opensimFile(relative);
    if (!fileExists(path)) return nullptr;
    auto spec = std::make_shared<const ModelSpec>(readOsim(path));
    cache[relative] = spec;
    return spec;
}

/// Builds a reference model (cached per path). nullptr when the file is missing.
inline ModelPtr referenceModel(const std::string& relative) {
    static std::map<std::string, ModelPtr> cache;
    auto it = cache.find(relative);
    if (it != cache.end()) return it->second;
    auto spec = referenceSpec(relative);
    if (!spec) return nullptr;
    ModelPtr m = Model::build(*spec);
    cache[relative] = m;
    return m;
}

inline std::string missingDataMessage(const std::string& relative) {
    return "reference data not found: " + opensimFile(relative) +
           " (set NEUROMECH_SHARED_DATA to the folder holding opensim/)";
}

/// Declares `var` = the reference ModelSpec at `relative`; skips the test (fails when CI is set)
/// if the file is missing. Use at the top of a TEST body.
#define NM_REQUIRE_SPEC(var, relative)                                                   \
    auto var = ::neuromech::test::referenceSpec(relative);                               \
    if (!var) {                                                                          \
        if (::neuromech::test::runningInCI())                                            \
            FAIL() << ::neuromech::test::missingDataMessage(relative) << " [CI is set]"; \
        GTEST_SKIP() << ::neuromech::test::missingDataMessage(relative);                 \
    }

/// Declares `var` = the built reference Model at `relative`, as NM_REQUIRE_SPEC.
#define NM_REQUIRE_MODEL(var, relative)                                                  \
    auto var = ::neuromech::test::referenceModel(relative);                              \
    if (!var) {                                                                          \
        if (::neuromech::test::runningInCI())                                            \
            FAIL() << ::neuromech::test::missingDataMessage(relative) << " [CI is set]"; \
        GTEST_SKIP() << ::neuromech::test::missingDataMessage(relative);                 \
    }

inline const char* kGait2392 = "gait2392/gait2392_thelen2003muscle.osim";
inline const char* kGait10dof = "gait10dof18musc/subject01.osim";

/// A seeded random pose: each coordinate uniform in its range intersected with [-lim, lim]
/// (lim = 0.8 rad for rotations, 0.3 m for translations), so poses are realistic and far from
/// the gimbal singularities of the Euler-angle joints.
inline Eigen::VectorXd randomPose(const Model& model, std::mt19937& rng) {
    Eigen::VectorXd q(model.nq());
    for (int i = 0; i < model.nq(); ++i) {
        const double lim = model.coordinateIsRotational()[i] ? 0.8 : 0.3;
        double lo = std::max(-lim, model.rangeMin()[i]), hi = std::min(lim, model.rangeMax()[i]);
        if (!(lo < hi)) lo = hi = model.defaultQ()[i];
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    return q;
}

/// Seeded random speeds, uniform in [-scale, scale].
inline Eigen::VectorXd randomVector(int n, std::mt19937& rng, double scale = 1.0) {
    Eigen::VectorXd v(n);
    std::uniform_real_distribution<double> d(-scale, scale);
    for (int i = 0; i < n; ++i) v[i] = d(rng);
    return v;
}

/// Whether `text` contains `part` (gmock is not available: this stands in for HasSubstr).
inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "message \"" << text << "\" does not contain \"" << part << "\"";
}
#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(::neuromech::test::contains((text), (part)))

/// The what() of the exception of type E that f() throws; a marker string when it throws
/// nothing or another type (so that message checks fail with a readable reason).
template <class E, class F>
std::string thrownMessage(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("<threw a different exception type: ") + e.what() + ">";
    }
    return "<no exception thrown>";
}

/// Max-norm relative difference, guarded by `floor` for quantities near zero.
inline double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1.0) {
    return (a - b).cwiseAbs().maxCoeff() / std::max(floor, b.cwiseAbs().maxCoeff());
}

}  // namespace neuromech::test
