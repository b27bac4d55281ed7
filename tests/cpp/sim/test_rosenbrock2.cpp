// ROS2 (Verwer et al. 1999) against closed-form solutions: second-order convergence with an
// exact, a wrong and a zero Jacobian (a W-method), L-stable steps on a stiff problem far longer
// than the explicit stability limit, report times, and its errors.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "neuromech/sim/integrator.hpp"
#include "neuromech/sim/rosenbrock2.hpp"

using namespace neuromech;

namespace {

// (I - gh W) k = r with a dense, constant W; df/dt from `dfdt` (none: zero).
struct DenseSystem {
    explicit DenseSystem(Eigen::MatrixXd w, std::function<double(double)> ft = {})
        : W(std::move(w)), dfdt(std::move(ft)) {}
    Eigen::MatrixXd W;
    std::function<double(double)> dfdt;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    int prepared = 0;
    LinearlyImplicitSystem system() {
        return {[this](double t, const Eigen::VectorXd&, double gh, Eigen::VectorXd& ft) {
                    lu.compute(Eigen::MatrixXd::Identity(W.rows(), W.cols()) - gh * W);
                    if (dfdt) ft.setConstant(dfdt(t));
                    ++prepared;
                },
                [this](Eigen::VectorXd& r) { r = lu.solve(r); }};
    }
};

// y' = A y with A = -I + 2 [0 1; -1 0]: y(t) = e^-t [cos 2t, sin 2t; -sin 2t, cos 2t] y0.
const Eigen::Matrix2d kA = (Eigen::Matrix2d() << -1, 2, -2, -1).finished();

double fixedStepError(const Eigen::MatrixXd& W, double h) {
    IntegratorSettings s;
    s.accuracy = 1e6;  // never reject: fixed steps of h
    s.absoluteTolerance = 1e6;
    s.initialStep = h;
    s.maxStep = h;
    Rosenbrock2 ros(2, s);
    DenseSystem sys(W);
    Eigen::VectorXd y(2);
    y << 1.0, 0.0;
    ros.integrate([](double, const Eigen::VectorXd& x, Eigen::VectorXd& dx) { dx = kA * x; },
                  sys.system(), 0.0, y, {1.0}, [](double, const Eigen::VectorXd&) {});
    Eigen::Vector2d exact(std::exp(-1.0) * std::cos(2.0), -std::exp(-1.0) * std::sin(2.0));
    return (y - exact).norm();
}

}  // namespace

TEST(Rosenbrock2, SecondOrderForAnyJacobian) {
    // Halving h divides the global error by ~4 whether W is exact, wrong or zero (Heun).
    for (const Eigen::MatrixXd& W : {Eigen::MatrixXd(kA), Eigen::MatrixXd(0.5 * kA),
                                     Eigen::MatrixXd(Eigen::Matrix2d::Zero())}) {
        const double e1 = fixedStepError(W, 0.02), e2 = fixedStepError(W, 0.01);
        EXPECT_GT(e1 / e2, 3.6) << "W =\n" << W << "\nerrors " << e1 << ", " << e2;
        EXPECT_LT(e1 / e2, 4.4) << "W =\n" << W << "\nerrors " << e1 << ", " << e2;
        EXPECT_LT(e2, 1e-3);
    }
}

TEST(Rosenbrock2, StiffProblemWithStepsFarBeyondTheExplicitLimit) {
    // Prothero-Robinson: y' = -L (y - cos t) - sin t, y(0) = 1, y = cos t; L = 1e6.
    const double L = 1e6;
    auto f = [L](double t, const Eigen::VectorXd& x, Eigen::VectorXd& dx) {
        dx[0] = -L * (x[0] - std::cos(t)) - std::sin(t);
    };
    IntegratorSettings s;
    s.accuracy = 1e-6;
    s.absoluteTolerance = 1e-8;
    s.maxStep = 0.1;
    Rosenbrock2 ros(1, s);
    // df/dt = -L sin t - cos t: the stiff forcing that a W-method must be told about.
    DenseSystem sys(Eigen::MatrixXd::Constant(1, 1, -L),
                    [L](double t) { return -L * std::sin(t) - std::cos(t); });
    Eigen::VectorXd y = Eigen::VectorXd::Ones(1);
    std::vector<double> times;
    for (int i = 1; i <= 10; ++i) times.push_back(0.2 * i);
    double maxErr = 0.0;
    int reports = 0;
    ros.integrate(f, sys.system(), 0.0, y, times, [&](double t, const Eigen::VectorXd& x) {
        ++reports;
        EXPECT_DOUBLE_EQ(t, times[reports - 1]);
        maxErr = std::max(maxErr, std::abs(x[0] - std::cos(t)));
    });
    EXPECT_EQ(reports, 10);
    EXPECT_LT(maxErr, 1e-6);
    // Explicit Dormand-Prince is stability-limited to h ~ 3.3 / L on the same problem.
    DormandPrince45 dp(1, s);
    Eigen::VectorXd y2 = Eigen::VectorXd::Ones(1);
    dp.integrate(f, 0.0, y2, times, [](double, const Eigen::VectorXd&) {});
    EXPECT_LT(ros.stats().accepted, 2000);  // measured 1177 (h ~ 1.7 ms)
    EXPECT_GT(dp.stats().accepted, 100 * ros.stats().accepted)
        << "ROS2 " << ros.stats().accepted << " steps, DP45 " << dp.stats().accepted;
    // One evaluation per accepted state and one per attempted step.
    EXPECT_EQ(ros.stats().evaluations, 2 * ros.stats().accepted + ros.stats().rejected);
}

TEST(Rosenbrock2, ErrorsNameTheComponent) {
    IntegratorSettings s;
    DenseSystem sys(Eigen::MatrixXd::Zero(2, 2));
    Rosenbrock2 ros(2, s);
    Eigen::VectorXd y = Eigen::VectorXd::Ones(2);
    auto nanSecond = [](double, const Eigen::VectorXd&, Eigen::VectorXd& dx) {
        dx[0] = 0.0;
        dx[1] = std::nan("");
    };
    try {
        ros.integrate(nanSecond, sys.system(), 0.0, y, {1.0}, [](double, const Eigen::VectorXd&) {},
                      {"hip_flexion_r", "hip_flexion_r_u"});
        FAIL() << "no error";
    } catch (const SimulationError& e) {
        EXPECT_EQ(e.index(), 1);
        EXPECT_EQ(e.quantity(), "hip_flexion_r_u");
        EXPECT_NE(std::string(e.what()).find("hip_flexion_r_u"), std::string::npos) << e.what();
    }
    auto ok = [](double, const Eigen::VectorXd& x, Eigen::VectorXd& dx) { dx = -x; };
    EXPECT_THROW(ros.integrate(ok, LinearlyImplicitSystem{}, 0.0, y, {1.0},
                               [](double, const Eigen::VectorXd&) {}),
                 std::invalid_argument);
    EXPECT_THROW(
        ros.integrate(ok, sys.system(), 0.0, y, {1.0, 0.5}, [](double, const Eigen::VectorXd&) {}),
        std::invalid_argument);
    Eigen::VectorXd wrong = Eigen::VectorXd::Ones(3);
    EXPECT_THROW(
        ros.integrate(ok, sys.system(), 0.0, wrong, {1.0}, [](double, const Eigen::VectorXd&) {}),
        std::invalid_argument);
    IntegratorSettings bad;
    bad.accuracy = 0.0;
    EXPECT_THROW(Rosenbrock2(2, bad), std::invalid_argument);
    EXPECT_THROW(Rosenbrock2(0, s), std::invalid_argument);
    EXPECT_THROW(ros.setInitialStep(-1.0), std::invalid_argument);
}
