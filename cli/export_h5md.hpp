// export_h5md.hpp — `rubble export --format h5md`: a record as H5MD 1.1.
#pragma once

#include <string>

#include "rubble/record.hpp"

namespace rubble::cli {

// Writes every `every`-th frame of rec to path as H5MD 1.1 (written as
// <path>.partial and renamed; a failure leaves no file at path). author: the
// h5md/author name.
void write_h5md(const RecordReader& rec, const std::string& path, int every,
                const std::string& author);

}  // namespace rubble::cli
