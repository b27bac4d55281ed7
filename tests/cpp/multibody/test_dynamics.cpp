// Tests of dynamics.hpp: identities of the equations of motion M qdd + b + g = tau + J^T F_ext on
// the reference models at seeded random states, and a planar double pendulum whose mass matrix,
// gravity and Coriolis terms are known in closed form.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "../test_support.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/dynamics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

constexpr int kStates = 4;

class Dynamics : public ::testing::TestWithParam<const char*> {};

TEST_P(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(1);
    for (int t = 0; t < kStates; ++t) {
        setPosition(*model, data, randomPose(*model, rng));
        computeMassMatrix(*model, data);
        const Eigen::MatrixXd& M = data.M;
        ASSERT_EQ(M.rows(), model->nu());
        ASSERT_EQ(M.cols(), model->nu());
        EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12 * M.cwiseAbs().maxCoeff());
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (M + M.transpose()));
        EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << es.eigenvalues().transpose();
        EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
        // The translational block of the floating base is the total mass times the identity
        // (pelvis_tx/ty(/tz) are ground-frame translations).
        const int tx = model->coordinateIndex("pelvis_tx"),
                  ty = model->coordinateIndex("pelvis_ty");
        EXPECT_NEAR(M(tx, tx), model->totalMass(), 1e-10);
        EXPECT_NEAR(M(ty, ty), model->totalMass(), 1e-10);
        EXPECT_NEAR(M(tx, ty), 0.0, 1e-10);
    }
}

TEST_P(Dynamics, MassMatrixMatchesKineticEnergy) {
    // 1/2 u^T M u = sum over bodies of 1/2 m |v_com|^2 + 1/2 w^T I_com w, computed here from
    // the frame Jacobians and the body mass properties in the spec.
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(2);
    Eigen::MatrixXd Jf, Jc;
    for (int t = 0; t < kStates; ++t) {
        const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng);
        setPosition(*model, data, q);
        computeMassMatrix(*model, data);
        double T = 0;
        for (int b = 1; b < model->numBodies(); ++b) {
            const BodySpec& bs = model->spec().bodies[b - 1];
            calcFrameJacobian(*model, data, b, Jf);
            calcStationJacobian(*model, data, b, bs.massCenter, Jc);
            const Eigen::Matrix3d R = calcBodyTransform(*model, data, b).linear();
            Eigen::Matrix3d I;
            I << bs.inertia[0], bs.inertia[3], bs.inertia[4], bs.inertia[3], bs.inertia[1],
                bs.inertia[5], bs.inertia[4], bs.inertia[5], bs.inertia[2];
            const Eigen::Vector3d w = Jf.topRows<3>() * u, v = Jc * u;
            T += 0.5 * bs.mass * v.squaredNorm() + 0.5 * w.dot(R * I * R.transpose() * w);
        }
        EXPECT_NEAR(0.5 * u.dot(data.M * u), T, 1e-10 * T);
    }
}

TEST_P(Dynamics, MultiplyByMAndMInvMatchTheMatrix) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(3);
    Eigen::VectorXd out(model->nu());
    for (int t = 0; t < kStates; ++t) {
        setPosition(*model, data, randomPose(*model, rng));
        computeMassMatrix(*model, data);
        const Eigen::VectorXd v = randomVector(model->nu(), rng, 3.0);
        multiplyByM(*model, data, v, out);
        const Eigen::VectorXd Mv = data.M * v;
        EXPECT_LT((out - Mv).cwiseAbs().maxCoeff(), 1e-11 * Mv.cwiseAbs().maxCoeff());
        multiplyByMInv(*model, data, v, out);
        const Eigen::VectorXd x = data.M.ldlt().solve(v);
        EXPECT_LT((out - x).cwiseAbs().maxCoeff(), 1e-9 * x.cwiseAbs().maxCoeff());
        EXPECT_LT((data.M * out - v).cwiseAbs().maxCoeff(), 1e-9 * v.cwiseAbs().maxCoeff());
    }
    EXPECT_THROW(multiplyByM(*model, data, Eigen::VectorXd::Zero(2), out), std::invalid_argument);
}

TEST_P(Dynamics, ForwardDynamicsInvertsInverseDynamics) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(4);
    for (int t = 0; t < kStates; ++t) {
        setState(*model, data, randomPose(*model, rng), randomVector(model->nu(), rng, 2.0));
        const Eigen::VectorXd qdd = randomVector(model->nu(), rng, 10.0);
        computeInverseDynamics(*model, data, qdd);
        const Eigen::VectorXd tau = data.tau;
        computeForwardDynamics(*model, data, tau);
        EXPECT_LT((data.qdd - qdd).cwiseAbs().maxCoeff(), 1e-9 * qdd.cwiseAbs().maxCoeff())
            << "qdd = " << qdd.transpose() << "\nFD(ID(qdd)) = " << data.qdd.transpose();
    }
}

TEST_P(Dynamics, InverseDynamicsIsMqddPlusBiasPlusGravity) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(5);
    for (int t = 0; t < kStates; ++t) {
        setState(*model, data, randomPose(*model, rng), randomVector(model->nu(), rng, 2.0));
        const Eigen::VectorXd qdd = randomVector(model->nu(), rng, 10.0);
        computeMassMatrix(*model, data);
        computeBias(*model, data);
        computeGravity(*model, data);
        computeInverseDynamics(*model, data, qdd);
        const Eigen::VectorXd expected = data.M * qdd + data.bias + data.gravity;
        EXPECT_LT((data.tau - expected).cwiseAbs().maxCoeff(),
                  1e-10 * expected.cwiseAbs().maxCoeff());
    }
}

TEST_P(Dynamics, GravityIsTheGradientOfPotentialEnergy) {
    // V(q) = -sum_i m_i g . com_i(q) and, with M qdd + b + g = tau, g(q) = dV/dq.
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(6);
    auto V = [&](const Eigen::VectorXd& q) {
        setPosition(*model, probe, q);
        double v = 0;
        for (int b = 1; b < model->numBodies(); ++b)
            v -= model->bodyMass(b) * model->gravity().dot(calcStationPosition(
                                          *model, probe, b, model->bodyMassCenter(b)));
        return v;
    };
    const double h = 1e-5;
    for (int t = 0; t < kStates; ++t) {
        const Eigen::VectorXd q = randomPose(*model, rng);
        setPosition(*model, data, q);
        computeGravity(*model, data);
        Eigen::VectorXd gfd(model->nu());
        for (int i = 0; i < model->nq(); ++i) {
            Eigen::VectorXd qp = q, qm = q;
            qp[i] += h;
            qm[i] -= h;
            gfd[i] = (V(qp) - V(qm)) / (2 * h);
        }
        EXPECT_LT((data.gravity - gfd).cwiseAbs().maxCoeff(), 1e-7 * gfd.cwiseAbs().maxCoeff())
            << "g  = " << data.gravity.transpose() << "\nfd = " << gfd.transpose();
        // The vertical translation carries the whole weight: g_ty = m_tot |g|.
        EXPECT_NEAR(data.gravity[model->coordinateIndex("pelvis_ty")],
                    model->totalMass() * -model->gravity().y(), 1e-9);
    }
}

TEST_P(Dynamics, BiasIsZeroAtRestAndQuadraticInSpeed) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(7);
    for (int t = 0; t < kStates; ++t) {
        const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng, 2.0);
        setState(*model, data, q, Eigen::VectorXd::Zero(model->nu()));
        computeBias(*model, data);
        EXPECT_LT(data.bias.cwiseAbs().maxCoeff(), 1e-13);
        setState(*model, data, q, u);
        computeBias(*model, data);
        const Eigen::VectorXd b1 = data.bias;
        setState(*model, data, q, 2.0 * u);
        computeBias(*model, data);
        const Eigen::VectorXd b2 = data.bias;
        EXPECT_GT(b1.cwiseAbs().maxCoeff(), 1e-3);
        EXPECT_LT((b2 - 4.0 * b1).cwiseAbs().maxCoeff(), 1e-11 * b2.cwiseAbs().maxCoeff());
        // And it is inverse dynamics at qdd = 0 minus gravity.
        computeGravity(*model, data);
        computeInverseDynamics(*model, data, Eigen::VectorXd::Zero(model->nu()));
        EXPECT_LT((data.tau - data.gravity - b2).cwiseAbs().maxCoeff(),
                  1e-10 * data.tau.cwiseAbs().maxCoeff());
    }
}

TEST_P(Dynamics, BiasMatchesTheTimeDerivativeOfMomentum) {
    // Lagrange: b(q,u) = Mdot u - d/dq (1/2 u^T M u) with Mdot = dM/dq . u.
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(8);
    const int n = model->nu();
    auto Mat = [&](const Eigen::VectorXd& q) {
        setPosition(*model, probe, q);
        computeMassMatrix(*model, probe);
        return Eigen::MatrixXd(probe.M);
    };
    const double h = 1e-6;
    const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(n, rng, 2.0);
    setState(*model, data, q, u);
    computeBias(*model, data);
    const Eigen::MatrixXd Mdot = (Mat(q + h * u) - Mat(q - h * u)) / (2 * h);
    Eigen::VectorXd dT(n);
    for (int i = 0; i < n; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        dT[i] = 0.5 * u.dot((Mat(qp) - Mat(qm)) * u) / (2 * h);
    }
    const Eigen::VectorXd bfd = Mdot * u - dT;
    EXPECT_LT((data.bias - bfd).cwiseAbs().maxCoeff(), 1e-6 * (1 + bfd.cwiseAbs().maxCoeff()))
        << "b  = " << data.bias.transpose() << "\nfd = " << bfd.transpose();
}

TEST_P(Dynamics, ExternalPointForceEntersAsJacobianTransposeTimesForce) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(9);
    Eigen::MatrixXd J, Jf;
    for (int t = 0; t < kStates; ++t) {
        setState(*model, data, randomPose(*model, rng), randomVector(model->nu(), rng, 2.0));
        const Eigen::VectorXd qdd = randomVector(model->nu(), rng, 10.0);
        computeInverseDynamics(*model, data, qdd);
        const Eigen::VectorXd tau0 = data.tau;
        // Forces on two bodies, at points away from their origins, and a torque on one.
        const int b1 = model->numBodies() - 1, b2 = 2;
        const Eigen::Vector3d p1(0.03, -0.2, 0.05), p2(-0.04, 0.1, 0.02);
        const Eigen::Vector3d F1 = randomVector(3, rng, 300.0), F2 = randomVector(3, rng, 300.0);
        const Eigen::Vector3d T2 = randomVector(3, rng, 20.0);
        BodyForces ext;  // empty: addPointForce sizes it
        addPointForce(*model, data, ext, b1, p1, F1);
        addPointForce(*model, data, ext, b2, p2, F2, T2);
        ASSERT_EQ(ext.rows(), model->numBodies());
        computeInverseDynamics(*model, data, qdd, &ext);
        Eigen::VectorXd expected = tau0;
        calcStationJacobian(*model, data, b1, p1, J);
        expected -= J.transpose() * F1;
        calcStationJacobian(*model, data, b2, p2, J);
        expected -= J.transpose() * F2;
        calcFrameJacobian(*model, data, b2, Jf);
        expected -= Jf.topRows<3>().transpose() * T2;
        EXPECT_LT((data.tau - expected).cwiseAbs().maxCoeff(),
                  1e-10 * expected.cwiseAbs().maxCoeff())
            << "tau = " << data.tau.transpose() << "\nexpected = " << expected.transpose();
        // Forward dynamics with the same loads returns qdd.
        const Eigen::VectorXd tau = data.tau;
        computeForwardDynamics(*model, data, tau, &ext);
        EXPECT_LT((data.qdd - qdd).cwiseAbs().maxCoeff(), 1e-9 * qdd.cwiseAbs().maxCoeff());
    }
}

TEST_P(Dynamics, BadExternalForceShapesAreRejected) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    BodyForces ext = BodyForces::Zero(model->numBodies() - 1, 6);
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] {
                        computeInverseDynamics(*model, data, Eigen::VectorXd::Zero(model->nu()),
                                               &ext);
                    }),
                    "rows");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>(
                        [&] { computeInverseDynamics(*model, data, Eigen::VectorXd::Zero(1)); }),
                    "qdd has size 1");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>(
                        [&] { computeForwardDynamics(*model, data, Eigen::VectorXd::Zero(1)); }),
                    "tau has size 1");
}

INSTANTIATE_TEST_SUITE_P(ReferenceModels, Dynamics, ::testing::Values(kGait2392, kGait10dof),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             return std::string(info.param).find("2392") != std::string::npos
                                        ? std::string("gait2392")
                                        : std::string("gait10dof18musc");
                         });

// ---------------------------------------------------------------------------------------------
// A planar double pendulum (PinJoints about z, links hanging along -y at q = 0), written inline.
// Link i: mass m_i, mass center at distance c_i below its pivot, central inertia I_i about z;
// the elbow is L1 below the shoulder. With theta1 absolute and theta2 relative (textbook form):
//   M11 = I1 + m1 c1^2 + I2 + m2 (L1^2 + c2^2 + 2 L1 c2 cos th2)
//   M12 = I2 + m2 (c2^2 + L1 c2 cos th2),   M22 = I2 + m2 c2^2
//   g1  = g [m1 c1 sin th1 + m2 (L1 sin th1 + c2 sin(th1 + th2))],   g2 = g m2 c2 sin(th1 + th2)
//   b1  = -m2 L1 c2 sin th2 (2 w1 w2 + w2^2),   b2 = m2 L1 c2 sin th2 w1^2
const double m1 = 2.0, m2 = 1.5, L1 = 0.8, c1 = 0.35, c2 = 0.45, I1 = 0.07, I2 = 0.04, grav = 9.81;

std::string pendulumXml() {
    return message(R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="double_pendulum">
    <gravity>0 )",
                   -grav, R"( 0</gravity>
    <Ground name="ground"/>
    <BodySet>
      <objects>
        <Body name="link1">
          <mass>)",
                   m1, R"(</mass>
          <mass_center>0 )",
                   -c1, R"( 0</mass_center>
          <inertia>0.07 0.01 )",
                   I1, R"( 0 0 0</inertia>
        </Body>
        <Body name="link2">
          <mass>)",
                   m2, R"(</mass>
          <mass_center>0 )",
                   -c2, R"( 0</mass_center>
          <inertia>0.04 0.005 )",
                   I2, R"( 0 0 0</inertia>
        </Body>
      </objects>
    </BodySet>
    <JointSet>
      <objects>
        <PinJoint name="shoulder">
          <socket_parent_frame>/ground</socket_parent_frame>
          <socket_child_frame>/bodyset/link1</socket_child_frame>
          <coordinates><Coordinate name="theta1"><default_value>0</default_value></Coordinate></coordinates>
        </PinJoint>
        <PinJoint name="elbow">
          <socket_parent_frame>link1_elbow</socket_parent_frame>
          <socket_child_frame>/bodyset/link2</socket_child_frame>
          <coordinates><Coordinate name="theta2"/></coordinates>
          <frames>
            <PhysicalOffsetFrame name="link1_elbow">
              <socket_parent>/bodyset/link1</socket_parent>
              <translation>0 )",
                   -L1, R"( 0</translation>
              <orientation>0 0 0</orientation>
            </PhysicalOffsetFrame>
          </frames>
        </PinJoint>
      </objects>
    </JointSet>
  </Model>
</OpenSimDocument>
)");
}

TEST(DoublePendulum, MassMatrixGravityAndBiasMatchTheClosedForm) {
    ModelPtr model = Model::build(readOsimString(pendulumXml(), "double_pendulum.osim"));
    ASSERT_EQ(model->nq(), 2);
    ASSERT_EQ(model->coordinateNames()[0], "theta1");
    ASSERT_EQ(model->coordinateNames()[1], "theta2");
    EXPECT_DOUBLE_EQ(model->totalMass(), m1 + m2);
    Data data(*model);
    for (const auto& [th1, th2, w1, w2] :
         {std::array<double, 4>{0.0, 0.0, 0.0, 0.0}, std::array<double, 4>{0.3, -0.7, 1.2, -0.4},
          std::array<double, 4>{-1.1, 2.0, -2.5, 3.0}, std::array<double, 4>{2.9, 1.3, 0.6, 1.7}}) {
        setState(*model, data, Eigen::Vector2d(th1, th2), Eigen::Vector2d(w1, w2));
        computeMassMatrix(*model, data);
        computeGravity(*model, data);
        computeBias(*model, data);
        const double C = std::cos(th2), S = std::sin(th2);
        Eigen::Matrix2d M;
        M(0, 0) = I1 + m1 * c1 * c1 + I2 + m2 * (L1 * L1 + c2 * c2 + 2 * L1 * c2 * C);
        M(0, 1) = M(1, 0) = I2 + m2 * (c2 * c2 + L1 * c2 * C);
        M(1, 1) = I2 + m2 * c2 * c2;
        const Eigen::Vector2d g(
            grav * (m1 * c1 * std::sin(th1) + m2 * (L1 * std::sin(th1) + c2 * std::sin(th1 + th2))),
            grav * m2 * c2 * std::sin(th1 + th2));
        const Eigen::Vector2d b(-m2 * L1 * c2 * S * (2 * w1 * w2 + w2 * w2),
                                m2 * L1 * c2 * S * w1 * w1);
        EXPECT_LT((data.M - M).cwiseAbs().maxCoeff(), 1e-14) << "M =\n"
                                                             << data.M << "\nexpected\n"
                                                             << M;
        EXPECT_LT((data.gravity - g).cwiseAbs().maxCoeff(), 1e-13) << data.gravity.transpose();
        EXPECT_LT((data.bias - b).cwiseAbs().maxCoeff(), 1e-13) << data.bias.transpose();

        // The elbow and the tip of link 2 in the plane.
        const Eigen::Vector3d elbow =
            calcStationPosition(*model, data, 1, Eigen::Vector3d(0, -L1, 0));
        EXPECT_LT((elbow - Eigen::Vector3d(L1 * std::sin(th1), -L1 * std::cos(th1), 0)).norm(),
                  1e-15);
        const Eigen::Vector3d com2 =
            calcStationPosition(*model, data, 2, Eigen::Vector3d(0, -c2, 0));
        EXPECT_LT(
            (com2 - elbow - Eigen::Vector3d(c2 * std::sin(th1 + th2), -c2 * std::cos(th1 + th2), 0))
                .norm(),
            1e-15);

        // A horizontal force F at the tip of link 2 (2 * c2 below the elbow) needs, statically,
        // joint torques -J^T F: tau_1 = -F (L1 cos th1 + l2 cos(th1+th2)), tau_2 = -F l2
        // cos(th1+th2).
        const double F = 7.5, l2 = 2 * c2;
        BodyForces ext;
        addPointForce(*model, data, ext, 2, Eigen::Vector3d(0, -l2, 0), Eigen::Vector3d(F, 0, 0));
        setState(*model, data, Eigen::Vector2d(th1, th2), Eigen::Vector2d::Zero());
        computeInverseDynamics(*model, data, Eigen::Vector2d::Zero(), &ext);
        const Eigen::Vector2d tauF(-F * (L1 * std::cos(th1) + l2 * std::cos(th1 + th2)),
                                   -F * l2 * std::cos(th1 + th2));
        EXPECT_LT((data.tau - g - tauF).cwiseAbs().maxCoeff(), 1e-13) << data.tau.transpose();
    }
}

TEST(DoublePendulum, FreeFallFromRestAcceleratesAsMInverseTimesMinusGravity) {
    ModelPtr model = Model::build(readOsimString(pendulumXml(), "double_pendulum.osim"));
    Data data(*model);
    const double th1 = 0.5, th2 = -0.2;
    setState(*model, data, Eigen::Vector2d(th1, th2), Eigen::Vector2d::Zero());
    computeForwardDynamics(*model, data, Eigen::Vector2d::Zero());
    const double C = std::cos(th2);
    Eigen::Matrix2d M;
    M << I1 + m1 * c1 * c1 + I2 + m2 * (L1 * L1 + c2 * c2 + 2 * L1 * c2 * C),
        I2 + m2 * (c2 * c2 + L1 * c2 * C), I2 + m2 * (c2 * c2 + L1 * c2 * C), I2 + m2 * c2 * c2;
    const Eigen::Vector2d g(
        grav * (m1 * c1 * std::sin(th1) + m2 * (L1 * std::sin(th1) + c2 * std::sin(th1 + th2))),
        grav * m2 * c2 * std::sin(th1 + th2));
    const Eigen::Vector2d qdd = M.inverse() * (-g);
    EXPECT_LT((data.qdd - qdd).cwiseAbs().maxCoeff(), 1e-12)
        << data.qdd.transpose() << " vs " << qdd.transpose();
}

}  // namespace
