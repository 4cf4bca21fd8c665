#include "transition/stm_table.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lincov::transition {
namespace {
constexpr double kNodeTimeTolerance = 1e-6;  // s
}

Matrix6d SymplecticInverse(const Matrix6d& phi) {
  Matrix6d inv;
  inv.topLeftCorner<3, 3>() = phi.bottomRightCorner<3, 3>().transpose();
  inv.topRightCorner<3, 3>() = -phi.topRightCorner<3, 3>().transpose();
  inv.bottomLeftCorner<3, 3>() = -phi.bottomLeftCorner<3, 3>().transpose();
  inv.bottomRightCorner<3, 3>() = phi.topLeftCorner<3, 3>().transpose();
  return inv;
}

Matrix6d NondimensionalStm(const Matrix6d& phi, double time_scale_s) {
  Matrix6d out = phi;
  out.topRightCorner<3, 3>() /= time_scale_s;
  out.bottomLeftCorner<3, 3>() *= time_scale_s;
  return out;
}

double SymplecticDefect(const Matrix6d& phi, double time_scale_s) {
  Matrix6d j = Matrix6d::Zero();
  j.topRightCorner<3, 3>() = Matrix3d::Identity();
  j.bottomLeftCorner<3, 3>() = -Matrix3d::Identity();
  const Matrix6d p = NondimensionalStm(phi, time_scale_s);
  return (p.transpose() * j * p - j).cwiseAbs().maxCoeff();
}

std::vector<double> StmTable::SortedNodeTimes(double t0, std::vector<double> node_times) {
  node_times.push_back(t0);
  std::sort(node_times.begin(), node_times.end());
  if (node_times.front() < t0 - kNodeTimeTolerance) {
    throw std::invalid_argument("StmTable: node time " + std::to_string(node_times.front()) +
                                " before the reference start " + std::to_string(t0));
  }
  std::vector<double> times;
  for (double t : node_times) {
    if (times.empty() || t - times.back() > kNodeTimeTolerance) times.push_back(t);
  }
  times.front() = t0;
  return times;
}

StmTable::StmTable(const Propagator& propagator, double t0, const Vector6d& x0,
                   std::vector<double> node_times) {
  times_ = SortedNodeTimes(t0, std::move(node_times));
  states_.reserve(times_.size());
  segments_.reserve(times_.size());
  states_.push_back(x0);
  for (std::size_t k = 0; k + 1 < times_.size(); ++k) {
    const StateAndStm s = propagator.PropagateWithStm(times_[k], states_[k], times_[k + 1]);
    states_.push_back(s.x);
    segments_.push_back(s.phi);
  }
}

std::size_t StmTable::Index(double t) const {
  const auto it = std::lower_bound(times_.begin(), times_.end(), t - kNodeTimeTolerance);
  if (it == times_.end() || std::abs(*it - t) > kNodeTimeTolerance) {
    throw std::out_of_range("StmTable: t = " + std::to_string(t) +
                            " s is not a node of the reference's STM table");
  }
  return static_cast<std::size_t>(it - times_.begin());
}

Matrix6d StmTable::Phi(double t2, double t1) const {
  const std::size_t i1 = Index(t1);
  const std::size_t i2 = Index(t2);
  const std::size_t lo = std::min(i1, i2), hi = std::max(i1, i2);
  Matrix6d phi = Matrix6d::Identity();
  for (std::size_t k = lo; k < hi; ++k) phi = segments_[k] * phi;
  return i2 >= i1 ? phi : SymplecticInverse(phi);
}

}  // namespace lincov::transition
