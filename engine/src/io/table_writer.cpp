// table_writer.cpp — tables as HDF5 compound datasets (rubble/table.hpp):
// the columns packed row by row, float64 numbers and null-terminated
// fixed-length strings.
#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "rubble/table.hpp"

namespace rubble {

namespace {

void write_table(hid_t file, const Table& t, const h5::Where& w) {
  // The compound type: one member per column, in column order.
  std::vector<std::size_t> offset;
  std::vector<h5::Id> strings;  // keeps the string member types alive
  std::size_t total = 0;
  for (const TableColumn& c : t.columns) {
    offset.push_back(total);
    if (c.text) {
      std::size_t longest = 1;
      for (const std::string& s : c.strings) longest = std::max(longest, s.size() + 1);
      strings.push_back(h5::fixed_string_type(longest, w));
      total += longest;
    } else {
      total += sizeof(double);
    }
  }
  const h5::Id type(h5::check(H5Tcreate(H5T_COMPOUND, std::max<std::size_t>(total, 1)), w,
                              "create the type of table " + t.name));
  for (std::size_t k = 0, s = 0; k < t.columns.size(); ++k) {
    const hid_t member = t.columns[k].text ? strings[s++].get() : H5T_NATIVE_DOUBLE;
    h5::check_status(H5Tinsert(type, t.columns[k].name.c_str(), offset[k], member), w,
                     "add column " + t.columns[k].name + " to table " + t.name);
  }
  // The rows, packed as the type lays them out (strings zero-padded).
  std::vector<char> rows(t.rows * total, 0);
  for (std::size_t r = 0; r < t.rows; ++r) {
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      const TableColumn& c = t.columns[k];
      char* at = rows.data() + r * total + offset[k];
      if (c.text) {
        std::memcpy(at, c.strings[r].c_str(), c.strings[r].size());
      } else {
        std::memcpy(at, &c.numbers[r], sizeof(double));
      }
    }
  }
  // No object times: two writes of the same tables give the same bytes.
  const h5::Id dcpl(h5::check(H5Pcreate(H5P_DATASET_CREATE), w, "create a property list"));
  h5::check_status(H5Pset_obj_track_times(dcpl, 0), w, "switch off object times");
  const hsize_t dims[1] = {t.rows};
  h5::write_dataset(file, t.name, type, type, rows.data(), dims, w, dcpl);
}

}  // namespace

void write_tables(const std::string& path, const std::vector<Table>& tables) {
  const h5::Where w{path};
  const std::string tmp = path + ".partial";
  std::error_code ec;
  try {
    const h5::Id file = h5::create_file(tmp, w, h5::FileFormat::kDefault);
    for (const Table& t : tables) write_table(file, t, w);
    h5::check_status(H5Fflush(file, H5F_SCOPE_LOCAL), w, "flush");
  } catch (...) {
    std::filesystem::remove(tmp, ec);  // no half file left behind
    throw;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) h5::fail(w, "cannot rename " + tmp + " into place: " + ec.message());
}

}  // namespace rubble
