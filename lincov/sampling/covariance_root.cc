#include "lincov/sampling/covariance_root.h"

namespace lincov {

template Eigen::Matrix<double, 3, 3> CovarianceFactor<3>(const Eigen::Matrix<double, 3, 3>&,
                                                         std::string_view);
template Eigen::Matrix<double, 6, 6> CovarianceFactor<6>(const Eigen::Matrix<double, 6, 6>&,
                                                         std::string_view);

}  // namespace lincov
