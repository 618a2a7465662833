// overrides.hpp — the scenario room's TOML helpers: parsing with errors that
// name the file and line, and applying rubble/overrides.hpp overrides to a
// parsed document (internal: the public header keeps toml++ out of the API).
#pragma once

#include <toml++/toml.h>

#include <string>
#include <vector>

namespace rubble::detail {

// Parses TOML text read from `path`; a syntax error throws rubble::Error
// "PATH:LINE: malformed TOML: WHY" (scenarios and sweeps alike).
toml::table parse_toml(const std::string& text, const std::string& path);

// Sets every override in `root` (creating tables on the way), in order; a
// later override of the same key wins. Throws rubble::Error naming the
// override when a path runs through a value that is not a table or array.
void apply_overrides(toml::table& root, const std::vector<std::string>& overrides);

// A validation error of a scenario parsed with overrides: the message gains
// "(from --set ARG)" when it names an overridden key, and loses the ":0"
// line that nodes without a source position would show.
std::string annotate_override_error(const std::string& message, const std::string& path,
                                    const std::vector<std::string>& overrides);

// The canonical text of a TOML node (see rubble::canonical_value).
std::string canonical_text(const toml::node& node);

}  // namespace rubble::detail
