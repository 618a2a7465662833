// h5_attributes.cpp — attributes over the HDF5 C API (see h5.hpp): scalars,
// arrays, strings and booleans written and read with messages naming the
// owner, and the "unit" attribute of datasets.
#include "io/h5.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "rubble/error.hpp"

namespace rubble::h5 {

void write_attr_raw(hid_t obj, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                    hsize_t n, bool scalar, const Where& w) {
  // Replacing an attribute (a resumed record) means deleting it first.
  if (H5Aexists(obj, name.c_str()) > 0) {
    check_status(H5Adelete(obj, name.c_str()), w, "replace attribute " + name);
  }
  Id space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr));
  check(space, w, "create a dataspace for attribute " + name);
  Id attr(check(H5Acreate2(obj, name.c_str(), ftype, space, H5P_DEFAULT, H5P_DEFAULT), w,
                "create attribute " + name));
  check_status(H5Awrite(attr, mtype, data), w, "write attribute " + name);
}

Id string_type(const Where& w, H5T_cset_t cset) {
  Id t(check(H5Tcopy(H5T_C_S1), w, "copy the string type"));
  check_status(H5Tset_size(t, H5T_VARIABLE), w, "make a variable-length string type");
  check_status(H5Tset_cset(t, cset), w, "set the string encoding");
  return t;
}

Id fixed_string_type(std::size_t size, const Where& w) {
  Id t(check(H5Tcopy(H5T_C_S1), w, "copy the string type"));
  check_status(H5Tset_size(t, size), w, "size the string type");
  check_status(H5Tset_strpad(t, H5T_STR_NULLTERM), w, "set the string padding");
  return t;
}

namespace {

Id open_attr(hid_t obj, const std::string& owner, const std::string& name, const Where& w) {
  if (H5Aexists(obj, name.c_str()) <= 0) {
    fail(w, "missing attribute " + name + " on " + owner + " (not a rubble file?)");
  }
  return Id(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), w, "open attribute " + name));
}

// Checks that an attribute is one number (or a vector of n) of class int/float.
hssize_t attr_points(hid_t attr, const std::string& owner, const std::string& name,
                     const Where& w) {
  Id type(check(H5Aget_type(attr), w, "read the type of attribute " + name));
  const H5T_class_t cls = H5Tget_class(type);
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
    fail(w, "attribute " + name + " on " + owner + " is not a number");
  }
  Id space(check(H5Aget_space(attr), w, "read the shape of attribute " + name));
  return H5Sget_simple_extent_npoints(space);
}

template <class T>
T read_scalar_attr(hid_t obj, const std::string& owner, const std::string& name, hid_t mtype,
                   const Where& w) {
  Id attr = open_attr(obj, owner, name, w);
  if (attr_points(attr, owner, name, w) != 1) {
    fail(w, "attribute " + name + " on " + owner + " is not a single value");
  }
  T v{};
  check_status(H5Aread(attr, mtype, &v), w, "read attribute " + name);
  return v;
}

}  // namespace

void write_attr(hid_t obj, const std::string& name, double v, const Where& w) {
  write_attr_raw(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, 1, true, w);
}
void write_attr(hid_t obj, const std::string& name, std::int64_t v, const Where& w) {
  write_attr_raw(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, 1, true, w);
}
void write_attr(hid_t obj, const std::string& name, std::uint64_t v, const Where& w) {
  write_attr_raw(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v, 1, true, w);
}
void write_attr(hid_t obj, const std::string& name, std::span<const double> v, const Where& w) {
  write_attr_raw(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size(), false, w);
}
void write_attr_bool(hid_t obj, const std::string& name, bool v, const Where& w) {
  // Booleans as 0/1 bytes: h5py shows numpy.uint8, every tool can read it.
  const std::uint8_t b = v ? 1 : 0;
  write_attr_raw(obj, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, &b, 1, true, w);
}
void write_attr(hid_t obj, const std::string& name, const std::string& v, const Where& w) {
  // Variable-length UTF-8: h5py returns str, and there is no 64 KiB limit
  // (the text lives in the global heap), which the scenario text needs.
  Id t = string_type(w);
  const char* p = v.c_str();
  write_attr_raw(obj, name, t, t, &p, 1, true, w);
}

bool has_attr(hid_t obj, const std::string& name) {
  return H5Aexists(obj, name.c_str()) > 0;
}

double read_attr_double(hid_t obj, const std::string& owner, const std::string& name,
                        const Where& w) {
  return read_scalar_attr<double>(obj, owner, name, H5T_NATIVE_DOUBLE, w);
}
std::int64_t read_attr_int(hid_t obj, const std::string& owner, const std::string& name,
                           const Where& w) {
  return read_scalar_attr<std::int64_t>(obj, owner, name, H5T_NATIVE_INT64, w);
}
std::uint64_t read_attr_uint(hid_t obj, const std::string& owner, const std::string& name,
                             const Where& w) {
  return read_scalar_attr<std::uint64_t>(obj, owner, name, H5T_NATIVE_UINT64, w);
}
bool read_attr_bool(hid_t obj, const std::string& owner, const std::string& name, const Where& w) {
  return read_attr_int(obj, owner, name, w) != 0;
}

std::vector<double> read_attr_doubles(hid_t obj, const std::string& owner, const std::string& name,
                                      const Where& w) {
  Id attr = open_attr(obj, owner, name, w);
  const hssize_t n = attr_points(attr, owner, name, w);
  std::vector<double> v(static_cast<std::size_t>(n < 0 ? 0 : n));
  if (!v.empty()) {
    check_status(H5Aread(attr, H5T_NATIVE_DOUBLE, v.data()), w, "read attribute " + name);
  }
  return v;
}

std::string read_attr_string(hid_t obj, const std::string& owner, const std::string& name,
                             const Where& w) {
  Id attr = open_attr(obj, owner, name, w);
  Id ftype(check(H5Aget_type(attr), w, "read the type of attribute " + name));
  if (H5Tget_class(ftype) != H5T_STRING) {
    fail(w, "attribute " + name + " on " + owner + " is not a string");
  }
  if (H5Tis_variable_str(ftype) > 0) {
    Id mtype = string_type(w);
    char* p = nullptr;
    check_status(H5Aread(attr, mtype, &p), w, "read attribute " + name);
    std::string s = p != nullptr ? p : "";
    H5free_memory(p);
    return s;
  }
  // Fixed-length strings (written by other tools) are read as they are.
  const std::size_t size = H5Tget_size(ftype);
  Id mtype(check(H5Tcopy(H5T_C_S1), w, "copy the string type"));
  check_status(H5Tset_size(mtype, size), w, "size the string type");
  std::string s(size, '\0');
  check_status(H5Aread(attr, mtype, s.data()), w, "read attribute " + name);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

std::vector<std::string> attr_names(hid_t obj, const Where& w) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  check_status(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names), w,
               "list attributes");
  return names;
}

void write_unit(hid_t loc, const std::string& name, const char* unit, const Where& w) {
  Id d(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), w, "open " + name));
  write_attr(d, "unit", std::string(unit), w);
}

}  // namespace rubble::h5
