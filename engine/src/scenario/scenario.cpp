// scenario.cpp — TOML scenario parsing and validation (see rubble/scenario.hpp
// and scenarios/README.md). Every refusal names the file, line, table, key
// and reason.
#include "rubble/scenario.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <thread>

#include "rubble/error.hpp"
#include "rubble/layer_table.hpp"
#include "scenario/overrides.hpp"

namespace rubble {

namespace {

namespace fs = std::filesystem;

std::string fmt_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Reads one TOML table, remembering which keys were used so that unknown
// keys can be refused by finish().
class Section {
 public:
  Section(const toml::table* table, std::string name, const std::string& file)
      : table_(table), name_(std::move(name)), file_(file) {}

  bool present() const { return table_ != nullptr; }
  bool has(const std::string& key) const { return table_ && table_->contains(key); }

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    int line = 0;
    if (table_) {
      if (const toml::node* n = table_->get(key)) {
        line = static_cast<int>(n->source().begin.line);
      } else {
        line = static_cast<int>(table_->source().begin.line);
      }
    }
    std::string where = file_;
    if (line > 0) where += ":" + std::to_string(line);
    throw Error(where + ": [" + name_ + "] " + key + ": " + reason);
  }

  std::optional<double> opt_number(const std::string& key) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) fail(key, "must be a finite number");
      return *v;
    }
    fail(key, "must be a number, not " + type_name(*n));
  }

  double number(const std::string& key, double fallback, double lo, double hi,
                const char* range_text) {
    const std::optional<double> v = opt_number(key);
    if (!v) return fallback;
    if (*v < lo || *v > hi) {
      // A one-sided text ("> 0 (s)") still names the upper limit it hit.
      const std::string text = range_text;
      const bool both = text.find(',') != std::string::npos;
      fail(key, "= " + fmt_number(*v) + ": must be " + text +
                    (!both && *v > hi ? " and <= " + fmt_number(hi) : ""));
    }
    return *v;
  }

  // Strictly positive number.
  double positive(const std::string& key, double fallback) {
    const std::optional<double> v = opt_number(key);
    if (!v) return fallback;
    if (!(*v > 0)) fail(key, "= " + fmt_number(*v) + ": must be > 0");
    return *v;
  }

  int integer(const std::string& key, int fallback, int lo, int hi) {
    const toml::node* n = take(key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(key, "must be an integer, not " + type_name(*n));
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) {
      fail(key, "= " + std::to_string(v) + ": must be in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
    }
    return static_cast<int>(v);
  }

  bool boolean(const std::string& key, bool fallback) {
    const toml::node* n = take(key);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(key, "must be true or false, not " + type_name(*n));
    return *n->value<bool>();
  }

  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = take(key);
    if (!n) return fallback;
    if (!n->is_string()) fail(key, "must be a string, not " + type_name(*n));
    std::string v = *n->value<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
      fail(key, "= \"" + v + "\": must be one of " + list);
    }
    return v;
  }

  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              std::size_t min_len = 0, std::size_t max_len = 1 << 20) {
    const toml::node* n = take(key);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of numbers, not " + type_name(*n));
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const auto v = e.value<double>();
      if (!v || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*v)) {
        fail(key, "must be an array of finite numbers");
      }
      out.push_back(*v);
    }
    if (out.size() < min_len || out.size() > max_len) {
      fail(key, min_len == max_len ? "must have " + std::to_string(min_len) + " entries"
                                   : "must have " + std::to_string(min_len) + " to " +
                                         std::to_string(max_len) + " entries");
    }
    return out;
  }

  std::vector<std::string> strings(const std::string& key,
                                   const std::vector<std::string>& fallback) {
    const toml::node* n = take(key);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of strings, not " + type_name(*n));
    std::vector<std::string> out;
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(key, "must be an array of strings");
      out.push_back(*e.value<std::string>());
    }
    return out;
  }

  // Refuses every key that was not read.
  void finish() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string key(k.str());
      if (!used_.count(key)) fail(key, "unknown key (see scenarios/README.md)");
    }
  }

 private:
  const toml::node* take(const std::string& key) {
    used_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a number";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::table:
        return "a table";
      default:
        return "a date/time";
    }
  }

  const toml::table* table_;
  std::string name_;
  const std::string& file_;
  std::set<std::string> used_;
};

// Names that become file names in the output folder ([scenario] name is
// also the default folder out/<name>): letters, digits, '_', '-' and '.',
// not starting with '.', so that no name leaves the folder or hides.
void check_file_name(const Section& s, const std::string& key, const std::string& v) {
  const bool ok_chars = std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  if (v.empty() || v.size() > 100 || v.front() == '.' || !ok_chars) {
    std::string shown = v.size() > 40 ? v.substr(0, 40) + "..." : v;
    s.fail(key, "= \"" + shown +
                    "\": a name must be 1-100 letters, digits, '_', '-' or '.', "
                    "not starting with '.' (it names files in the output folder)");
  }
}

const toml::table* sub_table(const toml::table& root, const std::string& name,
                             const std::string& file) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table()) {
    throw Error(file + ":" + std::to_string(n->source().begin.line) + ": [" + name +
                "] must be a table");
  }
  return n->as_table();
}

void read_material(Section s, Material& m) {
  m.youngs_modulus = s.positive("youngs_modulus", m.youngs_modulus);
  m.poisson_ratio = s.number("poisson_ratio", m.poisson_ratio, 0.0, 0.4999, "in [0, 0.4999]");
  m.friction = s.number("friction", m.friction, 0.0, 1e3, "in [0, 1000]");
  if (s.has("restitution") && (s.has("restitution_n") || s.has("restitution_s"))) {
    s.fail("restitution", "give either restitution or restitution_n/_s, not both");
  }
  const double both = s.number("restitution", m.restitution_n, 1e-9, 1.0, "in (0, 1]");
  m.restitution_n = s.number("restitution_n", both, 1e-9, 1.0, "in (0, 1]");
  m.restitution_s = s.number("restitution_s", both, 1e-9, 1.0, "in (0, 1]");
  m.shape_beta = s.number("shape_beta", m.shape_beta, 0.0, 10.0, "in [0, 10]");
  m.density = s.positive("density", m.density);
  s.finish();
}

void read_effects(Section s, Effects& e) {
  const std::string g = s.string("gravity",
                                 e.gravity == GravityMode::kSelf      ? "self"
                                 : e.gravity == GravityMode::kUniform ? "uniform"
                                                                      : "none",
                                 {"self", "uniform", "none"});
  e.gravity = g == "self"      ? GravityMode::kSelf
              : g == "uniform" ? GravityMode::kUniform
                               : GravityMode::kNone;
  const std::string method =
      s.string("gravity_method", e.gravity_method == GravityMethod::kTree ? "tree" : "direct",
               {"tree", "direct"});
  e.gravity_method = method == "tree" ? GravityMethod::kTree : GravityMethod::kDirect;
  e.tree_theta = s.number("theta", e.tree_theta, 0.01, 1.5, "in [0.01, 1.5]");
  e.gravity_every = s.integer("gravity_every", e.gravity_every, 1, 100000);
  e.gravity_sliced = s.boolean("gravity_sliced", e.gravity_sliced);
  const std::vector<double> ug =
      s.numbers("uniform_g", {e.uniform_gravity[0], e.uniform_gravity[1]}, 2, 2);
  e.uniform_gravity[0] = ug[0];
  e.uniform_gravity[1] = ug[1];
  if (e.gravity != GravityMode::kUniform && s.has("uniform_g")) {
    s.fail("uniform_g", "only meaningful with gravity = \"uniform\"");
  }
  e.contacts = s.boolean("contacts", e.contacts);
  e.friction = s.boolean("friction", e.friction);
  e.rolling = s.boolean("rolling", e.rolling);
  e.viscous_damping = s.number("viscous_damping", e.viscous_damping, 0.0, 1e6, "in [0, 1e6] (1/s)");
  e.track_failures = s.boolean("track_failures", e.track_failures);
  s.finish();
}

}  // namespace

namespace {

Scenario parse_tables(const std::string& text, const std::string& path,
                      const std::vector<std::string>& overrides) {
  Scenario sc;
  sc.path = path;
  sc.text = text;
  sc.overrides = overrides;
  toml::table root = detail::parse_toml(text, path);
  // --set table.key=value: on the tables, so that the checks below see an
  // overridden key exactly as if the file said it (rubble/overrides.hpp).
  detail::apply_overrides(root, overrides);
  const fs::path base = fs::path(path).parent_path();

  {
    Section s(sub_table(root, "scenario", path), "scenario", path);
    const bool named = s.has("name");
    sc.name = s.string("name", fs::path(path).stem().string());
    if (named) check_file_name(s, "name", sc.name);
    if (sc.name.empty() || sc.name == "." || sc.name == ".." ||
        sc.name.find('/') != std::string::npos) {
      s.fail("name", "must be a non-empty name without '/'");
    }
    sc.description = s.string("description", "");
    sc.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, 2147483647));
    s.finish();
  }
  {
    Section s(sub_table(root, "particles", path), "particles", path);
    if (!s.present()) throw Error(path + ": missing table [particles]");
    ParticleSpec& p = sc.particles;
    const std::string agg = s.string("aggregate", "");
    p.distribution = s.string("distribution", "", {"bidisperse", "powerlaw"});
    if (agg.empty() == p.distribution.empty()) {
      s.fail(agg.empty() ? "distribution" : "aggregate",
             "give exactly one of aggregate (a formed .h5 file) or distribution");
    }
    if (!agg.empty()) {
      const fs::path f = fs::path(agg).is_absolute() ? fs::path(agg) : base / agg;
      // The error_code forms: a path the system refuses (a name over 255
      // characters) is a bad value, not an exception (fuzz finding
      // fuzz/findings/scenario-aggregate-name-too-long.toml).
      std::error_code ec;
      const bool found = fs::exists(f, ec);
      if (ec) s.fail("aggregate", "cannot use this path: " + ec.message());
      if (!found) s.fail("aggregate", "file not found: " + f.string());
      const fs::path abs = fs::absolute(f, ec);
      if (ec) s.fail("aggregate", "cannot use this path: " + ec.message());
      p.aggregate = abs.lexically_normal().string();
    }
    p.count = s.integer("count", p.distribution.empty() ? 0 : 500, 0, 10000000);
    p.diameters = s.numbers("diameters", p.diameters, 1, 8);
    for (double d : p.diameters) {
      if (!(d > 0)) s.fail("diameters", "every diameter must be > 0 (m)");
    }
    p.d_min = s.positive("d_min", p.d_min);
    p.d_max = s.positive("d_max", p.d_max);
    if (p.d_max < p.d_min) s.fail("d_max", "must be >= d_min");
    p.exponent = s.number("exponent", p.exponent, 0.1, 10, "in [0.1, 10]");
    p.total_mass = s.number("total_mass", 0.0, 0.0, 1e30, ">= 0 (kg)");
    p.boulders = s.numbers("boulders", {}, 0, 16);
    for (double d : p.boulders) {
      if (!(d > 0)) s.fail("boulders", "every boulder diameter must be > 0 (m)");
    }
    if (!p.distribution.empty() && p.count < 8 && p.total_mass == 0) {
      s.fail("count", "need at least 8 particles to form an aggregate");
    }
    s.finish();
  }
  sc.material_given = sub_table(root, "material", path) != nullptr;
  read_material(Section(sub_table(root, "material", path), "material", path), sc.material);
  {
    // Per-kind defaults: a formation collapses under self-gravity with drag;
    // an impact run has self-gravity, friction and rolling and no drag.
    read_effects(Section(sub_table(root, "effects", path), "effects", path), sc.effects);
  }
  {
    Section s(sub_table(root, "formation", path), "formation", path);
    FormationSpec& f = sc.formation;
    f.nucleus = s.integer("nucleus", f.nucleus, 0, 64);
    f.nucleus_diameter = s.number("nucleus_diameter", f.nucleus_diameter, 0, 1e6, ">= 0 (m)");
    f.annulus_inner = s.number("annulus_inner", f.annulus_inner, 0, 1e9, ">= 0 (m)");
    f.initial_fill = s.number("initial_fill", f.initial_fill, 0.01, 0.6, "in [0.01, 0.6]");
    f.viscous_damping = s.number("viscous_damping", f.viscous_damping, 0, 1e6, "in [0, 1e6] (1/s)");
    f.viscous_damping_t_ff = s.number("viscous_damping_t_ff", f.viscous_damping_t_ff, 1e-3, 1e3,
                                      "in [1e-3, 1e3] (1/t_ff)");
    if (s.has("viscous_damping") && s.has("viscous_damping_t_ff")) {
      s.fail("viscous_damping_t_ff",
             "give viscous_damping (1/s) or viscous_damping_t_ff, not both");
    }
    f.soft_modulus_factor =
        s.number("soft_modulus_factor", f.soft_modulus_factor, 1e-8, 1.0, "in [1e-8, 1]");
    f.steps_per_collision =
        s.number("steps_per_collision", f.steps_per_collision, 5, 10000, "in [5, 10000]");
    f.ke_threshold = s.number("ke_threshold", f.ke_threshold, 1e-15, 1.0, "in [1e-15, 1]");
    f.stable_steps = s.integer("stable_steps", f.stable_steps, 1, 100000000);
    f.network_tolerance =
        s.number("network_tolerance", f.network_tolerance, 0.0, 0.1, "in [0, 0.1]");
    f.settle_rattlers = s.boolean("settle_rattlers", f.settle_rattlers);
    f.max_time = s.number("max_time", f.max_time, 0, 1e15, ">= 0 (s)");
    f.collapse_friction =
        s.number("collapse_friction", sc.material.friction, 0, 1000, "in [0, 1000]");
    f.collapse_shape_beta =
        s.number("collapse_shape_beta", sc.material.shape_beta, 0, 10, "in [0, 10]");
    f.relax_shape_beta = s.number("relax_shape_beta", f.collapse_shape_beta, 0, 10, "in [0, 10]");
    s.finish();
  }
  {
    Section s(sub_table(root, "impact", path), "impact", path);
    ImpactSpec& im = sc.impact;
    im.enabled = s.present();
    im.target = s.string("target", im.target, {"id", "surface", "boulder", "interior"});
    im.id = s.has("id") ? s.integer("id", -1, 0, 100000000) : -1;
    im.polar_angle_deg = s.number("polar_angle_deg", 0, -360, 360, "in [-360, 360]");
    im.boulder_diameter = s.number("boulder_diameter", 0, 0, 1e6, ">= 0 (m)");
    const std::vector<double> pt = s.numbers("point", {0, 0}, 2, 2);
    im.point[0] = pt[0];
    im.point[1] = pt[1];
    im.on_chain = s.boolean("on_chain", false);
    im.diameter = s.number("diameter", 0, 0, 1e6, ">= 0 (m)");
    im.mass_over_mean = s.number("mass_over_mean", 0, 0, 1e9, ">= 0 (mean particle masses)");
    if (im.diameter > 0 && im.mass_over_mean > 0) {
      s.fail("mass_over_mean", "give diameter or mass_over_mean, not both");
    }
    im.min_contacts = s.integer("min_contacts", im.min_contacts, 0, 64);
    im.direction = s.string("direction", im.direction, {"center", "angle", "chain"});
    im.angle_deg = s.number("angle_deg", 0, -360, 360, "in [-360, 360]");
    const std::optional<double> u = s.opt_number("u_impact");
    const std::optional<double> v = s.opt_number("speed");
    if (im.enabled && u.has_value() == v.has_value()) {
      s.fail("u_impact", "give exactly one of u_impact (v0 units) or speed (m/s)");
    }
    if (u && !(*u > 0)) s.fail("u_impact", "must be > 0");
    if (v && !(*v > 0)) s.fail("speed", "must be > 0 (m/s)");
    im.u_impact = u.value_or(0);
    im.speed = v.value_or(0);
    if (im.enabled && im.target == "id" && im.id < 0) s.fail("id", "required with target = \"id\"");
    if (im.enabled && im.target == "boulder" && im.boulder_diameter <= 0) {
      s.fail("boulder_diameter", "required with target = \"boulder\"");
    }
    s.finish();
  }
  {
    Section s(sub_table(root, "run", path), "run", path);
    RunSpec& r = sc.run;
    const std::optional<double> dt0 = s.opt_number("duration_t0");
    const std::optional<double> ds = s.opt_number("duration_s");
    if (dt0 && ds) s.fail("duration_t0", "give either duration_t0 or duration_s, not both");
    if (dt0 && !(*dt0 > 0)) s.fail("duration_t0", "must be > 0");
    if (ds && !(*ds > 0)) s.fail("duration_s", "must be > 0 (s)");
    r.duration_t0 = dt0.value_or(0);
    r.duration_s = ds.value_or(0);
    const int dt_keys = s.has("dt_t0") + s.has("dt_s") + s.has("dt_hertz_fraction");
    if (dt_keys > 1) s.fail("dt_t0", "give at most one of dt_t0, dt_s, dt_hertz_fraction");
    r.dt_t0 = s.number("dt_t0", 0, 0, 1, "in (0, 1]");
    r.dt_s = s.number("dt_s", 0, 0, 1e6, "> 0 (s)");
    r.dt_hertz_fraction = s.number("dt_hertz_fraction", 0, 0, 1, "in (0, 1]");
    if (s.has("dt_t0") && r.dt_t0 <= 0) s.fail("dt_t0", "must be > 0");
    if (s.has("dt_s") && r.dt_s <= 0) s.fail("dt_s", "must be > 0 (s)");
    if (s.has("dt_hertz_fraction") && r.dt_hertz_fraction <= 0) {
      s.fail("dt_hertz_fraction", "must be > 0");
    }
    r.threads = s.integer("threads", 0, 0, 256);
    s.finish();
  }
  {
    Section s(sub_table(root, "output", path), "output", path);
    OutputSpec& o = sc.output;
    o.every_steps = s.integer("every_steps", o.every_steps, 1, 100000000);
    o.checkpoint_every_steps = s.integer("checkpoint_every_steps", 0, 0, 2000000000);
    const std::vector<double> ck = s.numbers("checkpoint_frames", {});
    if (ck.size() > 100000) s.fail("checkpoint_frames", "lists more than 100000 frames");
    for (double k : ck) {
      if (!(k >= 0 && k <= 1e9 && k == std::floor(k))) {
        s.fail("checkpoint_frames",
               "= " + fmt_number(k) + ": frame indices are integers in [0, 1e9]");
      }
      o.checkpoint_frames.push_back(static_cast<std::int64_t>(k));
    }
    const std::vector<std::string> fields =
        s.strings("fields", {"contacts", "stress", "coordination"});
    o.contacts = o.stress = o.coordination = false;
    for (const std::string& f : fields) {
      if (f == "contacts") {
        o.contacts = true;
      } else if (f == "stress") {
        o.stress = true;
      } else if (f == "coordination") {
        o.coordination = true;
      } else {
        s.fail("fields", "unknown field \"" + f + "\" (contacts, stress, coordination)");
      }
    }
    s.finish();
  }
  {
    Section s(sub_table(root, "analysis", path), "analysis", path);
    AnalysisSpec& a = sc.analysis;
    a.alpha = s.number("alpha", a.alpha, 1e-9, 1.0, "in (0, 1]");
    a.chain_fraction = s.number("chain_fraction", a.chain_fraction, 0.0, 0.999, "in [0, 1)");
    a.eta_s1 = s.number("eta_s1", a.eta_s1, 0.001, 1.0, "in (0, 1]");
    a.eta_s2 = s.number("eta_s2", a.eta_s2, 0.001, 1.0, "in (0, 1]");
    a.window_t0 = s.number("window_t0", a.window_t0, 1e-9, 1e3, "in (0, 1000] (t0)");
    s.finish();
  }
  if (const toml::node* n = root.get("render")) {
    const toml::array* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables()) {
      throw Error(path + ":" + std::to_string(n->source().begin.line) +
                  ": [[render]] must be an array of tables");
    }
    int k = 0;
    for (const toml::node& e : *arr) {
      Section s(e.as_table(), "render." + std::to_string(k), path);
      RenderSpec r;
      r.name = s.string("name", k == 0 ? "frames" : "frames" + std::to_string(k));
      check_file_name(s, "name", r.name);
      for (const RenderSpec& o : sc.renders) {
        if (o.name == r.name)
          s.fail("name", "= \"" + r.name + "\": another [[render]] has this name");
      }
      r.layers = s.strings("layers", {"stress0", "speed"});
      if (r.layers.empty()) s.fail("layers", "must name at least one layer");
      for (const std::string& l : r.layers) {
        if (!is_layer_name(l)) {
          s.fail("layers", "unknown layer \"" + l + "\" (rubble render --help lists them)");
        }
      }
      r.taus = s.numbers("taus", {});
      r.png_every = s.integer("png_every", r.png_every, 1, 1000000);
      for (double t : r.taus) {
        if (t < 0) s.fail("taus", "= " + fmt_number(t) + ": must be >= 0");
      }
      r.movie = s.boolean("movie", r.movie);
      r.png = s.boolean("png", r.png);
      const std::vector<double> size = s.numbers("size", {1920, 1080}, 2, 2);
      if (size[0] < 16 || size[1] < 16 || size[0] > 8192 || size[1] > 8192) {
        s.fail("size", "width and height must be in [16, 8192]");
      }
      r.width = static_cast<int>(size[0]);
      r.height = static_cast<int>(size[1]);
      r.fps = s.integer("fps", r.fps, 1, 240);
      r.u_threshold = s.number("u_threshold", r.u_threshold, 0, 1e9, ">= 0");
      r.stress0_range = s.numbers("stress0_range", r.stress0_range, 2, 2);
      s.finish();
      sc.renders.push_back(std::move(r));
      ++k;
    }
  }
  // Unknown top-level tables.
  static const std::set<std::string> tables = {"scenario",  "particles", "material", "effects",
                                               "formation", "impact",    "run",      "output",
                                               "analysis",  "render"};
  for (const auto& [k, v] : root) {
    if (!tables.count(std::string(k.str()))) {
      throw Error(path + ":" + std::to_string(v.source().begin.line) + ": [" +
                  std::string(k.str()) + "]: unknown table (see scenarios/README.md)");
    }
  }
  return sc;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& path,
                        const std::vector<std::string>& overrides) {
  if (overrides.empty()) return parse_tables(text, path, overrides);
  try {
    return parse_tables(text, path, overrides);
  } catch (const Error& e) {
    throw Error(detail::annotate_override_error(e.what(), path, overrides));
  }
}

Scenario parse_scenario(const std::string& text, const std::string& path) {
  return parse_scenario(text, path, {});
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(path + ": is a folder, not a scenario file (.toml)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(path + ": cannot open scenario file (" +
                (std::filesystem::exists(path) ? "not readable" : "no such file") + ")");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, overrides);
}

Scenario load_scenario(const std::string& path) {
  return load_scenario(path, {});
}

}  // namespace rubble
