// sweep.cpp — sweep files: parsing, deterministic case expansion with stable
// ids, shared formations, validation of every case (rubble/sweep.hpp), and
// the ensemble statistics of the summary.
#include "rubble/sweep.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "rubble/error.hpp"
#include "rubble/overrides.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/scenario.hpp"
#include "scenario/overrides.hpp"

namespace rubble {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail_at(const std::string& path, const toml::node* n, const std::string& what) {
  std::string where = path;
  if (n && n->source().begin.line > 0) where += ":" + std::to_string(n->source().begin.line);
  throw Error(where + ": " + what);
}

std::string read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(path + ": cannot open " + what + " (" +
                (fs::exists(path) ? "not readable" : "no such file") + ")");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// [set] as dotted keys: nested tables are flattened, arrays are values.
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else {
      out.push_back(key + "=" + detail::canonical_text(v));
    }
  }
}

// Values of a range: {from, to, step} (inclusive, integers when all three
// are) or {from, to, count [, log]} (count points, log-spaced when log).
std::vector<std::string> range_values(const toml::table& r, const std::string& path,
                                      const std::string& key) {
  auto num = [&](const char* k) -> std::optional<double> {
    const toml::node* n = r.get(k);
    if (!n) return std::nullopt;
    if (!(n->is_integer() || n->is_floating_point())) {
      fail_at(path, n, "[[axis]] " + key + ": range." + k + " must be a number");
    }
    return *n->value<double>();
  };
  for (const auto& [k, v] : r) {
    const std::string s(k.str());
    if (s != "from" && s != "to" && s != "step" && s != "count" && s != "log") {
      fail_at(path, &v,
              "[[axis]] " + key + ": range." + s + ": unknown key (from, to, step, count, log)");
    }
  }
  const auto from = num("from"), to = num("to"), step = num("step"), count = num("count");
  const bool log = r.get("log") && r.get("log")->value<bool>().value_or(false);
  if (!from || !to || step.has_value() == count.has_value()) {
    fail_at(path, &r,
            "[[axis]] " + key + ": range needs from, to and exactly one of step or count");
  }
  std::vector<std::string> out;
  if (step) {
    if (!(*step > 0) || *to < *from) {
      fail_at(path, &r, "[[axis]] " + key + ": range needs step > 0 and to >= from");
    }
    const bool ints =
        r.get("from")->is_integer() && r.get("to")->is_integer() && r.get("step")->is_integer();
    const double n = std::floor((*to - *from) / *step + 1e-9);
    if (n > 100000) fail_at(path, &r, "[[axis]] " + key + ": more than 100000 values");
    for (int k = 0; k <= static_cast<int>(n); ++k) {
      const double v = *from + k * *step;
      out.push_back(ints ? std::to_string(static_cast<std::int64_t>(std::llround(v)))
                         : canonical_value(std::to_string(v)));
    }
  } else {
    const double c = *count;
    if (c < 1 || c != std::floor(c) || c > 100000) {
      fail_at(path, &r, "[[axis]] " + key + ": range.count must be an integer in [1, 100000]");
    }
    if (log && !(*from > 0 && *to > 0)) {
      fail_at(path, &r, "[[axis]] " + key + ": a log range needs from > 0 and to > 0");
    }
    const int n = static_cast<int>(c);
    for (int k = 0; k < n; ++k) {
      const double f = n == 1 ? 0.0 : static_cast<double>(k) / (n - 1);
      double v = log ? *from * std::pow(*to / *from, f) : *from + f * (*to - *from);
      // 12 significant digits: 10^(1/3 * 3) reads 1000, not 999.9999999999998.
      char b[40];
      std::snprintf(b, sizeof b, "%.12g", v);
      v = std::strtod(b, nullptr);
      toml::table t;
      t.insert("v", v);
      out.push_back(detail::canonical_text(*t.get("v")));
    }
  }
  return out;
}

SweepAxis read_axis(const toml::table& t, const std::string& path) {
  SweepAxis a;
  const toml::node* key = t.get("key");
  if (!key || !key->is_string())
    fail_at(path, &t, "[[axis]] key: required, a string such as \"impact.u_impact\"");
  a.key = *key->value<std::string>();
  try {
    parse_override(a.key + "=0");
  } catch (const Error&) {
    fail_at(path, key, "[[axis]] key = \"" + a.key + "\": not a key path table.key");
  }
  for (const auto& [k, v] : t) {
    const std::string s(k.str());
    if (s != "key" && s != "values" && s != "range" && s != "ensemble") {
      fail_at(path, &v,
              "[[axis]] " + a.key + ": " + s + ": unknown key (key, values, range, ensemble)");
    }
  }
  const toml::node* values = t.get("values");
  const toml::node* range = t.get("range");
  if ((values != nullptr) == (range != nullptr)) {
    fail_at(path, &t, "[[axis]] " + a.key + ": give exactly one of values or range");
  }
  if (values) {
    const toml::array* arr = values->as_array();
    if (!arr) fail_at(path, values, "[[axis]] " + a.key + ": values must be an array");
    for (const toml::node& e : *arr) a.values.push_back(detail::canonical_text(e));
  } else {
    const toml::table* r = range->as_table();
    if (!r)
      fail_at(path, range,
              "[[axis]] " + a.key + ": range must be a table {from, to, step | count}");
    a.values = range_values(*r, path, a.key);
  }
  if (a.values.empty())
    fail_at(path, values ? values : range, "[[axis]] " + a.key + ": empty axis (no values)");
  std::set<std::string> seen;
  for (const std::string& v : a.values) {
    if (!seen.insert(v).second) {
      fail_at(path, values ? values : range,
              "[[axis]] " + a.key + ": value " + v + " appears twice");
    }
  }
  a.numeric = true;
  for (const std::string& v : a.values) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || v[0] == '"' || v[0] == '[' || v[0] == '{' || *end != '\0') {
      a.numeric = false;
      break;
    }
    a.numbers.push_back(d);
  }
  if (!a.numeric) a.numbers.clear();
  a.ensemble = a.key == "scenario.seed";
  if (const toml::node* e = t.get("ensemble")) {
    if (!e->is_boolean())
      fail_at(path, e, "[[axis]] " + a.key + ": ensemble must be true or false");
    a.ensemble = *e->value<bool>();
  }
  return a;
}

// The text of the keys a formation reads, from a case's tables (the base
// scenario's with the case's overrides applied).
std::string formation_key(const toml::table& root) {
  std::string key;
  if (const toml::table* s = root.get_as<toml::table>("scenario")) {
    if (const toml::node* seed = s->get("seed")) key += "seed=" + detail::canonical_text(*seed);
  }
  for (const char* t : {"particles", "material", "effects", "formation"}) {
    if (const toml::node* n = root.get(t)) {
      key += std::string("\n") + t + "=" + detail::canonical_text(*n);
    }
  }
  return key;
}

}  // namespace

std::string stable_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

const std::vector<std::string>& analyze_metric_keys() {
  return summary_number_keys();
}

Sweep parse_sweep(const std::string& text, const std::string& path, bool validate_cases) {
  Sweep sw;
  sw.path = path;
  sw.text = text;
  toml::table root = detail::parse_toml(text, path);
  for (const auto& [k, v] : root) {
    const std::string s(k.str());
    if (s != "sweep" && s != "set" && s != "axis") {
      fail_at(path, &v, "[" + s + "]: unknown table (sweep, set, axis; see scenarios/README.md)");
    }
  }
  const toml::table* head = root.get_as<toml::table>("sweep");
  if (!head) throw Error(path + ": missing table [sweep]");
  for (const auto& [k, v] : *head) {
    const std::string s(k.str());
    if (s != "name" && s != "description" && s != "scenario" && s != "metrics" && s != "threads") {
      fail_at(path, &v, "[sweep] " + s + ": unknown key (see scenarios/README.md)");
    }
  }
  auto str = [&](const char* k, const std::string& fallback) {
    const toml::node* n = head->get(k);
    if (!n) return fallback;
    if (!n->is_string()) fail_at(path, n, std::string("[sweep] ") + k + ": must be a string");
    return std::string(*n->value<std::string>());
  };
  sw.name = str("name", fs::path(path).stem().string());
  if (sw.name.empty() || sw.name.find('/') != std::string::npos) {
    fail_at(path, head->get("name"), "[sweep] name: must be a non-empty name without '/'");
  }
  sw.description = str("description", "");
  const std::string scenario = str("scenario", "");
  if (scenario.empty()) fail_at(path, head, "[sweep] scenario: required (the base scenario file)");
  const fs::path sp = fs::path(scenario).is_absolute() ? fs::path(scenario)
                                                       : fs::path(path).parent_path() / scenario;
  if (!fs::is_regular_file(sp)) {
    fail_at(path, head->get("scenario"), "[sweep] scenario: file not found: " + sp.string());
  }
  sw.scenario = fs::absolute(sp).lexically_normal().string();
  sw.scenario_text = read_file(sw.scenario, "scenario file");
  if (const toml::node* n = head->get("threads")) {
    if (!n->is_integer() || *n->value<std::int64_t>() < 1 || *n->value<std::int64_t>() > 256) {
      fail_at(path, n, "[sweep] threads: must be an integer in [1, 256]");
    }
    sw.threads = static_cast<int>(*n->value<std::int64_t>());
  }
  const toml::node* metrics = head->get("metrics");
  if (!metrics || !metrics->is_array() || metrics->as_array()->empty()) {
    fail_at(path, metrics ? metrics : head,
            "[sweep] metrics: required, a non-empty array of `rubble analyze --json` keys");
  }
  const auto& known = analyze_metric_keys();
  for (const toml::node& m : *metrics->as_array()) {
    if (!m.is_string()) fail_at(path, metrics, "[sweep] metrics: must be an array of strings");
    const std::string s(*m.value<std::string>());
    if (std::find(known.begin(), known.end(), s) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail_at(path, metrics,
              "[sweep] metrics: \"" + s + "\" is not a numeric key of `rubble analyze --json` (" +
                  list + ")");
    }
    sw.metrics.push_back(s);
  }
  if (const toml::node* set = root.get("set")) {
    if (!set->is_table()) fail_at(path, set, "[set] must be a table of scenario keys");
    flatten(*set->as_table(), "", sw.fixed);
    std::sort(sw.fixed.begin(), sw.fixed.end());
  }
  if (const toml::node* axes = root.get("axis")) {
    const toml::array* arr = axes->as_array();
    if (!arr || !arr->is_array_of_tables())
      fail_at(path, axes, "[[axis]] must be an array of tables");
    std::set<std::string> keys;
    for (const toml::node& e : *arr) {
      SweepAxis a = read_axis(*e.as_table(), path);
      if (!keys.insert(a.key).second)
        fail_at(path, &e, "[[axis]] " + a.key + ": a second axis over the same key");
      for (const std::string& f : sw.fixed) {
        if (f.rfind(a.key + "=", 0) == 0)
          fail_at(path, &e, "[[axis]] " + a.key + ": also set in [set]");
      }
      sw.axes.push_back(std::move(a));
    }
  }

  // The cases: the cartesian product, first axis outermost.
  std::size_t total = 1;
  for (const SweepAxis& a : sw.axes) {
    total *= a.values.size();
    if (total > 1000000) throw Error(path + ": more than 1000000 cases");
  }
  std::set<std::string> ids;
  std::map<std::string, int> formation_of_key;
  // The base scenario's tables, parsed once and copied per case.
  toml::table base;
  try {
    base = toml::parse(sw.scenario_text, sw.scenario);
  } catch (const toml::parse_error& e) {
    throw Error(sw.scenario + ":" + std::to_string(e.source().begin.line) +
                ": malformed TOML: " + std::string(e.description()));
  }
  for (std::size_t c = 0; c < total; ++c) {
    SweepCase sc;
    sc.index = static_cast<int>(c);
    std::size_t rest = c;
    sc.at.assign(sw.axes.size(), 0);
    for (std::size_t a = sw.axes.size(); a-- > 0;) {
      sc.at[a] = static_cast<int>(rest % sw.axes[a].values.size());
      rest /= sw.axes[a].values.size();
    }
    for (std::size_t a = 0; a < sw.axes.size(); ++a) {
      sc.axis_overrides.push_back(sw.axes[a].key + "=" +
                                  sw.axes[a].values[static_cast<std::size_t>(sc.at[a])]);
    }
    // The id hashes the axis overrides sorted: it does not depend on the
    // axes' order in the file nor on the other values of an axis.
    std::vector<std::string> sorted = sc.axis_overrides;
    std::sort(sorted.begin(), sorted.end());
    std::string joined;
    for (const auto& s : sorted) joined += s + "\n";
    sc.id = std::string("c").append(stable_hash(joined), 0, 12);
    if (!ids.insert(sc.id).second) throw Error(path + ": two cases hash to the id " + sc.id);
    sc.overrides = sw.fixed;
    sc.overrides.insert(sc.overrides.end(), sc.axis_overrides.begin(), sc.axis_overrides.end());

    // Validate now, before anything runs (a worker process, handed one
    // task of a validated sweep, skips it).
    if (validate_cases) {
      try {
        parse_scenario(sw.scenario_text, sw.scenario, sc.overrides);
      } catch (const Error& e) {
        std::string which;
        for (const auto& s : sc.axis_overrides) which += (which.empty() ? "" : ", ") + s;
        throw Error(path + ": case " + std::to_string(c) +
                    (which.empty() ? "" : " (" + which + ")") + ": " + e.what());
      }
    }
    toml::table tables = base;
    detail::apply_overrides(tables, sc.overrides);
    if (!tables["particles"]["distribution"].value_or(std::string()).empty()) {
      const std::string key = formation_key(tables);
      auto it = formation_of_key.find(key);
      if (it == formation_of_key.end()) {
        SweepFormation f;
        f.id = std::string("f").append(stable_hash(key), 0, 12);
        f.overrides = sc.overrides;
        it = formation_of_key.emplace(key, static_cast<int>(sw.formations.size())).first;
        sw.formations.push_back(f);
      }
      sc.formation = sw.formations[static_cast<std::size_t>(it->second)].id;
      sw.formations[static_cast<std::size_t>(it->second)].cases.push_back(sc.index);
    }
    sw.cases.push_back(std::move(sc));
  }
  std::string fp = sw.scenario + "\n" + sw.scenario_text + "\n";
  for (const SweepCase& c : sw.cases) {
    fp += c.id;
    for (const auto& o : c.overrides) fp += "\n" + o;
    fp += "\n";
  }
  sw.fingerprint = stable_hash(fp);
  return sw;
}

Sweep load_sweep(const std::string& path, bool validate_cases) {
  return parse_sweep(read_file(path, "sweep file"), path, validate_cases);
}

// ------------------------------------------------------------ statistics

namespace {

// Regularized incomplete beta I_x(a, b) by its continued fraction (Lentz),
// Numerical Recipes 3rd ed., sec. 6.4.
double beta_cf(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m < 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1 + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1 + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return h;
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double lbt =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log(1 - x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(lbt) * beta_cf(a, b, x) / a;
  return 1 - std::exp(lbt) * beta_cf(b, a, 1 - x) / b;
}

// P(T <= t) for Student's t with df degrees of freedom.
double student_t_cdf(double t, double df) {
  const double x = df / (df + t * t);
  const double tail = 0.5 * incomplete_beta(df / 2, 0.5, x);
  return t >= 0 ? 1 - tail : tail;
}

}  // namespace

double student_t_quantile(double p, int df) {
  if (!(p > 0 && p < 1) || df < 1) throw Error("student_t_quantile: need p in (0, 1), df >= 1");
  if (p < 0.5) return -student_t_quantile(1 - p, df);
  // Bisection on the monotone CDF: 200 halvings reach the double's precision.
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, df) < p) hi *= 2;
  for (int k = 0; k < 200 && hi - lo > 1e-14 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

EnsembleStats ensemble_stats(const std::vector<double>& values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EnsembleStats s;
  double sum = 0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  }
  if (s.n == 0) return {0, nan, nan, nan, nan};
  s.mean = sum / s.n;
  if (s.n < 2) {
    s.sd = s.ci_lo = s.ci_hi = nan;
    return s;
  }
  double ss = 0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(ss / (s.n - 1));
  const double half =
      student_t_quantile(0.975, s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  s.ci_lo = s.mean - half;
  s.ci_hi = s.mean + half;
  return s;
}

}  // namespace rubble
