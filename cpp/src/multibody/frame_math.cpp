#include "neuromech/multibody/frame_math.hpp"

namespace neuromech {

Eigen::Matrix3d rotationBodyFixedXYZ(const Eigen::Vector3d& a) {
    return (Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()))
        .toRotationMatrix();
}

Eigen::Vector3d bodyFixedXYZFromRotation(const Eigen::Matrix3d& R) {
    SimTK::Mat33 m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
    SimTK::Rotation rot(m, true);
    return fromSimTK(rot.convertRotationToBodyFixedXYZ());
}

Eigen::Isometry3d frameTransform(const FrameSpec& f) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = rotationBodyFixedXYZ(f.orientation);
    X.translation() = f.translation;
    return X;
}

Eigen::Matrix3d inertiaMatrix(const Eigen::Matrix<double, 6, 1>& I) {
    Eigen::Matrix3d m;
    m << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    return m;
}

SimTK::Transform toSimTK(const Eigen::Isometry3d& X) {
    SimTK::Mat33 m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m(i, j) = X.linear()(i, j);
    return SimTK::Transform(SimTK::Rotation(m, true), toSimTK(Eigen::Vector3d(X.translation())));
}

Eigen::Isometry3d fromSimTK(const SimTK::Transform& X) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out.linear()(i, j) = X.R().asMat33()(i, j);
    out.translation() = fromSimTK(X.p());
    return out;
}

}  // namespace neuromech
