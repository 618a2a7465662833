// h5_contacts.cpp — the HDF5 compound type of rubble::Contact (see h5.hpp):
// memory, file and packed layouts, packing, and the check that a stored
// table has the fields this build reads.
#include "io/h5.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>

#include "rubble/error.hpp"

namespace rubble::h5 {

namespace {

struct Member {
  const char* name;
  std::size_t offset;
  hid_t mtype, ftype;
};

// Every field of rubble::Contact, in declaration order (contact.hpp).
std::vector<Member> contact_members() {
  return {
      {"i", offsetof(Contact, i), H5T_NATIVE_INT32, H5T_STD_I32LE},
      {"j", offsetof(Contact, j), H5T_NATIVE_INT32, H5T_STD_I32LE},
      {"nx", offsetof(Contact, nx), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"ny", offsetof(Contact, ny), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"overlap", offsetof(Contact, overlap), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"fn", offsetof(Contact, fn), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"ft", offsetof(Contact, ft), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"mr", offsetof(Contact, mr), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"delta_s", offsetof(Contact, delta_s), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"delta_r", offsetof(Contact, delta_r), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE},
      {"flags", offsetof(Contact, flags), H5T_NATIVE_UINT32, H5T_STD_U32LE},
  };
}

}  // namespace

Id contact_memory_type() {
  const Where w{"(memory)"};
  Id t(check(H5Tcreate(H5T_COMPOUND, sizeof(Contact)), w, "create the contact type"));
  for (const Member& m : contact_members()) {
    check_status(H5Tinsert(t, m.name, m.offset, m.mtype), w, "build the contact type");
  }
  return t;
}

namespace {

// The members one after another, no padding, each of type m.*type.
Id packed_contact_type(hid_t Member::*type, const char* what) {
  const Where w{"(memory)"};
  std::size_t size = 0;
  for (const Member& m : contact_members()) size += H5Tget_size(m.*type);
  Id t(check(H5Tcreate(H5T_COMPOUND, size), w, std::string("create the ") + what));
  std::size_t offset = 0;
  for (const Member& m : contact_members()) {
    check_status(H5Tinsert(t, m.name, offset, m.*type), w, std::string("build the ") + what);
    offset += H5Tget_size(m.*type);
  }
  return t;
}

}  // namespace

Id contact_file_type() {
  return packed_contact_type(&Member::ftype, "contact file type");
}

Id contact_packed_native_type() {
  return packed_contact_type(&Member::mtype, "packed contact type");
}

void pack_contacts(std::span<const Contact> c, std::vector<unsigned char>& out) {
  // Member offsets and sizes, looked up once (HDF5 calls are far too slow
  // for a per-contact loop).
  struct Field {
    std::size_t offset, size;
  };
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    for (const Member& m : contact_members()) f.push_back({m.offset, H5Tget_size(m.mtype)});
    return f;
  }();
  static const std::size_t row = [] {
    std::size_t s = 0;
    for (const Field& f : fields) s += f.size;
    return s;
  }();
  if (out.size() < c.size() * row) out.resize(c.size() * row);
  unsigned char* p = out.data();
  for (const Contact& k : c) {
    const auto* src = reinterpret_cast<const unsigned char*>(&k);
    for (const Field& f : fields) {
      std::memcpy(p, src + f.offset, f.size);
      p += f.size;
    }
  }
}

void check_contact_type(hid_t dset, const std::string& name, const Where& w) {
  // HDF5 converts compounds member by member by name and silently leaves
  // members missing from the file untouched, so check them all.
  Id t(check(H5Dget_type(dset), w, "read the type of " + name));
  if (H5Tget_class(t) != H5T_COMPOUND) fail(w, name + " is not a contact table");
  for (const Member& m : contact_members()) {
    if (H5Tget_member_index(t, m.name) < 0) {
      fail(w, name + " lacks the contact field '" + m.name + "' (not a rubble file?)");
    }
  }
}

}  // namespace rubble::h5
