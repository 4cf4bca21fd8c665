#pragma once
// The ranks of a distributed run (`mpirun -n N lincov ...`, issue 17). Under LINCOV_WITH_MPI the
// implementation is MPI's (ranks_mpi.cc, MPI_COMM_WORLD); otherwise, or when MPI was not
// initialised (a plain run, the Python module, a test), there is one rank (ranks_serial.cc or
// the same code with Size() == 1) and every call below is local.
//
// Work is split by index: rank r takes the contiguous block BlockOf(n, r, size) of the indices
// 0 .. n-1 (each index's random stream already comes from (seed, index)), computes each index's
// result as a byte string, and AllGather gives every rank all n strings in index order. Every
// rank then runs the same reduction in index order, so the results are byte-identical to one
// process for any rank and thread count, and every rank takes the same path afterwards (the same
// exceptions, the same exit status) without further agreement. Only rank 0 prints and writes.
//
// Thread use: MPI calls are made by one thread at a time (the CLI's computing thread, not always
// the thread that called Init), so Init asks for MPI_THREAD_SERIALIZED.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace lincov::ranks {

/// The environment variables one of which an MPI launcher sets in every process it starts:
/// Open MPI's mpirun (OMPI_COMM_WORLD_SIZE), a PMIx launcher such as Open MPI 5 or Slurm's
/// srun --mpi=pmix (PMIX_RANK), MPICH's Hydra and Slurm's PMI-2 (PMI_RANK, PMI_SIZE).
inline constexpr const char* kLauncherVariables[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK",
                                                     "PMI_RANK", "PMI_SIZE"};
/// Whether one of kLauncherVariables is set, i.e. this process was started by mpirun/srun.
inline bool LaunchedByMpiLauncher() {
  for (const char* name : kLauncherVariables) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

/// MPI_Init_thread under LINCOV_WITH_MPI when LaunchedByMpiLauncher() (no-op otherwise: a plain
/// `lincov ...` is one rank and starts no MPI runtime). Call once, first thing in main.
void Init(int* argc, char*** argv);
/// MPI_Finalize if Init initialised MPI (no-op otherwise).
void Finalize();

int Rank();     ///< 0 .. Size() - 1; 0 without MPI
int Size();     ///< number of ranks; 1 without MPI
bool IsRoot();  ///< Rank() == 0: the rank that prints and writes

/// Indices [begin, end) of one rank.
struct Block {
  int begin{0};
  int end{0};
};
/// Rank `rank` of `size` takes a contiguous block; the first n % size ranks one index more.
Block BlockOf(int n, int rank, int size);
/// The rank whose BlockOf holds `index`.
int OwnerOf(int index, int n, int size);

/// Every rank passes the strings of its own block (BlockOf(n, Rank(), Size()), in index order);
/// every rank receives all n, in index order. Total size limited to 2^31 - 1 bytes (MPI counts).
std::vector<std::string> AllGather(int n, const std::vector<std::string>& mine);

/// A failure of one index: its index (-1: none), whether it was bad input
/// (std::invalid_argument) or numerical, and its message.
struct IndexFailure {
  int index{-1};
  bool bad_input{false};
  std::string message;
};
/// The failure of the lowest failing index over all ranks (index -1 if none), on every rank.
IndexFailure AgreeOnFailure(int n, const IndexFailure& mine);

/// true on every rank if `flag` is true on any (the stop flag of a cancelled run).
bool AnyRank(bool flag);

/// Rank 0's value, on every rank (the exit status: rank 0 alone writes, so it alone can fail
/// writing).
int BroadcastFromRoot(int value);

/// Appends values to a byte string (the per-index results AllGather moves). Fixed-size values
/// are copied bit for bit (same machine architecture on every rank), so doubles round-trip
/// exactly.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "Put copies bytes");
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(&bytes_[at], &v, sizeof(T));
  }
  void PutString(const std::string& s) {
    Put<std::uint64_t>(s.size());
    bytes_ += s;
  }
  void PutDoubles(const std::vector<double>& v) {
    Put<std::uint64_t>(v.size());
    for (double x : v) Put(x);
  }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what ByteWriter wrote, in the same order. @throws std::runtime_error past the end.
class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>, "Get copies bytes");
    Need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string GetString() {
    const auto n = static_cast<std::size_t>(Get<std::uint64_t>());
    Need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::vector<double> GetDoubles() {
    const auto n = static_cast<std::size_t>(Get<std::uint64_t>());
    std::vector<double> v;
    v.reserve(n);
    for (std::size_t k = 0; k < n; ++k) v.push_back(Get<double>());
    return v;
  }

 private:
  void Need(std::size_t n) const {
    if (at_ + n > bytes_.size()) throw std::runtime_error("ranks: a gathered result is truncated");
  }
  const std::string& bytes_;
  std::size_t at_{0};
};

}  // namespace lincov::ranks
