// The `lincov` program: see lincov/cli.h for the commands and exit statuses. Under mpirun
// (LINCOV_WITH_MPI) every rank runs this; without mpirun it is one rank.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "lincov/cli/cli.h"
#include "lincov/sampling/ranks.h"
#include "lincov/scenario/exit_status.h"

namespace {

std::atomic<bool>* g_flag = nullptr;
/// True until MPI is up: a SIGTERM then ends the process at once (nothing computed, nothing
/// written), since MPI_Init itself may wait for a rank that has already gone.
std::atomic<bool> g_starting{true};

extern "C" void OnTerminate(int) {
  if (g_starting.load()) std::_Exit(lincov::kExitInterrupted);  // async-signal-safe
  g_flag->store(true);
}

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
  // Under a launcher, before MPI_Init: a SIGTERM that mpirun forwards while MPI starts (a second
  // or more on a loaded machine) is the same interrupt. With the handler installed after Init the
  // MPI interrupt test lost one rank's status in about 1 run of 3 (that rank, we think, was still
  // starting and was killed by mpirun after the others had ended).
  if (lincov::ranks::LaunchedByMpiLauncher()) TreatTermAsInterrupt();
  try {
    lincov::ranks::Init(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return lincov::kExitNumerical;
  }
  g_starting.store(false);
  int status = lincov::RunCli(argc, argv);
  // Rank 0 alone writes (and so alone can fail writing): every rank ends with its status.
  status = lincov::ranks::BroadcastFromRoot(status);
  lincov::ranks::Finalize();
  return status;
}
