// rubble/error.hpp — the one exception type of the public API.
#pragma once

#include <stdexcept>
#include <string>

namespace rubble {

// Every public call that can fail throws rubble::Error (or documents a return
// value instead). The message is meant for a person: it names the file, key,
// particle or call and the reason, e.g.
//   "scenarios/x.toml:12: [material] restitution = 1.5: must be in (0, 1]".
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rubble
