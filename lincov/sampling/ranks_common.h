#pragma once
// Block arithmetic shared by ranks_mpi.cc and ranks_serial.cc.
#include "lincov/sampling/ranks.h"

namespace lincov::ranks::detail {

inline Block BlockOfImpl(int n, int rank, int size) {
  const int base = n / size, extra = n % size;
  Block b;
  b.begin = rank * base + (rank < extra ? rank : extra);
  b.end = b.begin + base + (rank < extra ? 1 : 0);
  return b;
}

inline int OwnerOfImpl(int index, int n, int size) {
  const int base = n / size, extra = n % size;
  const int big = extra * (base + 1);  // indices held by the ranks with one more
  if (index < big) return index / (base + 1);
  return extra + (index - big) / base;
}

}  // namespace lincov::ranks::detail
