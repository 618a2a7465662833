// record_impact.cpp — the typed view of a record's extra.impact.* attributes:
// the one place that writes them (set_impact, for `rubble run`) and the one
// that reads them back (impact_of, for analysis, rendering and --resume).
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {

namespace {

// %.17g round-trips every double; the writer stores the text as a number.
std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// The number extra.<key> holds; false if absent.
bool number_of(const RecordMeta& meta, const std::string& key, double& out) {
  const auto it = meta.extra.find(key);
  if (it == meta.extra.end()) return false;
  try {
    std::size_t used = 0;
    out = std::stod(it->second, &used);
    if (used > 0) return true;
  } catch (const std::exception&) {
  }
  throw Error("record attribute extra." + key + " = '" + it->second + "': not a number");
}

}  // namespace

double ImpactRecord::angle() const {
  return std::atan2(direction[1], direction[0]);
}

void set_impact(RecordMeta& meta, const ImpactRecord& impact) {
  meta.extra["impact.target"] = std::to_string(impact.particle);
  meta.extra["impact.direction_x"] = exact(impact.direction[0]);
  meta.extra["impact.direction_y"] = exact(impact.direction[1]);
  meta.extra["impact.u_impact"] = exact(impact.u_impact);
  meta.extra["impact.speed"] = exact(impact.speed);
  meta.extra["impact.description"] = impact.description;
  meta.extra["impact.time"] = exact(impact.time);
}

bool impact_of(const RecordMeta& meta, ImpactRecord& out) {
  double v = 0;
  if (!number_of(meta, "impact.target", v)) return false;
  out = ImpactRecord{};
  out.particle = static_cast<int>(v);
  if (number_of(meta, "impact.direction_x", v)) out.direction[0] = v;
  if (number_of(meta, "impact.direction_y", v)) out.direction[1] = v;
  if (number_of(meta, "impact.speed", v)) out.speed = v;
  if (number_of(meta, "impact.u_impact", v)) out.u_impact = v;
  if (number_of(meta, "impact.time", v)) out.time = v;
  if (const auto it = meta.extra.find("impact.description"); it != meta.extra.end()) {
    out.description = it->second;
  }
  return true;
}

}  // namespace rubble
