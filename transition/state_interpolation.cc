#include "transition/state_interpolation.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lincov::transition {
namespace {

// First index of the `count` samples nearest t: the window centred on t's interval, shifted
// inwards at the ends of the span.
std::size_t WindowStart(const std::vector<double>& times, double t, std::size_t count) {
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t right = static_cast<std::size_t>(upper - times.begin());  // first > t
  const std::size_t left_wanted = count / 2;
  std::size_t start = right > left_wanted ? right - left_wanted : 0;
  if (start + count > times.size()) start = times.size() - count;
  return start;
}

// Lagrange through (x_i, y_i), i in [start, start + count), at t; the time origin is moved to t
// (differences of nearby times, no cancellation against the large TDB values).
Vector6d Lagrange(const std::vector<double>& x, const std::vector<Vector6d>& y, std::size_t start,
                  std::size_t count, double t) {
  Vector6d out = Vector6d::Zero();
  for (std::size_t j = start; j < start + count; ++j) {
    if (x[j] == t) return y[j];
    double l = 1.0;
    for (std::size_t m = start; m < start + count; ++m) {
      if (m != j) l *= (t - x[m]) / (x[j] - x[m]);
    }
    out += l * y[j];
  }
  return out;
}

// Hermite (value and derivative at each node) by divided differences on the doubled nodes
// z_{2i} = z_{2i+1} = x_i; returns the position and its time derivative at t.
Vector6d Hermite(const std::vector<double>& x, const std::vector<Vector6d>& y, std::size_t start,
                 std::size_t count, double t) {
  const std::size_t m = 2 * count;
  std::vector<double> z(m);
  std::vector<Vector3d> q(m);  // divided-difference table, one column at a time
  for (std::size_t i = 0; i < count; ++i) {
    z[2 * i] = z[2 * i + 1] = x[start + i] - t;
    q[2 * i] = q[2 * i + 1] = y[start + i].head<3>();
  }
  std::vector<Vector3d> coeff(m);
  coeff[0] = q[0];
  // Column 1: derivatives for doubled nodes, ordinary differences otherwise.
  std::vector<Vector3d> col(m);
  for (std::size_t i = m - 1; i >= 1; --i) {
    col[i] = (i % 2 == 1) ? Vector3d(y[start + i / 2].tail<3>())
                          : Vector3d((q[i] - q[i - 1]) / (z[i] - z[i - 1]));
  }
  coeff[1] = col[1];
  for (std::size_t k = 2; k < m; ++k) {
    for (std::size_t i = m - 1; i >= k; --i) col[i] = (col[i] - col[i - 1]) / (z[i] - z[i - k]);
    coeff[k] = col[k];
  }
  // Newton form at s = 0 (t itself): p(0) and p'(0) by Horner with derivative.
  Vector3d p = coeff[m - 1];
  Vector3d dp = Vector3d::Zero();
  for (std::size_t k = m - 1; k-- > 0;) {
    dp = dp * (0.0 - z[k]) + p;
    p = p * (0.0 - z[k]) + coeff[k];
  }
  Vector6d out;
  out << p, dp;
  return out;
}

constexpr double kEntryTimeToleranceS = 1e-9;  // bisection stop: far below the microsecond epochs
constexpr int kMaxBisections = 200;

double RadiusExcess(const StateInterpolator& states, double t, double entry_radius_km) {
  return states.State(t).head<3>().norm() - entry_radius_km;
}

}  // namespace

int SamplesNeeded(InterpolationMethod method, int degree) {
  return method == InterpolationMethod::kLagrange ? degree + 1 : (degree + 2) / 2;
}

StateInterpolator::StateInterpolator(std::vector<double> times, std::vector<Vector6d> states,
                                     InterpolationMethod method, int degree)
    : times_(std::move(times)), states_(std::move(states)), method_(method), degree_(degree) {
  if (times_.size() != states_.size()) {
    throw std::invalid_argument("StateInterpolator: times and states differ in number");
  }
  if (degree_ < 1) throw std::invalid_argument("StateInterpolator: degree must be >= 1");
  const int needed = SamplesNeeded(method_, degree_);
  if (static_cast<int>(times_.size()) < needed) {
    throw std::invalid_argument("StateInterpolator: degree " + std::to_string(degree_) + " needs " +
                                std::to_string(needed) + " samples, found " +
                                std::to_string(times_.size()));
  }
  for (std::size_t i = 1; i < times_.size(); ++i) {
    if (!(times_[i] > times_[i - 1])) {
      throw std::invalid_argument("StateInterpolator: times not strictly increasing at sample " +
                                  std::to_string(i));
    }
  }
}

Vector6d StateInterpolator::State(double t) const {
  if (!(t >= times_.front() && t <= times_.back())) {
    throw std::out_of_range("StateInterpolator: t = " + std::to_string(t) +
                            " s outside the samples' span");
  }
  const std::size_t count = static_cast<std::size_t>(SamplesNeeded(method_, degree_));
  const std::size_t start = WindowStart(times_, t, count);
  if (method_ == InterpolationMethod::kLagrange) return Lagrange(times_, states_, start, count, t);
  for (std::size_t j = start; j < start + count; ++j) {
    if (times_[j] == t) return states_[j];
  }
  return Hermite(times_, states_, start, count, t);
}

std::optional<double> FindEntry(const StateInterpolator& states, double entry_radius_km) {
  const std::vector<double>& t = states.times();
  const std::vector<Vector6d>& x = states.states();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double excess = x[i].head<3>().norm() - entry_radius_km;
    if (excess > kEntryRadiusToleranceKm) continue;
    if (i == 0) return std::nullopt;
    double t_entry = t[i];
    if (excess < -kEntryRadiusToleranceKm) {
      double lo = t[i - 1], hi = t[i];  // excess(lo) > 0 > excess(hi)
      for (int k = 0; k < kMaxBisections && hi - lo > kEntryTimeToleranceS; ++k) {
        const double mid = 0.5 * (lo + hi);
        (RadiusExcess(states, mid, entry_radius_km) > 0.0 ? lo : hi) = mid;
      }
      t_entry = 0.5 * (lo + hi);
    }
    const Vector6d at = states.State(t_entry);
    if (at.head<3>().dot(at.tail<3>()) >= 0.0) return std::nullopt;  // outbound
    return t_entry;
  }
  return std::nullopt;
}

}  // namespace lincov::transition
