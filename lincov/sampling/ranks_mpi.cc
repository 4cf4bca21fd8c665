// The MPI rank layer (LINCOV_WITH_MPI): MPI_COMM_WORLD, Open MPI from Debian. See ranks.h.
#include <fmt/format.h>
#include <mpi.h>

#include <climits>
#include <cstdint>
#include <stdexcept>

#include "lincov/sampling/ranks.h"
#include "lincov/sampling/ranks_common.h"

namespace lincov::ranks {
namespace {

bool g_initialised_here = false;

/// MPI is up (Init ran, or a host program initialised it) and not yet finalised.
bool Active() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised != 0 && finalised == 0;
}

void Check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(fmt::format("MPI: {} failed ({})", what, rc));
}

}  // namespace

void Init(int* argc, char*** argv) {
  if (Active()) return;
  // A plain `lincov ...` is one rank: an Open MPI singleton MPI_Init would start an `orted`
  // daemon and wait for it (measured 0.3-0.9 s wall per command, docs/performance.md), for
  // nothing. Size() is 1 without MPI, so the run is the same.
  if (!LaunchedByMpiLauncher()) return;
  int provided = 0;
  // SERIALIZED, not FUNNELED: the CLI makes its MPI calls from its computing thread (one at a
  // time), not from the thread that called Init.
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  g_initialised_here = true;
  // Errors come back as return codes (Check throws) rather than aborting the job.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  if (provided < MPI_THREAD_SERIALIZED) {
    throw std::runtime_error("MPI: this MPI library does not provide MPI_THREAD_SERIALIZED");
  }
}

void Finalize() {
  if (g_initialised_here && Active()) MPI_Finalize();
}

int Rank() {
  if (!Active()) return 0;
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int Size() {
  if (!Active()) return 1;
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

bool IsRoot() { return Rank() == 0; }

Block BlockOf(int n, int rank, int size) { return detail::BlockOfImpl(n, rank, size); }
int OwnerOf(int index, int n, int size) { return detail::OwnerOfImpl(index, n, size); }

std::vector<std::string> AllGather(int n, const std::vector<std::string>& mine) {
  const int size = Size();
  if (size == 1) return mine;
  // One buffer per rank: [u64 length][bytes] per index of its block.
  ByteWriter w;
  for (const std::string& s : mine) w.PutString(s);
  const std::string local = w.Take();
  if (local.size() > static_cast<std::size_t>(INT_MAX)) {
    throw std::runtime_error("MPI: a rank's gathered results exceed 2^31 - 1 bytes");
  }
  const int local_bytes = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size);
  Check(MPI_Allgather(&local_bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD),
        "MPI_Allgather of the result sizes");
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    displs[r] = static_cast<int>(total);
    total += counts[r];
    if (total > INT_MAX) {
      throw std::runtime_error("MPI: the gathered results exceed 2^31 - 1 bytes");
    }
  }
  std::string all(static_cast<std::size_t>(total), '\0');
  Check(MPI_Allgatherv(local.data(), local_bytes, MPI_BYTE, all.data(), counts.data(),
                       displs.data(), MPI_BYTE, MPI_COMM_WORLD),
        "MPI_Allgatherv of the results");
  std::vector<std::string> out;
  out.reserve(n);
  ByteReader reader(all);
  for (int r = 0; r < size; ++r) {
    const Block b = BlockOf(n, r, size);
    for (int i = b.begin; i < b.end; ++i) out.push_back(reader.GetString());
  }
  return out;
}

IndexFailure AgreeOnFailure(int n, const IndexFailure& mine) {
  const int size = Size();
  if (size == 1) return mine;
  const int local = mine.index >= 0 ? mine.index : INT_MAX;
  int lowest = INT_MAX;
  Check(MPI_Allreduce(&local, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD),
        "MPI_Allreduce of the failing index");
  IndexFailure out;
  if (lowest == INT_MAX) return out;
  // The owner of the lowest failing index sends why.
  const int owner = OwnerOf(lowest, n, size);
  const bool own = Rank() == owner;
  int header[2] = {own && mine.bad_input ? 1 : 0, own ? static_cast<int>(mine.message.size()) : 0};
  Check(MPI_Bcast(header, 2, MPI_INT, owner, MPI_COMM_WORLD), "MPI_Bcast of a failure");
  std::string message = own ? mine.message : std::string(static_cast<std::size_t>(header[1]), ' ');
  Check(MPI_Bcast(message.data(), header[1], MPI_CHAR, owner, MPI_COMM_WORLD),
        "MPI_Bcast of a failure message");
  out.index = lowest;
  out.bad_input = header[0] != 0;
  out.message = std::move(message);
  return out;
}

bool AnyRank(bool flag) {
  if (Size() == 1) return flag;
  int local = flag ? 1 : 0, any = 0;
  Check(MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD),
        "MPI_Allreduce of the stop flag");
  return any != 0;
}

int BroadcastFromRoot(int value) {
  if (Size() == 1) return value;
  Check(MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast from rank 0");
  return value;
}

}  // namespace lincov::ranks
