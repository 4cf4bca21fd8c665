#pragma once
// Internal to reports/oem.cc (the OEM writer) and reports/oem_reader.cc (the parser): the
// keywords and sizes of CCSDS 502.0 that both sides of the KVN syntax must agree on.
#include <cstddef>
#include <string_view>

namespace lincov::reports::oem_syntax {

inline constexpr std::string_view kVersionKeyword = "CCSDS_OEM_VERS";  // first line, 502.0 5.2.2
inline constexpr std::string_view kComment = "COMMENT";                // 502.0 7.8
inline constexpr int kMatrixSize = 6;                                  // [x y z vx vy vz]
inline constexpr std::size_t kLowerTriangleSize = 21;                  // 6 * 7 / 2

}  // namespace lincov::reports::oem_syntax
