// overrides.cpp — scenario keys set from outside the file (rubble/overrides.hpp):
// parsing "table.key=value", the canonical text of values, and applying
// overrides to the TOML tables before the scenario is validated; and the
// parse of a TOML file itself, with its error message.
#include "scenario/overrides.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

#include "rubble/error.hpp"
#include "rubble/overrides.hpp"

namespace rubble {

namespace {

bool bare_key(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          out += b;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// The value of an override: TOML if it parses as one, else the text as a
// string (so that `--set impact.target=surface` needs no shell quoting).
toml::table parse_value_doc(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

// A copy of a node built from its values: nodes made by the override carry
// no source position, so errors about them show no misleading line.
void put(toml::table& t, const std::string& key, const toml::node& v);

void push(toml::array& a, const toml::node& v) {
  switch (v.type()) {
    case toml::node_type::string:
      a.push_back(std::string(*v.value<std::string>()));
      break;
    case toml::node_type::integer:
      a.push_back(*v.value<std::int64_t>());
      break;
    case toml::node_type::floating_point:
      a.push_back(*v.value<double>());
      break;
    case toml::node_type::boolean:
      a.push_back(*v.value<bool>());
      break;
    case toml::node_type::array: {
      toml::array na;
      for (const toml::node& e : *v.as_array()) push(na, e);
      a.push_back(std::move(na));
      break;
    }
    case toml::node_type::table: {
      toml::table nt;
      for (const auto& [k, e] : *v.as_table()) put(nt, std::string(k.str()), e);
      a.push_back(std::move(nt));
      break;
    }
    default:
      throw Error("dates and times are not scenario values");
  }
}

void put(toml::table& t, const std::string& key, const toml::node& v) {
  toml::array one;
  push(one, v);
  t.insert_or_assign(key, std::move(*one.get(0)));
}

}  // namespace

Override parse_override(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos) {
    throw Error("--set " + arg + ": expected table.key=value (e.g. impact.u_impact=100)");
  }
  Override o;
  o.arg = arg;
  o.value = arg.substr(eq + 1);
  const std::string key = arg.substr(0, eq);
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string seg = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!bare_key(seg)) {
      throw Error("--set " + arg + ": '" + key +
                  "' is not a key path table.key (letters, digits, '_', '-', separated by '.')");
    }
    o.path.push_back(seg);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  // A whole table may be replaced by an inline table: particles={aggregate = "a.h5"}.
  if (o.path.size() < 2 && !parse_value_doc(o.value).get("v")->is_table()) {
    throw Error("--set " + arg + ": name the table too, as table.key (e.g. run.duration_t0)");
  }
  return o;
}

std::string canonical_value(const std::string& value_text) {
  const toml::table doc = parse_value_doc(value_text);
  return detail::canonical_text(*doc.get("v"));
}

std::string canonical_override(const std::string& key, const std::string& value_text) {
  return key + "=" + canonical_value(value_text);
}

namespace detail {

std::string canonical_text(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return quote(std::string(*n.value<std::string>()));
    case toml::node_type::integer:
      return std::to_string(*n.value<std::int64_t>());
    case toml::node_type::floating_point: {
      const double v = *n.value<double>();
      if (std::isnan(v)) return "nan";
      if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
      // Shortest text that reads back to the same double, kept a float.
      char b[64];
      const auto r = std::to_chars(b, b + sizeof b, v);
      std::string s(b, r.ptr);
      if (s.find_first_of(".eE") == std::string::npos) s += ".0";
      if (s.find('e') != std::string::npos && s.find('.') == std::string::npos) {
        s.insert(s.find('e'), ".0");
      }
      return s;
    }
    case toml::node_type::boolean:
      return *n.value<bool>() ? "true" : "false";
    case toml::node_type::array: {
      std::string s = "[";
      bool first = true;
      for (const toml::node& e : *n.as_array()) {
        s += (first ? "" : ", ") + canonical_text(e);
        first = false;
      }
      return s + "]";
    }
    case toml::node_type::table: {
      // toml++ keeps a table's keys sorted: the text does not depend on the
      // order they were written in.
      std::string s = "{";
      bool first = true;
      for (const auto& [k, e] : *n.as_table()) {
        const std::string key(k.str());
        s += (first ? "" : ", ") + (bare_key(key) ? key : quote(key)) + " = " + canonical_text(e);
        first = false;
      }
      return s + "}";
    }
    default:
      throw Error("dates and times are not scenario values");
  }
}

toml::table parse_toml(const std::string& text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) +
                ": malformed TOML: " + std::string(e.description()));
  }
}

void apply_overrides(toml::table& root, const std::vector<std::string>& overrides) {
  for (const std::string& arg : overrides) {
    const Override o = parse_override(arg);
    const toml::table doc = parse_value_doc(o.value);
    const toml::node& value = *doc.get("v");
    // Walk to the parent of the last segment: tables are created on the way
    // (an override may add a table the file lacks, e.g. [impact]); a numeric
    // segment indexes an array of tables ([[render]]).
    toml::node* cur = &root;
    std::string walked;
    for (std::size_t k = 0; k + 1 < o.path.size(); ++k) {
      const std::string& seg = o.path[k];
      walked += (walked.empty() ? "" : ".") + seg;
      if (toml::table* t = cur->as_table()) {
        if (!t->contains(seg)) t->insert(seg, toml::table{});
        cur = t->get(seg);
      } else if (toml::array* a = cur->as_array(); a && all_digits(seg)) {
        const std::size_t i = std::stoul(seg);
        if (i > a->size()) {
          throw Error("--set " + arg + ": " + walked + ": there are only " +
                      std::to_string(a->size()) + " entries");
        }
        if (i == a->size()) a->push_back(toml::table{});
        cur = a->get(i);
      } else {
        throw Error("--set " + arg + ": " + walked + " is not a table");
      }
    }
    const std::string& last = o.path.back();
    if (toml::table* t = cur->as_table()) {
      put(*t, last, value);
    } else if (toml::array* a = cur->as_array(); a && all_digits(last)) {
      const std::size_t i = std::stoul(last);
      if (i >= a->size()) {
        throw Error("--set " + arg + ": only " + std::to_string(a->size()) + " entries");
      }
      toml::array one;
      push(one, value);
      a->replace(a->begin() + static_cast<std::ptrdiff_t>(i), std::move(*one.get(0)));
    } else {
      throw Error("--set " + arg + ": " + walked + " is not a table");
    }
  }
}

std::string annotate_override_error(const std::string& message, const std::string& path,
                                    const std::vector<std::string>& overrides) {
  std::string m = message;
  // A node added by an override has no line: "file:0: ..." reads "file: ...".
  const std::string zero = path + ":0:";
  if (m.rfind(zero, 0) == 0) m = path + ":" + m.substr(zero.size());
  // Name the override that set the key the message is about (the last one).
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
    Override o;
    try {
      o = parse_override(*it);
    } catch (const Error&) {
      continue;
    }
    std::string table;
    for (std::size_t k = 0; k + 1 < o.path.size(); ++k) table += (k ? "." : "") + o.path[k];
    const std::string named = "[" + table + "] " + o.path.back() + ":";
    const std::string unknown_table = "[" + o.path.front() + "]:";
    const std::string not_table = "[" + o.path.front() + "] must be";
    if (m.find(named) != std::string::npos || m.find(unknown_table) != std::string::npos ||
        m.find(not_table) != std::string::npos) {
      return m + " (from --set " + *it + ")";
    }
  }
  return m;
}

}  // namespace detail

}  // namespace rubble
