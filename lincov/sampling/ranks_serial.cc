// One rank: the build without MPI (LINCOV_WITH_MPI off). See ranks.h.
#include "lincov/sampling/ranks.h"
#include "lincov/sampling/ranks_common.h"

namespace lincov::ranks {

void Init(int*, char***) {}
void Finalize() {}
int Rank() { return 0; }
int Size() { return 1; }
bool IsRoot() { return true; }
Block BlockOf(int n, int rank, int size) { return detail::BlockOfImpl(n, rank, size); }
int OwnerOf(int index, int n, int size) { return detail::OwnerOfImpl(index, n, size); }
std::vector<std::string> AllGather(int, const std::vector<std::string>& mine) { return mine; }
IndexFailure AgreeOnFailure(int, const IndexFailure& mine) { return mine; }
bool AnyRank(bool flag) { return flag; }
int BroadcastFromRoot(int value) { return value; }

}  // namespace lincov::ranks
