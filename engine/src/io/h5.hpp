// h5.hpp — thin RAII and error helpers over the HDF5 C API, shared by the
// record writer, reader, checkpoints and the XDMF sidecar (engine-internal).
//
// Every helper throws rubble::Error with a message naming the file and the
// object, e.g. "out/record.h5: missing dataset /frames/x (truncated or not a
// rubble record?)". The HDF5 library's own error printing is switched off:
// our messages replace it.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rubble/contact.hpp"

namespace rubble::h5 {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  Id() = default;
  explicit Id(hid_t id) : id_(id) {}
  ~Id() { reset(); }
  Id(Id&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: handles pass straight to H5 calls
  bool valid() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Switches off HDF5's automatic error stack printing (once per process).
void silence_errors();

// The file label used in messages ("out/x/record.h5").
struct Where {
  std::string file;
};

// Throws rubble::Error("<file>: <what>").
[[noreturn]] void fail(const Where& w, const std::string& what);
// Throws when id < 0 (or status < 0) with "<file>: cannot <what>".
hid_t check(hid_t id, const Where& w, const std::string& what);
void check_status(herr_t status, const Where& w, const std::string& what);

// --- files -----------------------------------------------------------------
// The format of a created file. kLatest: HDF5's latest (checksummed
// metadata, the only one SWMR writing accepts; readers need HDF5 1.10 or
// later), for rubble's own records and checkpoints. kDefault: the library's
// default, the earliest format that holds the file's objects, for files that
// other programs read (H5MD for OVITO and MDAnalysis, analysis and summary
// tables for any h5py or pandas).
enum class FileFormat { kLatest, kDefault };
Id create_file(const std::string& path, const Where& w,
               FileFormat format = FileFormat::kLatest);  // truncates
// Read-only opens fall back to SWMR reading for a file whose SWMR writer
// was killed (or still runs).
Id open_file(const std::string& path, bool writable, const Where& w);
// Switches an open file to SWMR writing: from then on every flush leaves a
// file that readers (and a writer killed at any instant) see consistent.
// Only existing datasets may then grow; no object or attribute is created.
void start_swmr_write(hid_t file, const Where& w);
// Size in bytes of the file holding obj (0 if unknown).
std::uintmax_t file_size(hid_t obj);
// Bounded reads: refuses a dataset whose extent or chunk could not have
// come from a file of this size (a damaged header would otherwise make a
// reader allocate gigabytes before it fails). Unfiltered data must fit in
// the file; filtered (deflated) data within deflate's largest ratio.
// open_dataset() checks every dataset it opens.
void check_size(hid_t dset, const std::string& name, const Where& w);

// --- groups and links ------------------------------------------------------
bool exists(hid_t loc, const std::string& path);  // every link of the path exists
Id create_group(hid_t loc, const std::string& name, const Where& w);
// Opens a group; a missing one fails with "missing group <name> (<hint>)".
Id open_group(hid_t loc, const std::string& name, const Where& w, const char* hint);
Id open_dataset(hid_t loc, const std::string& name, const Where& w, const char* hint);

// --- attributes ------------------------------------------------------------
// Any attribute: n values of file type ftype from data in memory type mtype
// (a scalar when `scalar`); an existing one of that name is replaced.
void write_attr_raw(hid_t obj, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                    hsize_t n, bool scalar, const Where& w);
// String types: variable length (UTF-8 unless told) or `size` bytes,
// null-terminated ASCII (fixed length, as H5MD asks for names and tables
// store text columns).
Id string_type(const Where& w, H5T_cset_t cset = H5T_CSET_UTF8);
Id fixed_string_type(std::size_t size, const Where& w);
void write_attr(hid_t obj, const std::string& name, double v, const Where& w);
void write_attr(hid_t obj, const std::string& name, std::int64_t v, const Where& w);
void write_attr(hid_t obj, const std::string& name, std::uint64_t v, const Where& w);
void write_attr(hid_t obj, const std::string& name, const std::string& v, const Where& w);
void write_attr(hid_t obj, const std::string& name, std::span<const double> v, const Where& w);
void write_attr_bool(hid_t obj, const std::string& name, bool v, const Where& w);

bool has_attr(hid_t obj, const std::string& name);
// Readers; `owner` names the object in messages ("/" or "/checkpoint").
double read_attr_double(hid_t obj, const std::string& owner, const std::string& name,
                        const Where& w);
std::int64_t read_attr_int(hid_t obj, const std::string& owner, const std::string& name,
                           const Where& w);
std::uint64_t read_attr_uint(hid_t obj, const std::string& owner, const std::string& name,
                             const Where& w);
std::string read_attr_string(hid_t obj, const std::string& owner, const std::string& name,
                             const Where& w);
bool read_attr_bool(hid_t obj, const std::string& owner, const std::string& name, const Where& w);
std::vector<double> read_attr_doubles(hid_t obj, const std::string& owner, const std::string& name,
                                      const Where& w);
// Names of every attribute of obj, in creation (or name) order.
std::vector<std::string> attr_names(hid_t obj, const Where& w);

// Sets the "unit" string attribute of dataset `name` (e.g. "m/s").
void write_unit(hid_t loc, const std::string& name, const char* unit, const Where& w);

// --- datasets --------------------------------------------------------------
// Native memory types of the element types we store.
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
// Little-endian file types (the files read the same on any machine).
template <class T>
hid_t file_type();
template <>
inline hid_t file_type<double>() {
  return H5T_IEEE_F64LE;
}
template <>
inline hid_t file_type<std::int32_t>() {
  return H5T_STD_I32LE;
}
template <>
inline hid_t file_type<std::int64_t>() {
  return H5T_STD_I64LE;
}

// The compound type of rubble::Contact, member by member in struct order:
// in memory (with the struct's padding) and packed little-endian in files.
Id contact_memory_type();
Id contact_file_type();
// The packed layout of contact_file_type() with native member types: rows
// packed by pack_contacts() are written with it without any conversion
// (HDF5 would otherwise allocate and clear a 1 MiB conversion buffer per
// write). `out` is resized only when the contact count grows.
Id contact_packed_native_type();
void pack_contacts(std::span<const Contact> c, std::vector<unsigned char>& out);
// Checks that a dataset's compound type has every Contact member.
void check_contact_type(hid_t dset, const std::string& name, const Where& w);

// A contiguous dataset of shape `dims` written at once (analysis arrays,
// tables); dcpl: its creation properties.
void write_dataset(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                   std::span<const hsize_t> dims, const Where& w, hid_t dcpl = H5P_DEFAULT);
// A contiguous 1D dataset written at once (checkpoint arrays, static data).
void write_array(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                 hsize_t n, const Where& w);
template <class T>
void write_array(hid_t loc, const std::string& name, std::span<const T> v, const Where& w) {
  write_array(loc, name, file_type<T>(), native_type<T>(), v.data(), v.size(), w);
}
void write_contacts(hid_t loc, const std::string& name, std::span<const Contact> c, const Where& w);

// Shape of a dataset (empty for a scalar).
std::vector<hsize_t> shape(hid_t dset);
// Reads a whole 1D dataset, checking that it holds `expected` values
// (skip the check with expected < 0).
template <class T>
std::vector<T> read_array(hid_t loc, const std::string& name, long long expected, const Where& w,
                          const char* hint);
std::vector<Contact> read_contacts(hid_t loc, const std::string& name, const Where& w,
                                   const char* hint);

// Dataset creation property list for chunked, shuffled, deflated data.
Id chunked_plist(std::span<const hsize_t> chunk, bool compress, const Where& w);

// An extendible dataset whose first dimension grows by one row per append
// (frames: (F, N...), tables: (C)). Keeps its dataspaces so an append costs
// an extent change, a hyperslab selection and a write.
class Appendable {
 public:
  Appendable() = default;
  // Creates `name` under loc with row shape `row` (empty = scalar rows),
  // chunk of `chunk_rows` rows, shuffle+deflate when compress.
  void create(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype,
              std::span<const hsize_t> row, hsize_t chunk_rows, bool compress, const Where& w);
  // Opens an existing one (resume) and keeps its first `rows` rows.
  void open(hid_t loc, const std::string& name, hid_t mtype, hsize_t rows, const Where& w);
  // Appends `count` rows from data (count * row size elements).
  void append(const void* data, hsize_t count, const Where& w);
  hsize_t rows() const { return rows_; }
  bool valid() const { return dset_.valid(); }
  void close() { dset_.reset(); }

 private:
  Id dset_;
  hid_t mtype_ = H5I_INVALID_HID;  // not owned (native or kept elsewhere)
  static constexpr int kMaxRank = 4;
  int rank_ = 1;                    // 1 + row dimensions
  hsize_t row_[kMaxRank - 1] = {};  // shape of one row
  hsize_t rows_ = 0;
  std::string name_;
};

// Reads rows [row, row + count) of an (F, ...) dataset into out (sized by
// the caller to count * row size).
void read_rows(hid_t dset, hid_t mtype, hsize_t row, hsize_t count, void* out,
               const std::string& name, const Where& w);

}  // namespace rubble::h5
