// Tests of the operational-space quantities (control/operational_space.cpp, Khatib 1987):
// identities on gait2392 (23 and 19 DoF) at seeded random states, exact tracking through the
// forward-dynamics kernel, and a planar 3-link arm against its closed-form M, J and g.
#include "control_fixtures.hpp"
#include "neuromech/control/com_task.hpp"
#include "neuromech/control/operational_space.hpp"
#include "neuromech/control/orientation_task.hpp"
#include "neuromech/control/posture_task.hpp"
#include "neuromech/control/station_task.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/io/osim_reader.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

void expectIdentities(const Model& model, std::mt19937& rng) {
    Data data(model);
    ComTask com(model);
    const int foot = model.bodyIndex("calcn_l");
    StationTask station(model, foot, model.bodyMassCenter(foot));
    OrientationTask torso(model, model.bodyIndex("torso"));
    PostureTask posture(
        model, {model.coordinateIndex("knee_angle_r"), model.coordinateIndex("lumbar_bending")});
    std::vector<Task*> tasks = {&com, &station, &torso, &posture};
    const int n = model.nu();
    for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd q = randomPose(model, rng), u = randomVector(n, rng);
        setState(model, data, q, u);
        computeControlDynamics(model, data);
        const Eigen::MatrixXd Minv = denseMInv(model, data);
        for (Task* task : tasks) {
            task->update(model, data);
            const int m = task->dim();
            OperationalSpaceData os(model, m);
            computeOperationalSpace(model, data, *task, os);
            const Eigen::MatrixXd& J = task->jacobian();
            const std::string what = model.name() + " " + task->name();
            EXPECT_EQ(os.rank, m) << what;
            // Lambda symmetric positive definite and the inverse of J M^-1 J^T (dense reference).
            EXPECT_LT((os.lambda - os.lambda.transpose()).norm() / os.lambda.norm(), 1e-12) << what;
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(os.lambda);
            EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << what;
            const Eigen::MatrixXd lamRef = (J * Minv * J.transpose()).inverse();
            EXPECT_LT((os.lambda - lamRef).norm() / lamRef.norm(), 1e-9) << what;
            // J Jbar = I, N^2 = N, N M^-1 = M^-1 N^T, Jbar^T M-weighted: Jbar^T M Jbar = Lambda.
            EXPECT_LT((J * os.jbar - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff(), 1e-9)
                << what;
            EXPECT_LT((os.nullspace * os.nullspace - os.nullspace).cwiseAbs().maxCoeff(), 1e-9)
                << what;
            EXPECT_LT((os.nullspace * Minv - Minv * os.nullspace.transpose()).norm() / Minv.norm(),
                      1e-9)
                << what;
            EXPECT_LT(
                (os.jbar.transpose() * data.M * os.jbar - os.lambda).norm() / os.lambda.norm(),
                1e-9)
                << what;
            // Tracking: Gamma = J^T (Lambda xdd + mu + p) through forward dynamics.
            const Eigen::VectorXd xdd = randomVector(m, rng, 2.0);
            Eigen::VectorXd F(m);
            calcTaskForce(os, xdd, F);
            const Eigen::VectorXd gamma1 = J.transpose() * F;
            computeForwardDynamics(model, data, gamma1);
            const Eigen::VectorXd qdd1 = data.qdd;
            EXPECT_LT((J * qdd1 + task->jdotU() - xdd).cwiseAbs().maxCoeff(), 1e-9) << what;
            // A torque N^T Gamma_2 adds no task acceleration.
            const Eigen::VectorXd gamma2 = randomVector(n, rng, 50.0);
            computeForwardDynamics(model, data, gamma1 + os.nullspace.transpose() * gamma2);
            const double scale = std::max(1.0, (J * Minv * gamma2).cwiseAbs().maxCoeff());
            EXPECT_LT((J * (data.qdd - qdd1)).cwiseAbs().maxCoeff() / scale, 1e-9) << what;
            EXPECT_LT((J * (data.qdd - qdd1)).cwiseAbs().maxCoeff(), 1e-9) << what;
        }
    }
}

}  // namespace

TEST(OperationalSpace, IdentitiesOnGait2392) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(31);
    expectIdentities(*full, rng);
    expectIdentities(*red, rng);
}

// ---------------------------------------------------------------------------------------------
// A planar 3-link arm on a fixed base: pins about z, uniform rods of length l along each link's
// x axis (mass center at l/2, central inertia I about z), gravity -y. With th_i = q_1 + ... + q_i,
// the mass center of link i is sum_{k<i} l (cos th_k, sin th_k) + (l/2)(cos th_i, sin th_i), so
// the closed form is M = sum_i m_i Jv_i^T Jv_i + I_i Jw_i^T Jw_i (Jw_i = [1 .. 1 0 ..]),
// g = -sum_i m_i Jv_i^T (0, -g0), and the tip has J = d/dq sum_k l (cos th_k, sin th_k).
namespace {
const double kL = 0.5, kM[3] = {3.0, 2.0, 1.0}, kI[3] = {0.07, 0.05, 0.02}, kG = 9.81;

std::string armXml() {
    std::string bodies, joints;
    for (int i = 0; i < 3; ++i) {
        const std::string name = "link" + std::to_string(i + 1);
        bodies += message("<Body name='", name, "'><mass>", kM[i], "</mass><mass_center>", kL / 2,
                          " 0 0</mass_center><inertia>", kI[i], " ", kI[i], " ", kI[i],
                          " 0 0 0</inertia></Body>");
        const std::string parent = i == 0 ? "/ground" : "tip" + std::to_string(i);
        std::string frames;
        if (i > 0)
            frames =
                message("<frames><PhysicalOffsetFrame name='tip", i,
                        "'><socket_parent>/bodyset/link", i, "</socket_parent><translation>", kL,
                        " 0 0</translation><orientation>0 0 0</orientation>"
                        "</PhysicalOffsetFrame></frames>");
        joints += message("<PinJoint name='j", i + 1, "'><socket_parent_frame>", parent,
                          "</socket_parent_frame><socket_child_frame>/bodyset/", name,
                          "</socket_child_frame><coordinates><Coordinate name='q", i + 1,
                          "'/></coordinates>", frames, "</PinJoint>");
    }
    return message("<?xml version='1.0' encoding='UTF-8' ?><OpenSimDocument Version='40000'>",
                   "<Model name='arm3'><gravity>0 ", -kG, " 0</gravity><Ground name='ground'/>",
                   "<BodySet><objects>", bodies, "</objects></BodySet><JointSet><objects>", joints,
                   "</objects></JointSet></Model></OpenSimDocument>");
}
}  // namespace

TEST(OperationalSpace, PlanarThreeLinkArmMatchesTheClosedForm) {
    ModelPtr model = Model::build(readOsimString(armXml(), "arm3.osim"));
    ASSERT_EQ(model->nu(), 3);
    Data data(*model);
    StationTask tip(*model, 3, Eigen::Vector3d(kL, 0, 0));
    std::mt19937 rng(32);
    for (int trial = 0; trial < 3; ++trial) {
        const Eigen::Vector3d q = randomVector(3, rng, 1.5), u = randomVector(3, rng, 2.0);
        // Closed form.
        Eigen::Vector3d th, w;
        for (int i = 0; i < 3; ++i) {
            th[i] = q.head(i + 1).sum();
            w[i] = u.head(i + 1).sum();
        }
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        Eigen::Matrix<double, 2, 3> Jtip = Eigen::Matrix<double, 2, 3>::Zero();
        Eigen::Vector2d jdu = Eigen::Vector2d::Zero();
        for (int i = 0; i < 3; ++i) {
            Eigen::Matrix<double, 2, 3> Jv = Eigen::Matrix<double, 2, 3>::Zero();
            for (int j = 0; j <= i; ++j) {
                for (int k = j; k < i; ++k)
                    Jv.col(j) += kL * Eigen::Vector2d(-std::sin(th[k]), std::cos(th[k]));
                Jv.col(j) += kL / 2 * Eigen::Vector2d(-std::sin(th[i]), std::cos(th[i]));
            }
            Eigen::RowVector3d Jw = Eigen::RowVector3d::Zero();
            Jw.head(i + 1).setOnes();
            M += kM[i] * Jv.transpose() * Jv + kI[i] * Jw.transpose() * Jw;
            g += -kM[i] * Jv.transpose() * Eigen::Vector2d(0, -kG);
            for (int j = 0; j <= i; ++j)
                Jtip(0, j) -= kL * std::sin(th[i]), Jtip(1, j) += kL * std::cos(th[i]);
            jdu -= kL * w[i] * w[i] * Eigen::Vector2d(std::cos(th[i]), std::sin(th[i]));
        }
        const Eigen::Matrix2d lamRef = (Jtip * M.inverse() * Jtip.transpose()).inverse();
        const Eigen::Vector2d pRef = lamRef * Jtip * M.inverse() * g;

        setState(*model, data, q, u);
        computeControlDynamics(*model, data);
        tip.update(*model, data);
        EXPECT_LT((tip.jacobian().topRows(2) - Jtip).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT(tip.jacobian().row(2).cwiseAbs().maxCoeff(), 1e-15);
        EXPECT_LT((tip.jdotU().head(2) - jdu).cwiseAbs().maxCoeff(), 1e-12);
        OperationalSpaceData os(*model, 3);
        computeOperationalSpace(*model, data, tip, os);
        // The z row of a planar arm is zero: J M^-1 J^T has rank 2, Lambda is its pseudo-inverse
        // (the 2 x 2 closed-form inertia, zero in z).
        EXPECT_EQ(os.rank, 2);
        EXPECT_LT((os.lambda.topLeftCorner(2, 2) - lamRef).cwiseAbs().maxCoeff(),
                  1e-10 * lamRef.norm());
        EXPECT_LT(os.lambda.row(2).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((os.p.head(2) - pRef).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, pRef.norm()));
        // Jbar restricted to the plane inverts J there; N keeps q in J's null space.
        EXPECT_LT((Jtip * os.jbar.leftCols(2) - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(),
                  1e-10);
        EXPECT_LT((Jtip * os.nullspace).cwiseAbs().maxCoeff(), 1e-10);
    }
}
