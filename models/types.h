#pragma once
// Fixed-size Eigen types shared by every part of lincov. A state is [r; v] (km, km/s) in the
// frame named by the variable (GCRS unless said otherwise); a 6x6 STM is partitioned as the
// seed's (C7): Phi = [Phi1 Phi2; Phi3 Phi4].
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products everywhere

namespace lincov {

using Vector3d = Eigen::Vector3d;
using Vector4d = Eigen::Vector4d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix3d = Eigen::Matrix3d;
using Matrix4d = Eigen::Matrix4d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix36d = Eigen::Matrix<double, 3, 6>;
using Matrix63d = Eigen::Matrix<double, 6, 3>;
using Matrix64d = Eigen::Matrix<double, 6, 4>;
using Matrix46d = Eigen::Matrix<double, 4, 6>;
using RowVector6d = Eigen::Matrix<double, 1, 6>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

}  // namespace lincov
