// h5md.cpp — a record's frames as an H5MD 1.1 file (the HDF5 layout for
// particle trajectories that OVITO, MDAnalysis and pyh5md read;
// https://www.nongnu.org/h5md/h5md.html, with the `units` module).
//
// Layout (N particles, F exported frames, D = 2):
//   /h5md                    version = [1, 1]; author (name), creator (name, version),
//                            modules/units (version [1, 0], system "SI")
//   /particles/all/box       dimension = 2, boundary = ["none", "none"]; edges: the
//                            frame's bounding box (placeholders: the system is open)
//   /particles/all/position  step (int64 [F]), time (float64 [F], "s"), value [F][N][2] "m"
//   velocity, force          value [F][N][2]; angle, omega, torque value [F][N];
//                            stress value [F][N][2][2], coordination [F][N] when recorded;
//                            step and time of every element hard links to position's
//   mass, radius, species    time-independent [N]
//   /connectivity/contacts   the touching pairs (records with contacts): value
//                            int32 [F][Cmax][2], padded with the fill value -1
//   /parameters/rubble       the scenario and the nondimensional units of the record
// The file is in HDF5's default format (not the records' latest one) so that
// readers built on older HDF5 libraries open it; names are fixed-length and
// units variable-length ASCII strings, as the specification asks.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "rubble/error.hpp"
#include "rubble/export.hpp"

namespace rubble {

namespace {

// int32 attributes: a scalar or a list (versions, dimension).
void attr_ints(hid_t obj, const char* name, const std::vector<std::int32_t>& v, bool scalar,
               const h5::Where& w) {
  h5::write_attr_raw(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT32, v.data(), v.size(), scalar, w);
}

// Fixed-length strings (author, creator, boundary: the specification asks
// for fixed length), one (scalar) or several (rank 1).
void attr_fixed(hid_t obj, const char* name, const std::vector<std::string>& v, bool scalar,
                const h5::Where& w) {
  std::size_t len = 1;
  for (const std::string& s : v) len = std::max(len, s.size() + 1);
  std::vector<char> buf(len * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) std::copy(v[i].begin(), v[i].end(), &buf[i * len]);
  const h5::Id type = h5::fixed_string_type(len, w);
  h5::write_attr_raw(obj, name, type, type, buf.data(), v.size(), scalar, w);
}

// A scalar variable-length ASCII string (the units module's `unit` and
// `system`, the parameters).
void attr_text(hid_t obj, const char* name, const std::string& v, const h5::Where& w) {
  const h5::Id type = h5::string_type(w, H5T_CSET_ASCII);
  const char* p = v.c_str();
  h5::write_attr_raw(obj, name, type, type, &p, 1, true, w);
}

// The `unit` of the object at `path`.
void unit_of(hid_t file, const std::string& path, const std::string& unit, const h5::Where& w) {
  const h5::Id obj(h5::check(H5Oopen(file, path.c_str(), H5P_DEFAULT), w, "open " + path));
  attr_text(obj, "unit", unit, w);
}

// The contact pairs of every frame: a time-dependent tuple list, rows of
// Cmax pairs that grow to the largest frame's count, padded with -1 (one
// frame and 1024 pairs per chunk).
class PairList {
 public:
  PairList(hid_t file, const std::string& name, const h5::Where& w) : name_(name), w_(w) {
    const hsize_t dims[3] = {0, 0, 2}, max[3] = {H5S_UNLIMITED, H5S_UNLIMITED, 2};
    const hsize_t chunk[3] = {1, 1024, 2};
    const h5::Id dcpl = h5::chunked_plist(chunk, true, w);
    const std::int32_t fill = -1;
    h5::check_status(H5Pset_fill_value(dcpl, H5T_NATIVE_INT32, &fill), w, "set the fill value");
    const h5::Id space(h5::check(H5Screate_simple(3, dims, max), w, "create a dataspace"));
    dset_ = h5::Id(h5::check(
        H5Dcreate2(file, name.c_str(), H5T_STD_I32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), w,
        "create dataset " + name));
  }

  // Appends one frame's pairs (i0, j0, i1, j1, ...).
  void append(const std::vector<std::int32_t>& ij) {
    const hsize_t pairs = ij.size() / 2;
    cmax_ = std::max(cmax_, pairs);
    const hsize_t dims[3] = {rows_ + 1, cmax_, 2}, start[3] = {rows_, 0, 0};
    const hsize_t count[3] = {1, pairs, 2};
    h5::check_status(H5Dset_extent(dset_, dims), w_, "extend " + name_);
    ++rows_;
    // A frame without contacts: its row holds only fill values.
    if (pairs == 0) return;
    const h5::Id file_space(h5::check(H5Dget_space(dset_), w_, "get the dataspace of " + name_));
    h5::check_status(
        H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr), w_,
        "select a row of " + name_);
    const h5::Id mem(h5::check(H5Screate_simple(3, count, nullptr), w_, "create a dataspace"));
    h5::check_status(H5Dwrite(dset_, H5T_NATIVE_INT32, mem, file_space, H5P_DEFAULT, ij.data()), w_,
                     "write " + name_);
  }

 private:
  std::string name_;
  h5::Where w_;
  h5::Id dset_;
  hsize_t rows_ = 0, cmax_ = 0;
};

std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(2 * a.size());
  for (std::size_t p = 0; p < a.size(); ++p) {
    out[2 * p] = a[p];
    out[2 * p + 1] = b[p];
  }
  return out;
}

// A time-dependent element: its `value` rows, unit and types.
struct Element {
  std::string name, unit;
  std::vector<hsize_t> row;
  hid_t ftype, mtype;
};

int write_file(const RecordReader& rec, const std::string& tmp, int every,
               const std::string& author, const h5::Where& w) {
  const h5::Id file = h5::create_file(tmp, w, h5::FileFormat::kDefault);
  const RecordStatic& st = rec.statics();
  const auto n = static_cast<hsize_t>(st.radius.size());
  const FrameFields fields = rec.fields();

  // The h5md group: versions of the specification, the author, the program.
  {
    const h5::Id h5md = h5::create_group(file, "/h5md", w);
    attr_ints(h5md, "version", {1, 1}, false, w);
    const h5::Id who = h5::create_group(file, "/h5md/author", w);
    attr_fixed(who, "name", {author}, true, w);
    const h5::Id creator = h5::create_group(file, "/h5md/creator", w);
    attr_fixed(creator, "name", {"rubble"}, true, w);
    attr_fixed(creator, "version", {RUBBLE_VERSION}, true, w);
    const h5::Id modules = h5::create_group(file, "/h5md/modules", w);
    const h5::Id units = h5::create_group(file, "/h5md/modules/units", w);
    attr_ints(units, "version", {1, 0}, false, w);
    attr_text(units, "system", "SI", w);
  }

  // One particle group with every particle; an open 2D system.
  const std::string g = "/particles/all";
  h5::create_group(file, "/particles", w);
  h5::create_group(file, g, w);
  {
    const h5::Id box = h5::create_group(file, g + "/box", w);
    attr_ints(box, "dimension", {2}, true, w);
    attr_fixed(box, "boundary", {"none", "none"}, false, w);
  }
  h5::write_array(file, g + "/mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, st.mass.data(), n, w);
  unit_of(file, g + "/mass", "kg", w);
  h5::write_array(file, g + "/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, st.radius.data(), n, w);
  unit_of(file, g + "/radius", "m", w);
  h5::write_array(file, g + "/species", H5T_STD_I32LE, H5T_NATIVE_INT32, st.material.data(), n, w);

  // Time-dependent elements: `value` (one frame per chunk, shuffled and
  // deflated) and position's step and time, linked into every other element
  // (all are sampled at the same frames).
  std::vector<Element> elements = {{"position", "m", {n, 2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"velocity", "m s-1", {n, 2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"force", "N", {n, 2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"angle", "rad", {n}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"omega", "rad s-1", {n}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"torque", "N m", {n}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                                   {"box/edges", "m", {2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE}};
  if (fields.stress) {
    elements.push_back({"stress", "N m-1", {n, 2, 2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE});
  }
  if (fields.coordination) {
    elements.push_back({"coordination", "", {n}, H5T_STD_I32LE, H5T_NATIVE_INT32});
  }
  std::vector<h5::Appendable> values(elements.size());
  for (std::size_t e = 0; e < elements.size(); ++e) {
    h5::create_group(file, g + "/" + elements[e].name, w);
    values[e].create(file, g + "/" + elements[e].name + "/value", elements[e].ftype,
                     elements[e].mtype, elements[e].row, 1, true, w);
  }
  // Scalar rows: 1024 frames per chunk, not compressed.
  const std::string pos = g + "/position";
  h5::Appendable step, time;
  step.create(file, pos + "/step", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, 1024, false, w);
  time.create(file, pos + "/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, 1024, false, w);

  // The contact pairs as a time-dependent tuple list of particles/all.
  std::vector<PairList> pairs;
  const std::string conn = "/connectivity/contacts";
  if (fields.contacts) {
    h5::create_group(file, "/connectivity", w);
    h5::create_group(file, conn, w);
    pairs.emplace_back(file, conn + "/value", w);
  }

  const double rmax = n > 0 ? *std::max_element(st.radius.begin(), st.radius.end()) : 0;
  int written = 0;
  for (int k = 0; k < rec.frame_count(); k += every) {
    const RecordFrame fr = rec.frame(k);
    step.append(&fr.step, 1, w);
    time.append(&fr.time, 1, w);
    const auto [xlo, xhi] = std::minmax_element(fr.x.begin(), fr.x.end());
    const auto [ylo, yhi] = std::minmax_element(fr.y.begin(), fr.y.end());
    const double edges[2] = {*xhi - *xlo + 2 * rmax, *yhi - *ylo + 2 * rmax};
    values[0].append(interleave(fr.x, fr.y).data(), 1, w);
    values[1].append(interleave(fr.vx, fr.vy).data(), 1, w);
    values[2].append(interleave(fr.fx, fr.fy).data(), 1, w);
    values[3].append(fr.angle.data(), 1, w);
    values[4].append(fr.omega.data(), 1, w);
    values[5].append(fr.torque.data(), 1, w);
    values[6].append(edges, 1, w);
    std::size_t next = 7;
    // Stress rows sxx sxy syx syy are the [2][2] of each particle.
    if (fields.stress) values[next++].append(fr.stress.data(), 1, w);
    if (fields.coordination) values[next++].append(fr.coordination.data(), 1, w);
    if (!pairs.empty()) {
      std::vector<std::int32_t> ij;
      for (const Contact& c : fr.contacts) {
        ij.push_back(c.i);
        ij.push_back(c.j);
      }
      pairs.front().append(ij);
    }
    ++written;
  }
  unit_of(file, pos + "/time", "s", w);
  // Hard links: every element is sampled at position's steps and times.
  const auto share_clock = [&](const std::string& el) {
    for (const char* c : {"/step", "/time"}) {
      h5::check_status(
          H5Lcreate_hard(file, (pos + c).c_str(), file, (el + c).c_str(), H5P_DEFAULT, H5P_DEFAULT),
          w, "link " + el + c + " to " + pos + c);
    }
  };
  for (const Element& e : elements) {
    const std::string el = g + "/" + e.name;
    if (!e.unit.empty()) unit_of(file, el + "/value", e.unit, w);
    if (e.name != "position") share_clock(el);
  }
  if (!pairs.empty()) {
    share_clock(conn);
    hobj_ref_t ref;
    h5::check_status(H5Rcreate(&ref, file, g.c_str(), H5R_OBJECT, -1), w, "reference " + g);
    const h5::Id cg = h5::open_group(file, conn, w, "just written");
    h5::write_attr_raw(cg, "particles_group", H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, &ref, 1, true, w);
  }

  // What the record knew beyond the trajectory (application-specific).
  const RecordMeta& meta = rec.meta();
  h5::create_group(file, "/parameters", w);
  const h5::Id p = h5::create_group(file, "/parameters/rubble", w);
  attr_text(p, "source_record", rec.path(), w);
  attr_text(p, "scenario_name", meta.scenario_name, w);
  attr_text(p, "scenario_text", meta.scenario_text, w);
  h5::write_attr(p, "dt", meta.world.dt, w);
  h5::write_attr(p, "units.l0", meta.units.l0, w);
  h5::write_attr(p, "units.t0", meta.units.t0, w);
  h5::write_attr(p, "units.v0", meta.units.v0, w);
  h5::write_attr(p, "units.sigma0", meta.units.sigma0, w);
  h5::write_attr(p, "units.m_bar", meta.units.m_bar, w);
  h5::write_attr(p, "units.g_bar", meta.units.g_bar, w);
  h5::check_status(H5Fflush(file, H5F_SCOPE_GLOBAL), w, "flush");
  return written;
}

}  // namespace

int write_h5md(const RecordReader& rec, const std::string& path, int every,
               const std::string& author) {
  if (every < 1) throw Error(path + ": every = " + std::to_string(every) + ": must be >= 1");
  const std::string tmp = path + ".partial";
  std::error_code ec;
  int written = 0;
  try {
    written = write_file(rec, tmp, every, author, h5::Where{path});
  } catch (...) {
    std::filesystem::remove(tmp, ec);  // a failed export leaves no half file
    throw;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path + ": cannot rename into place: " + ec.message());
  }
  return written;
}

}  // namespace rubble
