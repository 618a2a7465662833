// scenario_diff.cpp — which keys of two scenario texts change the physics
// (rubble/scenario.hpp: physics_differences), for `rubble run --resume`.
//
// A resumed run continues the recorded world, so every key that shaped it
// must be the same; only how the run is watched may change: the output
// and checkpoint cadence, renders, the analysis table, threads and the
// description. The comparison is of the TOML trees (numbers by value, so
// 10 and 10.0 are equal); a key present in one text only counts as a
// difference even if its value is the default, which errs on the side of
// refusing.
#include <toml++/toml.h>

#include <set>
#include <string>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/scenario.hpp"

namespace rubble {

namespace {

const std::set<std::string>& free_keys() {
  static const std::set<std::string> keys = {"scenario.description",
                                             "run.threads",
                                             "output.every_steps",
                                             "output.checkpoint_every_steps",
                                             "output.checkpoint_frames",
                                             "render",
                                             "analysis"};
  return keys;
}

bool same_value(const toml::node& a, const toml::node& b) {
  if ((a.is_integer() || a.is_floating_point()) && (b.is_integer() || b.is_floating_point())) {
    return a.value<double>() == b.value<double>();
  }
  if (a.type() != b.type()) return false;
  if (a.is_array()) {
    const toml::array& x = *a.as_array();
    const toml::array& y = *b.as_array();
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!same_value(x[i], y[i])) return false;
    }
    return true;
  }
  if (a.is_table()) return false;  // tables are compared key by key
  if (a.is_string()) return a.value<std::string>() == b.value<std::string>();
  if (a.is_boolean()) return a.value<bool>() == b.value<bool>();
  return false;  // dates and times are not scenario values
}

void diff(const toml::table& a, const toml::table& b, const std::string& prefix,
          std::vector<std::string>& out) {
  std::set<std::string> keys;
  for (const auto& [k, v] : a) keys.insert(std::string(k.str()));
  for (const auto& [k, v] : b) keys.insert(std::string(k.str()));
  for (const std::string& k : keys) {
    const std::string name = prefix.empty() ? k : prefix + "." + k;
    if (free_keys().count(name) > 0) continue;
    const toml::node* x = a.get(k);
    const toml::node* y = b.get(k);
    if (x != nullptr && y != nullptr && x->is_table() && y->is_table()) {
      diff(*x->as_table(), *y->as_table(), name, out);
    } else if (x == nullptr || y == nullptr || !same_value(*x, *y)) {
      out.push_back(name);
    }
  }
}

}  // namespace

std::vector<std::string> physics_differences(const std::string& recorded, const std::string& text) {
  toml::table a, b;
  try {
    a = toml::parse(std::string_view(recorded), std::string_view("recorded scenario"));
  } catch (const toml::parse_error& e) {
    throw Error(std::string("the record's scenario_text is not valid TOML: ") +
                std::string(e.description()));
  }
  try {
    b = toml::parse(std::string_view(text), std::string_view("scenario"));
  } catch (const toml::parse_error& e) {
    throw Error(std::string("scenario: ") + std::string(e.description()));
  }
  std::vector<std::string> out;
  diff(a, b, "", out);
  return out;
}

std::int64_t recorded_output_every_steps(const std::string& text) {
  try {
    const toml::table t =
        toml::parse(std::string_view(text), std::string_view("recorded scenario"));
    return t["output"]["every_steps"].value_or<std::int64_t>(OutputSpec{}.every_steps);
  } catch (const toml::parse_error&) {
    return OutputSpec{}.every_steps;
  }
}

}  // namespace rubble
