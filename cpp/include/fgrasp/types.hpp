#pragma once
// Value types shared by the whole core: row-major so that numpy arrays map without copies.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fgrasp {

using Index = Eigen::Index;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
/// One 3-vector per row (contacts, normals or tangents of a grasp).
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// One wrench w = (f, tau) per row: the point set W whose hull defines Q_mu.
using Wrenches = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
/// Row-major dynamic matrix, e.g. N grasps x K friction values.
using MatrixRM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace fgrasp
