#include "models/angle_error_partials.h"

#include <array>
#include <stdexcept>

namespace lincov::models {
namespace {
const std::array<std::string, 3> kAngleNames = {"subtense", "right_ascension", "declination"};
}

std::optional<int> AngleQuantityIndex(const std::string& name) {
  for (std::size_t i = 0; i < kAngleNames.size(); ++i) {
    if (kAngleNames[i] == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

const std::string& AngleQuantityName(int i) {
  if (i < 0 || i >= static_cast<int>(kAngleNames.size())) {
    throw std::out_of_range("AngleQuantityName: row " + std::to_string(i) + " not 0, 1 or 2");
  }
  return kAngleNames[static_cast<std::size_t>(i)];
}

Vector3d AngleBiasColumn(const std::vector<int>& rows) {
  Vector3d col = Vector3d::Zero();
  for (int i : rows) {
    if (i < 0 || i > 2) {
      throw std::invalid_argument("AngleBiasColumn: row " + std::to_string(i) + " not 0, 1 or 2");
    }
    if (col(i) != 0.0) {
      throw std::invalid_argument("AngleBiasColumn: row " + std::to_string(i) + " listed twice");
    }
    col(i) = 1.0;
  }
  return col;
}

Matrix3d BodyPositionPartials(const AngleMeasurement& m) { return -m.H.leftCols<3>(); }

}  // namespace lincov::models
