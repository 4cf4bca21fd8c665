#pragma once
// Partials of the celestial-body angles of seed 001 App. B (models/observation.h) with respect to
// error states outside the vehicle's trajectory: a bias added to some of the angles, and an error
// in the observed body's ephemeris position.
//
// Angles z = [A, alpha, delta] (rad), in AngleMeasurement::z order, named
//   "subtense" (A = 2 gamma), "right_ascension" (alpha), "declination" (delta).
// A bias b (rad) on the listed angles:  z_measured = z + b e_S,  e_S = sum_{i in S} e_i, so its
// column of H is 1 on each listed angle's row (3x1, rad/rad): one bias per angle (S = {i}) or
// one per instrument shared by the listed angles.
// The body's ephemeris position error dr_B (km, GCRS): every angle is a function of
// d = r_B - r alone (gamma = asin(R/|d|), alpha and delta the direction of d), so
//   dz/dr_B = dz/dd = -dz/dr = -H_r,   H_r = AngleMeasurement::H's position columns (3x3, rad/km),
// the subtense row included (it depends on |d|).
#include <optional>
#include <string>
#include <vector>

#include "models/observation.h"
#include "models/types.h"

namespace lincov::models {

/// The angle's row in AngleMeasurement::z: "subtense" 0, "right_ascension" 1, "declination" 2;
/// nullopt for any other name.
std::optional<int> AngleQuantityIndex(const std::string& name);

/// The quantity name of row i (0..2) of AngleMeasurement::z. Throws std::out_of_range otherwise.
const std::string& AngleQuantityName(int i);

/// The column of H (3x1, rad/rad) of one bias added to the angles of rows `rows` (each 0..2,
/// distinct). Throws std::invalid_argument on a row outside 0..2 or listed twice.
Vector3d AngleBiasColumn(const std::vector<int>& rows);

/// dz/dr_body (3x3, rad/km): the angles' partials with respect to the observed body's position
/// (km, GCRS) at the geometry of m (see the header comment).
Matrix3d BodyPositionPartials(const AngleMeasurement& m);

}  // namespace lincov::models
