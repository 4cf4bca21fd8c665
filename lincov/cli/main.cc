// The `lincov` program: see lincov/cli.h for the commands and exit statuses. Under mpirun
// (LINCOV_WITH_MPI) every rank runs this; without mpirun it is one rank.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <exception>

#include "lincov/cli/cli.h"
#include "lincov/sampling/ranks.h"
#include "lincov/scenario/exit_status.h"

namespace {

std::atomic<bool>* g_flag = nullptr;

extern "C" void OnTerminate(int) { g_flag->store(true); }

/// Open MPI's mpirun (4.1) answers SIGINT or SIGTERM by sending SIGTERM to every rank (measured:
/// docs/scaling.md); a rank treats it as its Ctrl-C: the CLI's interrupt flag, exit 130.
void TreatTermAsInterrupt() {
  g_flag = &lincov::InterruptFlag();
  struct sigaction sa {};
  sa.sa_handler = OnTerminate;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  lincov::InstallInterruptHandler();  // first, so an early Ctrl-C also ends with 130
  try {
    lincov::ranks::Init(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return lincov::kExitNumerical;
  }
  if (lincov::ranks::Size() > 1) TreatTermAsInterrupt();
  int status = lincov::RunCli(argc, argv);
  // Rank 0 alone writes (and so alone can fail writing): every rank ends with its status.
  status = lincov::ranks::BroadcastFromRoot(status);
  lincov::ranks::Finalize();
  return status;
}
