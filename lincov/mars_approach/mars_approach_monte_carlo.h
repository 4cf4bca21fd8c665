#pragma once
// The Monte Carlo of the Mars approach (seed 003): each sample starts from the nominal final
// midcourse state with a sampled velocity error (magnitude and pointing, MidcourseErrorSample)
// and is propagated through the evaluation times with the full dynamics of the setup
// (transition::Propagator). Deterministic: sample k of pattern p draws from its own stream.
#include <atomic>
#include <string>
#include <vector>

#include "lincov/mars_approach/mars_approach_config.h"
#include "lincov/mars_approach/mars_approach_reference.h"
#include "lincov/sampling/progress_bar.h"
#include "lincov/scenario/scenario.h"
#include "models/types.h"

namespace lincov {

/// The final-midcourse velocity error (3x1, km/s) of sample k of pattern index p (the draws
/// above): magnitude N(0, dv_sigma) along the unit direction tilted from `along` towards
/// `across` by the in-plane pointing error and towards `normal` by the out-of-plane one. Used by
/// RunMarsApproach with the error frame of the approach, and by tests to redraw a sample.
Vector3d MidcourseErrorSample(const MarsApproachConfig& config, int p, int k, const Vector3d& along,
                              const Vector3d& across, const Vector3d& normal);

namespace mars {

/// The Monte Carlo states: mc[p][k][j] is sample k of pattern index p at evaluation time
/// eval[j] (6x1, km, km/s, Mars-centred GCRS axes).
using ApproachMonteCarlo = std::vector<std::vector<std::vector<Vector6d>>>;

/// A stage's progress: the context's callback and, when asked, the stderr bar. Tick() may be
/// called from any thread.
class StageProgress {
 public:
  StageProgress(const RunContext& context, std::string stage, int total)
      : context_(context),
        stage_(std::move(stage)),
        total_(total),
        bar_(stage_, context.progress_bar, total) {}
  ~StageProgress() { bar_.Finish(); }
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;
  void Tick() {
    bar_.Tick();
    const long long done = ++done_;
    if (context_.progress) context_.progress(stage_, done, total_);
  }

 private:
  const RunContext& context_;
  std::string stage_;
  long long total_;
  ProgressBar bar_;
  std::atomic<long long> done_{0};
};

/// The samples of both patterns (see RunMarsApproach), `context.threads` at a time (each into
/// its own slot: the states do not depend on the threads); the cancel flag is checked before
/// every sample (throws Interrupted).
ApproachMonteCarlo RunApproachMonteCarlo(const ApproachSetup& s, const RunContext& context);

}  // namespace mars
}  // namespace lincov
