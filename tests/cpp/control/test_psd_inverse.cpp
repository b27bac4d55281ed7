// Tests of PsdInverse (control/psd_inverse.cpp): exact inverse of SPD matrices, the four
// Moore-Penrose conditions and the rank on rank-deficient PSD matrices, the damped inverse.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "../test_support.hpp"
#include "neuromech/control/psd_inverse.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {
Eigen::MatrixXd randomMatrix(int r, int c, std::mt19937& rng) {
    Eigen::MatrixXd B(r, c);
    std::normal_distribution<double> d;
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < c; ++j) B(i, j) = d(rng);
    return B;
}
}  // namespace

TEST(PsdInverse, InvertsSymmetricPositiveDefiniteMatrices) {
    std::mt19937 rng(11);
    PsdInverse inv(8);
    for (int n : {1, 3, 6, 8}) {
        const Eigen::MatrixXd B = randomMatrix(n, n, rng);
        const Eigen::MatrixXd A = B * B.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
        Eigen::MatrixXd X(n, n);
        EXPECT_EQ(inv.compute(A, X), n);
        EXPECT_LT((A * X - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-10) << n;
    }
}

TEST(PsdInverse, GivesTheMoorePenroseInverseOfRankDeficientMatrices) {
    std::mt19937 rng(12);
    PsdInverse inv(9);
    for (int r : {0, 1, 3, 6}) {
        const Eigen::MatrixXd B = randomMatrix(9, r, rng);
        const Eigen::MatrixXd A = B * B.transpose();
        Eigen::MatrixXd X(9, 9);
        EXPECT_EQ(inv.compute(A, X), r);
        const double s = std::max(1.0, A.norm());
        EXPECT_LT((A * X * A - A).norm() / s, 1e-10) << r;
        EXPECT_LT((X * A * X - X).norm() / std::max(1.0, X.norm()), 1e-10) << r;
        EXPECT_LT(((A * X).transpose() - A * X).norm(), 1e-10) << r;
        // Reference: the pseudo-inverse from the eigen-decomposition.
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
        Eigen::VectorXd lam = es.eigenvalues();
        for (int i = 0; i < 9; ++i)
            lam[i] = lam[i] > 1e-9 * std::max(1.0, lam.maxCoeff()) ? 1 / lam[i] : 0;
        const Eigen::MatrixXd ref =
            es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
        EXPECT_LT((X - ref).norm() / std::max(1.0, ref.norm()), 1e-8) << r;
    }
}

TEST(PsdInverse, DampsSingularMatricesWhenAsked) {
    std::mt19937 rng(13);
    PsdInverse inv(5);
    const Eigen::MatrixXd B = randomMatrix(5, 2, rng);
    const Eigen::MatrixXd A = B * B.transpose();
    Eigen::MatrixXd X(5, 5);
    PsdInverseOptions o;
    o.damping = 0.3;
    EXPECT_EQ(inv.compute(A, X, o), 2);
    const Eigen::MatrixXd Ad = A + 0.09 * Eigen::MatrixXd::Identity(5, 5);
    EXPECT_LT((Ad * X - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-10);
    Eigen::MatrixXd big(6, 6), out(6, 6);
    big.setIdentity();
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { inv.compute(big, out); }),
                    "exceeds the workspace size 5");
}
