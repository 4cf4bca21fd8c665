#include "lincov/lunar_return/oem_reference.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "lincov/config/config_error.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/reference_frames.h"
#include "reports/oem_reader.h"
#include "transition/imported_reference.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using transition::InterpolationMethod;

constexpr double kMeanEarthMoonDistanceKm = 384400.0;

[[noreturn]] void Fail(const std::string& file, int line, const std::string& keyword,
                       const std::string& detail) {
  throw ConfigError(fmt::format("{}:{}", file, line), keyword, detail);
}

int LineOf(const reports::OemSegment& seg, const std::string& keyword) {
  const auto it = seg.keyword_lines.find(keyword);
  return it != seg.keyword_lines.end() ? it->second : seg.keyword_lines.at("META_STOP");
}

}  // namespace

double MoonSphereOfInfluenceKm() {
  return kMeanEarthMoonDistanceKm * std::pow(c::kGmMoon / c::kGmEarth, 0.4);
}

OemReference ParseOemReference(const std::string& text, const std::string& file,
                               double entry_radius_km) {
  reports::Oem oem;
  try {
    oem = reports::ParseOemKvn(text);
  } catch (const reports::OemSyntaxError& e) {
    Fail(file, e.line(), e.keyword(), e.detail());
  }
  if (oem.segments.size() != 1) {
    Fail(file, oem.segments[1].keyword_lines.at("META_START"), "META_START",
         "expected one segment (the reference from TEI to entry), found a second");
  }
  const reports::OemSegment& seg = oem.segments.front();
  OemReference out;
  out.path = file;
  out.ref_frame = seg.ref_frame;
  out.time_system = seg.time_system;
  if (seg.center_name != "EARTH") {
    Fail(file, LineOf(seg, "CENTER_NAME"), "CENTER_NAME",
         fmt::format("expected EARTH (a geocentric lunar return), found '{}'", seg.center_name));
  }
  const std::optional<Matrix3d> to_gcrs = models::RotationToGcrs(seg.ref_frame);
  if (!to_gcrs) {
    Fail(file, LineOf(seg, "REF_FRAME"), "REF_FRAME",
         fmt::format("expected EME2000, ICRF or GCRF (the inertial frames converted), found '{}'",
                     seg.ref_frame));
  }
  if (seg.time_system != "UTC" && seg.time_system != "TT" && seg.time_system != "TDB") {
    Fail(file, LineOf(seg, "TIME_SYSTEM"), "TIME_SYSTEM",
         fmt::format("expected UTC, TT or TDB (the time systems converted), found '{}'",
                     seg.time_system));
  }
  if (seg.interpolation.empty()) {
    Fail(file, LineOf(seg, "META_STOP"), "INTERPOLATION",
         "expected INTERPOLATION = LAGRANGE or HERMITE with INTERPOLATION_DEGREE in the metadata "
         "(how to read between the states), found none");
  }
  if (seg.interpolation == "LAGRANGE") {
    out.method = InterpolationMethod::kLagrange;
  } else if (seg.interpolation == "HERMITE") {
    out.method = InterpolationMethod::kHermite;
  } else {
    Fail(file, LineOf(seg, "INTERPOLATION"), "INTERPOLATION",
         fmt::format("expected LAGRANGE or HERMITE, found '{}'", seg.interpolation));
  }
  if (!seg.interpolation_degree) {
    Fail(file, LineOf(seg, "META_STOP"), "INTERPOLATION_DEGREE",
         fmt::format("expected INTERPOLATION_DEGREE with INTERPOLATION = {}, found none",
                     seg.interpolation));
  }
  out.degree = *seg.interpolation_degree;
  const int n = static_cast<int>(seg.states.size());
  const int needed = transition::SamplesNeeded(out.method, out.degree);
  if (out.degree < 1 || needed > n) {
    Fail(file, LineOf(seg, "INTERPOLATION_DEGREE"), "INTERPOLATION_DEGREE",
         fmt::format("expected a degree from 1 the file's {} states support ({} needs {} states "
                     "at degree {}), found {}",
                     n, seg.interpolation, needed, out.degree, out.degree));
  }

  // Epochs: converted, strictly increasing, inside START_TIME..STOP_TIME.
  auto to_tdb = [&](const std::string& epoch, int line, const std::string& keyword) {
    const std::optional<double> t = models::CcsdsEpochToTdbSeconds(epoch, seg.time_system);
    if (!t) {
      Fail(file, line, keyword,
           fmt::format("expected a date in 1900..2100 (ERFA's ephemerides), found '{}'", epoch));
    }
    return *t;
  };
  const double start = to_tdb(seg.start_time, LineOf(seg, "START_TIME"), "START_TIME");
  const double stop = to_tdb(seg.stop_time, LineOf(seg, "STOP_TIME"), "STOP_TIME");
  for (const reports::OemEpochState& s : seg.states) {
    const double t = to_tdb(s.epoch, s.line, "ephemeris epoch");
    if (!out.times.empty() && !(t > out.times.back())) {
      Fail(file, s.line, "ephemeris epoch",
           fmt::format("expected epochs strictly increasing: after {} (line {}), found '{}'",
                       seg.states[out.times.size() - 1].epoch,
                       seg.states[out.times.size() - 1].line, s.epoch));
    }
    if (t < start || t > stop) {
      Fail(file, s.line, "ephemeris epoch",
           fmt::format("expected an epoch within START_TIME {} .. STOP_TIME {}, found '{}'",
                       seg.start_time, seg.stop_time, s.epoch));
    }
    out.times.push_back(t);
    Vector6d x;
    x << s.x, s.y, s.z, s.vx, s.vy, s.vz;
    out.states.push_back(models::RotateState(*to_gcrs, x));
  }

  // The span: from TEI (near the Moon) to entry.
  const double moon_km =
      (out.states.front().head<3>() - models::MoonStateErfa(out.times.front()).r).norm();
  if (moon_km > MoonSphereOfInfluenceKm()) {
    Fail(file, seg.states.front().line, "ephemeris data line",
         fmt::format("expected the first state at TEI, within the Moon's sphere of influence "
                     "({:.0f} km), found it {:.0f} km from the Moon",
                     MoonSphereOfInfluenceKm(), moon_km));
  }
  const std::optional<double> entry = transition::FindEntry(out.Interpolator(), entry_radius_km);
  if (!entry) {
    const Vector6d& last = out.states.back();
    Fail(file, seg.states.back().line, "ephemeris data line",
         fmt::format("expected states down to entry (an inbound state at or below the entry "
                     "radius {:.0f} km), found the last state {:.3f} km from the Earth's centre",
                     entry_radius_km, last.head<3>().norm()));
  }
  out.entry_time = *entry;
  return out;
}

OemReference LoadOemReference(const std::string& path, double entry_radius_km) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", "expected a readable OEM file, found none (cannot open)");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseOemReference(text.str(), path, entry_radius_km);
}

}  // namespace lincov
