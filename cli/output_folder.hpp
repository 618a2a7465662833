// output_folder.hpp — where a command that reads a file writes when no -o
// is given: under out/, never beside its input (an input may sit in the
// repository, e.g. scenarios/aggregates/*.h5).
#pragma once

#include <filesystem>
#include <string>

namespace rubble::cli {

// out/<command>/<stem>: the input's file name without .partial and .h5; a
// run's record (<folder>/record.h5) is named after its folder, so
// out/NAME/record.h5 -> out/<command>/NAME.
inline std::string default_output_folder(const std::string& input, const std::string& command) {
  const std::filesystem::path p(input);
  std::string stem = p.filename().string();
  for (const std::string e : {".partial", ".h5"}) {
    if (stem.size() > e.size() && stem.compare(stem.size() - e.size(), e.size(), e) == 0) {
      stem.resize(stem.size() - e.size());
    }
  }
  const std::string folder = std::filesystem::absolute(p).parent_path().filename().string();
  if (stem == "record" && !folder.empty()) stem = folder;
  return (std::filesystem::path("out") / command / stem).string();
}

}  // namespace rubble::cli
