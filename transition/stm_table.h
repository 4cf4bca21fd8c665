#pragma once
// State-transition matrices along one reference trajectory. The table holds the reference state
// at each node time and the segment STMs Phi(t_{k+1}, t_k), each integrated from the identity at
// t_k (so no product ever mixes a huge and a small matrix). Phi(t2, t1) for nodes t1 < t2 is the
// product of the segments; for t2 < t1 it is the symplectic inverse of Phi(t1, t2) (seed 001 (C9))
// rather than a general matrix inverse.
#include <utility>
#include <vector>

#include "models/types.h"
#include "transition/propagator.h"

namespace lincov::transition {

/// Inverse of a symplectic 6x6 STM, seed 001 (C9): Phi^-1 = [Phi4^T -Phi2^T; -Phi3^T Phi1^T].
Matrix6d SymplecticInverse(const Matrix6d& phi);

/// ||Phi~^T J Phi~ - J||_max with J = [0 I; -I 0], on the nondimensional Phi~ = [Phi1, Phi2/T;
/// Phi3 T, Phi4] (time unit T, s; T = the span of Phi makes all blocks O(1)): zero for an exact
/// Hamiltonian flow. Scaling leaves symplecticity unchanged and makes the measure unit-free.
double SymplecticDefect(const Matrix6d& phi, double time_scale_s = 1.0);

/// Phi~ of SymplecticDefect: the STM in units of km and km/T.
Matrix6d NondimensionalStm(const Matrix6d& phi, double time_scale_s);

class StmTable {
 public:
  /// Integrates the reference from (t0, x0) through every node (t0 is added as a node; the rest
  /// are sorted and de-duplicated to 1e-6 s; all must be >= t0).
  StmTable(const Propagator& propagator, double t0, const Vector6d& x0,
           std::vector<double> node_times);

  /// Along given states (an imported reference): the node times as above (t0 added, sorted,
  /// de-duplicated), the reference state at each node state_at(t) (not our propagation), and
  /// each segment STM integrated with `propagator` from the identity at the given state of its
  /// first node. With state_at the propagation from (t0, x0) this is the table above.
  template <typename StateAt>
  StmTable(const Propagator& propagator, double t0, std::vector<double> node_times,
           const StateAt& state_at) {
    times_ = SortedNodeTimes(t0, std::move(node_times));
    for (double t : times_) states_.push_back(state_at(t));
    for (std::size_t k = 0; k + 1 < times_.size(); ++k) {
      segments_.push_back(propagator.PropagateWithStm(times_[k], states_[k], times_[k + 1]).phi);
    }
  }

  /// t0 and node_times sorted and de-duplicated to 1e-6 s (the first is t0). Throws
  /// std::invalid_argument if a node is before t0.
  static std::vector<double> SortedNodeTimes(double t0, std::vector<double> node_times);

  const std::vector<double>& times() const { return times_; }
  /// Reference state at a node. Throws std::out_of_range if t is not a node.
  const Vector6d& State(double t) const { return states_[Index(t)]; }
  /// Phi(t2, t1) between two nodes (either order).
  Matrix6d Phi(double t2, double t1) const;
  /// Index of the node at t (within 1e-6 s); throws std::out_of_range otherwise.
  std::size_t Index(double t) const;
  /// Segment STM Phi(t_{k+1}, t_k).
  const Matrix6d& Segment(std::size_t k) const { return segments_[k]; }

 private:
  std::vector<double> times_;
  std::vector<Vector6d> states_;
  std::vector<Matrix6d> segments_;
};

}  // namespace lincov::transition
