// rubble/table.hpp — tables of named columns, numbers or text, in an HDF5
// file: one compound dataset per table, one record per row (h5py reads it as
// a structured array, pandas as a DataFrame). `rubble sweep` writes its
// summary.h5 so (tables /cases and /stats).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rubble {

// A column: `numbers` (float64) or, when `text`, `strings` (fixed-length,
// as long as the longest); `rows` values either way.
struct TableColumn {
  std::string name;
  bool text = false;
  std::vector<double> numbers;
  std::vector<std::string> strings;
};

struct Table {
  std::string name;  // the dataset, /name
  std::vector<TableColumn> columns;
  std::size_t rows = 0;
};

// Writes the tables into a new file at path (as <path>.partial, renamed
// when complete) in HDF5's default format and without object times, so that
// the file's bytes depend on the tables alone. Throws rubble::Error naming
// the file.
void write_tables(const std::string& path, const std::vector<Table>& tables);

}  // namespace rubble
