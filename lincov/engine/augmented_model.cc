#include "lincov/engine/augmented_model.h"

namespace lincov {

std::vector<int> AugmentedModel::FilterStates() const {
  std::vector<int> idx = {0, 1, 2, 3, 4, 5};
  for (std::size_t i = 0; i < error_states.size(); ++i) {
    if (error_states[i].treatment != FilterTreatment::kIgnored)
      idx.push_back(6 + static_cast<int>(i));
  }
  return idx;
}

Eigen::MatrixXd AugmentedModel::InitialCovariance() const {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(size(), size());
  for (const InitialCovarianceSource& s : initial) sum += s.covariance;
  return sum;
}

}  // namespace lincov
