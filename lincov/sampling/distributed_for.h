#pragma once
// DistributedFor: ParallelFor over the ranks of an MPI run (ranks.h), then over threads inside
// each rank. Index i's result is f(i) as a byte string (ranks::ByteWriter); every rank gets all
// n in index order, so a reduction in index order gives the same bytes for any rank and thread
// count.
//
// Failures: an exception from f(i) is kept per index; the lowest failing index over all ranks
// wins (ranks::AgreeOnFailure) and is rethrown on every rank — its own exception on the rank
// that ran it, std::invalid_argument (bad input) or NumericalError with the same message on the
// others — so no rank waits in a collective for a rank that gave up. With more than one rank,
// rank 0 first names the rank, the index and why on stderr.
//
// Stop: f returns an empty string for an index it skipped because the run was cancelled; the
// cancel flag is or-ed over the ranks (ranks::AnyRank) into DistributedResults::cancelled, and
// the results (with their empty strings) are gathered still, for a caller that shows a partial
// run.
//
// Nesting: a DistributedFor called while another one runs (a sweep point's own entry-phase
// Monte Carlo, on a worker thread) runs on this rank alone, without collectives.
#include <atomic>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov/sampling/parallel_for.h"
#include "lincov/sampling/psd_check.h"
#include "lincov/sampling/ranks.h"

namespace lincov {

struct DistributedResults {
  std::vector<std::string> results;  ///< n byte strings, index order (empty: skipped)
  bool cancelled{false};             ///< the cancel flag was set on some rank
};

namespace detail {
/// Depth of DistributedFor calls in progress in this process (a nested call stays local).
inline std::atomic<int> g_distributed_depth{0};

inline ranks::IndexFailure Describe(int index, const std::exception_ptr& e) {
  ranks::IndexFailure f;
  f.index = index;
  try {
    std::rethrow_exception(e);
  } catch (const std::invalid_argument& ex) {
    f.bad_input = true;
    f.message = ex.what();
  } catch (const std::exception& ex) {
    f.message = ex.what();
  } catch (...) {
    f.message = "unknown exception";
  }
  return f;
}
}  // namespace detail

/// f(i) for i = 0 .. n-1 over ranks and `threads` workers per rank (see the file comment);
/// `what` names an index in messages ("sweep point", "sample"); numbered from 1 if one_based.
template <typename F>
DistributedResults DistributedFor(int n, int threads, const char* what, bool one_based,
                                  const std::atomic<bool>* cancel, F&& f) {
  const bool distributed = detail::g_distributed_depth.fetch_add(1) == 0 && ranks::Size() > 1;
  const int size = distributed ? ranks::Size() : 1;
  const int rank = distributed ? ranks::Rank() : 0;
  const ranks::Block b = ranks::BlockOf(n, rank, size);
  const int m = b.end - b.begin;
  std::vector<std::string> mine(m);
  std::vector<std::exception_ptr> errors(m);
  ParallelFor(m, threads, [&](int j) {
    try {
      mine[j] = f(b.begin + j);
    } catch (...) {
      errors[j] = std::current_exception();
    }
  });
  detail::g_distributed_depth.fetch_sub(1);
  ranks::IndexFailure local;
  int local_j = -1;
  for (int j = 0; j < m && local_j < 0; ++j) {
    if (errors[j]) {
      local = detail::Describe(b.begin + j, errors[j]);
      local_j = j;
    }
  }
  DistributedResults out;
  const bool stop = cancel != nullptr && cancel->load();
  if (!distributed) {
    if (local_j >= 0) std::rethrow_exception(errors[local_j]);
    out.results = std::move(mine);
    out.cancelled = stop;
    return out;
  }
  const ranks::IndexFailure agreed = ranks::AgreeOnFailure(n, local);
  if (agreed.index >= 0) {
    if (ranks::IsRoot()) {
      std::fprintf(stderr, "lincov: rank %d failed at %s %d of %d: %s\n",
                   ranks::OwnerOf(agreed.index, n, size), what, agreed.index + (one_based ? 1 : 0),
                   n, agreed.message.c_str());
    }
    if (agreed.index == local.index) std::rethrow_exception(errors[local_j]);
    if (agreed.bad_input) throw std::invalid_argument(agreed.message);
    throw NumericalError(agreed.message);
  }
  out.cancelled = ranks::AnyRank(stop);
  out.results = ranks::AllGather(n, mine);  // also when cancelled: a partial run may be shown
  return out;
}

}  // namespace lincov
