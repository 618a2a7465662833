// h5.cpp — RAII and error helpers over the HDF5 C API (see h5.hpp): ids,
// error messages, files, groups and datasets. Attributes: h5_attributes.cpp;
// the contact compound type: h5_contacts.cpp.
#include "io/h5.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "rubble/error.hpp"

namespace rubble::h5 {

namespace {

// Deflate level of frame data: level 1 keeps an append of 3000 particles
// near a millisecond; higher levels shrink shuffled doubles only a few
// percent more at several times the cost.
constexpr unsigned kDeflateLevel = 1;

// The innermost (first) description on HDF5's error stack, or "".
std::string innermost_h5_error() {
  std::string out;
  auto walk = [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
    auto* s = static_cast<std::string*>(data);
    if (n == 0 && e->desc != nullptr) *s = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &out);
  return out;
}

}  // namespace

void Id::reset() {
  if (id_ < 0) return;
  // Each kind of identifier has its own close call.
  switch (H5Iget_type(id_)) {
    case H5I_FILE:
      H5Fclose(id_);
      break;
    case H5I_GROUP:
      H5Gclose(id_);
      break;
    case H5I_DATASET:
      H5Dclose(id_);
      break;
    case H5I_DATASPACE:
      H5Sclose(id_);
      break;
    case H5I_DATATYPE:
      H5Tclose(id_);
      break;
    case H5I_ATTR:
      H5Aclose(id_);
      break;
    case H5I_GENPROP_LST:
      H5Pclose(id_);
      break;
    default:
      H5Idec_ref(id_);
      break;
  }
  id_ = H5I_INVALID_HID;
}

void silence_errors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

void fail(const Where& w, const std::string& what) {
  throw Error(w.file + ": " + what);
}

hid_t check(hid_t id, const Where& w, const std::string& what) {
  if (id < 0) {
    const std::string detail = innermost_h5_error();
    fail(w, "cannot " + what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
  }
  return id;
}

void check_status(herr_t status, const Where& w, const std::string& what) {
  if (status < 0) check(H5I_INVALID_HID, w, what);
}

// --- files -----------------------------------------------------------------

namespace {

// File access. New files use the latest format: checksummed metadata
// (version-3 superblock, version-2 object headers) and the only layout that
// HDF5's single-writer/multiple-reader (SWMR) mode accepts; SWMR writing is
// what keeps a record readable when its writer is killed at any instant
// (see record_writer.cpp). For writing, STRONG close degree makes H5Fclose
// close the file for real even if an object were still open, so a rename
// that follows sees a complete file. Reading keeps the driver's default
// degree: HDF5 refuses to open a file twice in one process with different
// degrees, and h5py (in the same Python process as the module) opens with
// the default.
Id file_access(const Where& w, bool latest, bool writing) {
  Id fapl(check(H5Pcreate(H5P_FILE_ACCESS), w, "create a file access list"));
  if (writing) {
    check_status(H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG), w, "set the close degree");
  }
  if (latest) {
    check_status(H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), w,
                 "select the latest file format");
  }
  return fapl;
}

std::string open_error(const std::string& detail) {
  // Name the common causes before HDF5's own words.
  std::string why = "cannot open";
  if (detail.find("truncated") != std::string::npos) {
    why = "cannot open: the file is truncated (incomplete copy or disk full?)";
  } else if (detail.find("lock") != std::string::npos) {
    why = "cannot open: it is locked (is a running process still writing it?)";
  }
  return why + (detail.empty() ? "" : " (HDF5: " + detail + ")");
}

}  // namespace

Id create_file(const std::string& path, const Where& w, FileFormat format) {
  silence_errors();
  Id fapl = file_access(w, format == FileFormat::kLatest, true);
  return Id(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), w,
                  "create the file (is the folder writable?)"));
}

Id open_file(const std::string& path, bool writable, const Where& w) {
  silence_errors();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(w, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail(w, "not a regular file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(w, "not an HDF5 file");
  Id fapl = file_access(w, false, writable);
  hid_t id = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
  if (id < 0 && !writable) {
    // A record whose SWMR writer was killed (or is still running) keeps its
    // "open for SWMR writing" mark: it opens as an SWMR reader, which is
    // exactly the state of the writer's last flush.
    const std::string first = innermost_h5_error();
    // An SWMR reader retries metadata whose checksum fails (100 times, with
    // growing sleeps), assuming a writer is half-way through it: on a
    // damaged file that is a hang of tens of seconds (fuzz finding
    // fuzz/findings/swmr-read-retry-hang.h5). A killed writer writes no
    // more, so one attempt is the answer.
    check_status(H5Pset_metadata_read_attempts(fapl, 1), w, "set the metadata read attempts");
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
    if (id < 0) fail(w, open_error(first));
  }
  if (id < 0) fail(w, open_error(innermost_h5_error()));
  return Id(id);
}

// --- groups and links ------------------------------------------------------

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists fails (rather than answering no) when an intermediate group is
  // missing, so test each prefix in turn.
  std::size_t pos = path.front() == '/' ? 1 : 0;
  while (pos <= path.size()) {
    std::size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    pos = next + 1;
  }
  return true;
}

Id create_group(hid_t loc, const std::string& name, const Where& w) {
  return Id(check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), w,
                  "create group " + name));
}

Id open_group(hid_t loc, const std::string& name, const Where& w, const char* hint) {
  if (!exists(loc, name)) fail(w, "missing group " + name + " (" + hint + ")");
  return Id(check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), w, "open group " + name));
}

Id open_dataset(hid_t loc, const std::string& name, const Where& w, const char* hint) {
  if (!exists(loc, name)) fail(w, "missing dataset " + name + " (" + hint + ")");
  Id d(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), w, "open dataset " + name));
  check_size(d, name, w);
  return d;
}

// --- datasets --------------------------------------------------------------

void write_dataset(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                   std::span<const hsize_t> dims, const Where& w, hid_t dcpl) {
  Id space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), w,
                 "create a dataspace for " + name));
  Id dset(check(H5Dcreate2(loc, name.c_str(), ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), w,
                "create dataset " + name));
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0) {
    check_status(H5Dwrite(dset, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), w, "write " + name);
  }
}

void write_array(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                 hsize_t n, const Where& w) {
  const hsize_t dims[1] = {n};
  write_dataset(loc, name, ftype, mtype, data, dims, w);
}

void write_contacts(hid_t loc, const std::string& name, std::span<const Contact> c,
                    const Where& w) {
  Id ft = contact_file_type();
  Id mt = contact_memory_type();
  write_array(loc, name, ft, mt, c.data(), c.size(), w);
}

std::vector<hsize_t> shape(hid_t dset) {
  Id space(H5Dget_space(dset));
  if (!space.valid()) return {};
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank < 0 ? 0 : rank));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

template <class T>
std::vector<T> read_array(hid_t loc, const std::string& name, long long expected, const Where& w,
                          const char* hint) {
  Id dset = open_dataset(loc, name, w, hint);
  const std::vector<hsize_t> dims = shape(dset);
  if (dims.size() != 1) fail(w, name + " is not a 1D dataset");
  if (expected >= 0 && dims[0] != static_cast<hsize_t>(expected)) {
    fail(w, name + " holds " + std::to_string(dims[0]) + " values, expected " +
                std::to_string(expected));
  }
  std::vector<T> v(dims[0]);
  if (!v.empty()) {
    check_status(H5Dread(dset, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), w,
                 "read " + name);
  }
  return v;
}
template std::vector<double> read_array<double>(hid_t, const std::string&, long long, const Where&,
                                                const char*);
template std::vector<std::int32_t> read_array<std::int32_t>(hid_t, const std::string&, long long,
                                                            const Where&, const char*);
template std::vector<std::int64_t> read_array<std::int64_t>(hid_t, const std::string&, long long,
                                                            const Where&, const char*);

std::vector<Contact> read_contacts(hid_t loc, const std::string& name, const Where& w,
                                   const char* hint) {
  Id dset = open_dataset(loc, name, w, hint);
  check_contact_type(dset, name, w);
  const std::vector<hsize_t> dims = shape(dset);
  if (dims.size() != 1) fail(w, name + " is not a 1D table");
  std::vector<Contact> c(dims[0]);
  if (!c.empty()) {
    Id mt = contact_memory_type();
    check_status(H5Dread(dset, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.data()), w, "read " + name);
  }
  return c;
}

Id chunked_plist(std::span<const hsize_t> chunk, bool compress, const Where& w) {
  Id dcpl(check(H5Pcreate(H5P_DATASET_CREATE), w, "create a dataset property list"));
  check_status(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), w,
               "set the chunk shape");
  if (compress) {
    // Shuffle groups the bytes of equal significance, which is what lets
    // deflate find the repetition in slowly varying doubles.
    check_status(H5Pset_shuffle(dcpl), w, "enable the shuffle filter");
    check_status(H5Pset_deflate(dcpl, kDeflateLevel), w, "enable deflate");
  }
  return dcpl;
}

void Appendable::create(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype,
                        std::span<const hsize_t> row, hsize_t chunk_rows, bool compress,
                        const Where& w) {
  if (row.size() + 1 > kMaxRank) fail(w, name + ": too many dimensions");
  name_ = name;
  mtype_ = mtype;
  rank_ = static_cast<int>(row.size()) + 1;
  std::copy(row.begin(), row.end(), row_);
  rows_ = 0;
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t r : row) {
    dims.push_back(r);
    maxdims.push_back(r);
    // A zero-sized dimension cannot be a chunk size.
    chunk.push_back(r > 0 ? r : 1);
  }
  Id space(check(H5Screate_simple(rank_, dims.data(), maxdims.data()), w,
                 "create a dataspace for " + name));
  Id dcpl = chunked_plist(chunk, compress, w);
  dset_ = Id(check(H5Dcreate2(loc, name.c_str(), ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), w,
                   "create dataset " + name));
}

void Appendable::open(hid_t loc, const std::string& name, hid_t mtype, hsize_t rows,
                      const Where& w) {
  name_ = name;
  mtype_ = mtype;
  dset_ = open_dataset(loc, name, w, "not a rubble record?");
  std::vector<hsize_t> dims = shape(dset_);
  if (dims.empty() || dims.size() > kMaxRank || dims[0] < rows) {
    fail(w, name + " holds fewer rows than its index promises (damaged record?)");
  }
  rank_ = static_cast<int>(dims.size());
  std::copy(dims.begin() + 1, dims.end(), row_);
  rows_ = rows;
  dims[0] = rows;
  check_status(H5Dset_extent(dset_, dims.data()), w, "truncate " + name);
}

void Appendable::append(const void* data, hsize_t count, const Where& w) {
  if (count == 0) return;
  // Grow by `count` rows, then write them as one hyperslab (fixed-size
  // arrays: this runs for every dataset of every frame).
  hsize_t dims[kMaxRank], start[kMaxRank] = {}, block[kMaxRank];
  dims[0] = rows_ + count;
  start[0] = rows_;
  block[0] = count;
  for (int d = 1; d < rank_; ++d) dims[d] = block[d] = row_[d - 1];
  check_status(H5Dset_extent(dset_, dims), w, "extend " + name_);
  Id fspace(check(H5Dget_space(dset_), w, "get the dataspace of " + name_));
  check_status(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, block, nullptr), w,
               "select rows of " + name_);
  Id mspace(check(H5Screate_simple(rank_, block, nullptr), w, "create a memory dataspace"));
  check_status(H5Dwrite(dset_, mtype_, mspace, fspace, H5P_DEFAULT, data), w, "write " + name_);
  rows_ += count;
}

void read_rows(hid_t dset, hid_t mtype, hsize_t row, hsize_t count, void* out,
               const std::string& name, const Where& w) {
  if (count == 0) return;
  std::vector<hsize_t> dims = shape(dset);
  if (dims.empty() || dims[0] < row + count) fail(w, name + " is shorter than its index");
  std::vector<hsize_t> start(dims.size(), 0), block = dims;
  start[0] = row;
  block[0] = count;
  Id fspace(check(H5Dget_space(dset), w, "get the dataspace of " + name));
  check_status(
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, block.data(), nullptr), w,
      "select rows of " + name);
  Id mspace(check(H5Screate_simple(static_cast<int>(block.size()), block.data(), nullptr), w,
                  "create a memory dataspace"));
  check_status(H5Dread(dset, mtype, mspace, fspace, H5P_DEFAULT, out), w, "read " + name);
}

}  // namespace rubble::h5
