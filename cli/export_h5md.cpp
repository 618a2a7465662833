// export_h5md.cpp — a record's frames as an H5MD 1.1 file (the HDF5 layout
// for particle trajectories that OVITO, MDAnalysis and pyh5md read;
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
// The H5MD structure is written with HDF5's C API directly: the engine's
// HDF5 helpers are internal to the engine and write their own schema.
#include "export_h5md.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rubble/error.hpp"

namespace rubble::cli {

namespace {

// Owns one HDF5 identifier.
class Id {
 public:
  Id(hid_t id, const std::string& file, const std::string& what) : id_(id) {
    if (id_ < 0) throw Error(file + ": cannot " + what);
  }
  ~Id() {
    if (id_ < 0) return;
    switch (H5Iget_type(id_)) {
      case H5I_FILE:
        H5Fclose(id_);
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
        H5Oclose(id_);  // groups and datasets
    }
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id_; }  // NOLINT: handles pass straight to H5 calls

 private:
  hid_t id_;
};

class H5mdFile {
 public:
  explicit H5mdFile(const std::string& path, const std::string& label)
      : label_(label),
        file_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), label,
              "create the file (is the folder writable?)") {}

  hid_t file() const { return file_; }
  const std::string& label() const { return label_; }
  void ok(herr_t st, const std::string& what) const {
    if (st < 0) throw Error(label_ + ": cannot " + what);
  }

  void group(const std::string& name) {
    Id g(H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), label_,
         "create group " + name);
  }
  // Scalar or rank-1 attribute of a fixed numeric type.
  void attr_ints(const std::string& obj, const char* name, const std::vector<std::int32_t>& v,
                 bool scalar = false) {
    const hsize_t n = v.size();
    Id space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), label_, "space");
    Id a(H5Acreate_by_name(file_, obj.c_str(), name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                           H5P_DEFAULT),
         label_, std::string("create attribute ") + obj + "/" + name);
    ok(H5Awrite(a, H5T_NATIVE_INT32, v.data()), std::string("write attribute ") + name);
  }
  void attr_double(const std::string& obj, const char* name, double v) {
    Id space(H5Screate(H5S_SCALAR), label_, "space");
    Id a(H5Acreate_by_name(file_, obj.c_str(), name, H5T_IEEE_F64LE, space, H5P_DEFAULT,
                           H5P_DEFAULT, H5P_DEFAULT),
         label_, std::string("create attribute ") + obj + "/" + name);
    ok(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), std::string("write attribute ") + name);
  }
  // Fixed-length strings (author, creator, boundary: the spec asks for
  // fixed length), one (scalar) or several (rank 1).
  void attr_fixed(const std::string& obj, const char* name, const std::vector<std::string>& v,
                  bool scalar) {
    std::size_t len = 1;
    for (const std::string& s : v) len = std::max(len, s.size() + 1);
    std::vector<char> buf(len * v.size(), '\0');
    for (std::size_t i = 0; i < v.size(); ++i) std::copy(v[i].begin(), v[i].end(), &buf[i * len]);
    Id type(H5Tcopy(H5T_C_S1), label_, "string type");
    ok(H5Tset_size(type, len), "string size");
    ok(H5Tset_strpad(type, H5T_STR_NULLTERM), "string padding");
    const hsize_t n = v.size();
    Id space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), label_, "space");
    Id a(H5Acreate_by_name(file_, obj.c_str(), name, type, space, H5P_DEFAULT, H5P_DEFAULT,
                           H5P_DEFAULT),
         label_, std::string("create attribute ") + obj + "/" + name);
    ok(H5Awrite(a, type, buf.data()), std::string("write attribute ") + name);
  }
  // A scalar variable-length ASCII string (the units module's `unit` and
  // `system`).
  void attr_vlen(const std::string& obj, const char* name, const std::string& v) {
    Id type(H5Tcopy(H5T_C_S1), label_, "string type");
    ok(H5Tset_size(type, H5T_VARIABLE), "string size");
    ok(H5Tset_cset(type, H5T_CSET_ASCII), "string charset");
    Id space(H5Screate(H5S_SCALAR), label_, "space");
    Id a(H5Acreate_by_name(file_, obj.c_str(), name, type, space, H5P_DEFAULT, H5P_DEFAULT,
                           H5P_DEFAULT),
         label_, std::string("create attribute ") + obj + "/" + name);
    const char* p = v.c_str();
    ok(H5Awrite(a, type, &p), std::string("write attribute ") + name);
  }
  // A dataset of shape `dims` written whole (time-independent elements).
  void dataset(const std::string& name, hid_t ftype, hid_t mtype, std::vector<hsize_t> dims,
               const void* data) {
    Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), label_,
             "space");
    Id d(H5Dcreate2(file_, name.c_str(), ftype, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
         label_, "create dataset " + name);
    ok(H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
  }
  void link(const std::string& target, const std::string& name) {
    ok(H5Lcreate_hard(file_, target.c_str(), file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
       "link " + name + " to " + target);
  }

 private:
  std::string label_;
  Id file_;
};

// A time-dependent `value` dataset: rows of shape `row`, the first (and
// for padded tuple lists the second) dimension extendible, one frame per
// chunk, shuffled and deflated.
class Series {
 public:
  Series(H5mdFile& f, const std::string& name, hid_t ftype, hid_t mtype, std::vector<hsize_t> row,
         bool grow_second = false, const void* fill = nullptr)
      : f_(f), name_(name), mtype_(mtype), row_(std::move(row)) {
    std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{1};
    for (std::size_t k = 0; k < row_.size(); ++k) {
      dims.push_back(row_[k]);
      max.push_back(grow_second && k == 0 ? H5S_UNLIMITED : row_[k]);
      chunk.push_back(std::max<hsize_t>(1, grow_second && k == 0 ? 1024 : row_[k]));
    }
    if (row_.empty()) chunk[0] = 1024;
    Id dcpl(H5Pcreate(H5P_DATASET_CREATE), f.label(), "property list");
    f.ok(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "set chunks");
    if (!row_.empty()) {
      f.ok(H5Pset_shuffle(dcpl), "shuffle");
      f.ok(H5Pset_deflate(dcpl, 1), "deflate");
    }
    if (fill) f.ok(H5Pset_fill_value(dcpl, mtype, fill), "set the fill value");
    Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()), f.label(),
             "space");
    dset_ = H5Dcreate2(f.file(), name.c_str(), ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    f.ok(dset_ < 0 ? -1 : 0, "create dataset " + name);
  }
  ~Series() {
    if (dset_ >= 0) H5Dclose(dset_);
  }
  Series(const Series&) = delete;
  Series& operator=(const Series&) = delete;

  // Appends one row; `second` > row[0] grows the second dimension first.
  void append(const void* data, hsize_t second = 0) {
    std::vector<hsize_t> dims{rows_ + 1}, start{rows_}, count{1};
    for (std::size_t k = 0; k < row_.size(); ++k) {
      if (k == 0 && second > row_[0]) row_[0] = second;
      dims.push_back(row_[k]);
      start.push_back(0);
      count.push_back(k == 0 && second > 0 ? second : row_[k]);
    }
    f_.ok(H5Dset_extent(dset_, dims.data()), "extend " + name_);
    ++rows_;
    // An empty tuple list: the new row holds only fill values.
    if (std::find(count.begin(), count.end(), hsize_t{0}) != count.end()) return;
    Id file_space(H5Dget_space(dset_), f_.label(), "space of " + name_);
    f_.ok(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          "select a row of " + name_);
    Id mem(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), f_.label(),
           "space");
    f_.ok(H5Dwrite(dset_, mtype_, mem, file_space, H5P_DEFAULT, data), "write " + name_);
  }

 private:
  H5mdFile& f_;
  std::string name_;
  hid_t mtype_;
  std::vector<hsize_t> row_;
  hid_t dset_ = -1;
  hsize_t rows_ = 0;
};

std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(2 * a.size());
  for (std::size_t p = 0; p < a.size(); ++p) {
    out[2 * p] = a[p];
    out[2 * p + 1] = b[p];
  }
  return out;
}

}  // namespace

namespace {

void write_structure(const RecordReader& rec, const std::string& tmp, const std::string& path,
                     int every, const std::string& author) {
  {
    H5mdFile f(tmp, path);
    const RecordStatic& st = rec.statics();
    const auto n = static_cast<hsize_t>(st.radius.size());
    const FrameFields fields = rec.fields();

    // The h5md group: versions of the specification, the author, the program.
    f.group("/h5md");
    f.attr_ints("/h5md", "version", {1, 1});
    f.group("/h5md/author");
    f.attr_fixed("/h5md/author", "name", {author}, true);
    f.group("/h5md/creator");
    f.attr_fixed("/h5md/creator", "name", {"rubble"}, true);
    f.attr_fixed("/h5md/creator", "version", {RUBBLE_VERSION}, true);
    f.group("/h5md/modules");
    f.group("/h5md/modules/units");
    f.attr_ints("/h5md/modules/units", "version", {1, 0});
    f.attr_vlen("/h5md/modules/units", "system", "SI");

    // One particle group with every particle; an open 2D system.
    const std::string g = "/particles/all";
    f.group("/particles");
    f.group(g);
    f.group(g + "/box");
    f.attr_ints(g + "/box", "dimension", {2}, true);
    f.attr_fixed(g + "/box", "boundary", {"none", "none"}, false);
    f.dataset(g + "/mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, st.mass.data());
    f.attr_vlen(g + "/mass", "unit", "kg");
    f.dataset(g + "/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, st.radius.data());
    f.attr_vlen(g + "/radius", "unit", "m");
    f.dataset(g + "/species", H5T_STD_I32LE, H5T_NATIVE_INT32, {n}, st.material.data());

    // Time-dependent elements: `value` and position's step and time, linked
    // into every other element (all are sampled at the same frames).
    struct Element {
      std::string name, unit;
      std::vector<hsize_t> row;
      hid_t ftype, mtype;
    };
    std::vector<Element> elements = {
        {"position", "m", {n, 2}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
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
    std::vector<std::unique_ptr<Series>> values;
    for (const Element& e : elements) {
      f.group(g + "/" + e.name);
      values.push_back(
          std::make_unique<Series>(f, g + "/" + e.name + "/value", e.ftype, e.mtype, e.row));
    }
    const std::string pos = g + "/position";
    Series step(f, pos + "/step", H5T_STD_I64LE, H5T_NATIVE_INT64, {});
    Series time(f, pos + "/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});

    // The contact pairs as a time-dependent tuple list of particles/all.
    std::unique_ptr<Series> pairs;
    const std::string conn = "/connectivity/contacts";
    if (fields.contacts) {
      f.group("/connectivity");
      f.group(conn);
      const std::int32_t fill = -1;
      pairs = std::make_unique<Series>(f, conn + "/value", H5T_STD_I32LE, H5T_NATIVE_INT32,
                                       std::vector<hsize_t>{0, 2}, true, &fill);
    }

    const double rmax = n > 0 ? *std::max_element(st.radius.begin(), st.radius.end()) : 0;
    for (int k = 0; k < rec.frame_count(); k += every) {
      const RecordFrame fr = rec.frame(k);
      step.append(&fr.step);
      time.append(&fr.time);
      const auto [xlo, xhi] = std::minmax_element(fr.x.begin(), fr.x.end());
      const auto [ylo, yhi] = std::minmax_element(fr.y.begin(), fr.y.end());
      const double edges[2] = {*xhi - *xlo + 2 * rmax, *yhi - *ylo + 2 * rmax};
      values[0]->append(interleave(fr.x, fr.y).data());
      values[1]->append(interleave(fr.vx, fr.vy).data());
      values[2]->append(interleave(fr.fx, fr.fy).data());
      values[3]->append(fr.angle.data());
      values[4]->append(fr.omega.data());
      values[5]->append(fr.torque.data());
      values[6]->append(edges);
      std::size_t next = 7;
      if (fields.stress) values[next++]->append(fr.stress.data());  // sxx sxy syx syy = [2][2]
      if (fields.coordination) values[next++]->append(fr.coordination.data());
      if (pairs) {
        std::vector<std::int32_t> ij;
        for (const Contact& c : fr.contacts) {
          ij.push_back(c.i);
          ij.push_back(c.j);
        }
        pairs->append(ij.data(), fr.contacts.size());
      }
    }
    f.attr_vlen(pos + "/time", "unit", "s");
    for (std::size_t e = 0; e < elements.size(); ++e) {
      const std::string el = g + "/" + elements[e].name;
      if (!elements[e].unit.empty()) f.attr_vlen(el + "/value", "unit", elements[e].unit);
      if (elements[e].name == "position") continue;
      f.link(pos + "/step", el + "/step");
      f.link(pos + "/time", el + "/time");
    }
    if (pairs) {
      f.link(pos + "/step", conn + "/step");
      f.link(pos + "/time", conn + "/time");
      hobj_ref_t ref;
      f.ok(H5Rcreate(&ref, f.file(), g.c_str(), H5R_OBJECT, -1), "reference " + g);
      Id space(H5Screate(H5S_SCALAR), path, "space");
      Id cg(H5Gopen2(f.file(), conn.c_str(), H5P_DEFAULT), path, "open " + conn);
      Id a(H5Acreate2(cg, "particles_group", H5T_STD_REF_OBJ, space, H5P_DEFAULT, H5P_DEFAULT),
           path, "create attribute particles_group");
      f.ok(H5Awrite(a, H5T_STD_REF_OBJ, &ref), "write attribute particles_group");
    }

    // What the record knew beyond the trajectory (application-specific).
    const RecordMeta& meta = rec.meta();
    const std::string p = "/parameters/rubble";
    f.group("/parameters");
    f.group(p);
    f.attr_vlen(p, "source_record", rec.path());
    f.attr_vlen(p, "scenario_name", meta.scenario_name);
    f.attr_vlen(p, "scenario_text", meta.scenario_text);
    f.attr_double(p, "dt", meta.world.dt);
    f.attr_double(p, "units.l0", meta.units.l0);
    f.attr_double(p, "units.t0", meta.units.t0);
    f.attr_double(p, "units.v0", meta.units.v0);
    f.attr_double(p, "units.sigma0", meta.units.sigma0);
    f.attr_double(p, "units.m_bar", meta.units.m_bar);
    f.attr_double(p, "units.g_bar", meta.units.g_bar);
    f.ok(H5Fflush(f.file(), H5F_SCOPE_GLOBAL), "flush");
  }
}

}  // namespace

void write_h5md(const RecordReader& rec, const std::string& path, int every,
                const std::string& author) {
  const std::string tmp = path + ".partial";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages replace HDF5's
  std::error_code ec;
  try {
    write_structure(rec, tmp, path, every, author);
  } catch (...) {
    std::filesystem::remove(tmp, ec);  // a failed export leaves no half file
    throw;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path + ": cannot rename into place: " + ec.message());
  }
}

}  // namespace rubble::cli
