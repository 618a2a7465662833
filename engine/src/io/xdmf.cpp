// xdmf.cpp — the XDMF sidecar of a record, so ParaView (Xdmf reader) opens
// the particle frames without rubble's code.
//
// One temporal collection of Uniform grids, one per frame: Polyvertex
// topology (one vertex per particle), X_Y geometry and Node attributes, each
// a HyperSlab of one row of the (F, N) datasets in the record. Nothing is
// copied: the .xmf holds only light XML. Only plain HDF and HyperSlab data
// items are used (no Function items, which some ParaView versions mishandle
// across time steps); a velocity vector can be rebuilt in ParaView with the
// Calculator filter: vx*iHat + vy*jHat.
//
// The contact network (records with contacts) is a second temporal
// collection: per frame a Polyline grid, one two-node segment per contact
// between the partners' centres (the same position hyperslabs as the
// particles), with cell arrays of the contact's forces and failure bits.
// XDMF cannot address the members of the record's compound contact table,
// so those columns are copied, once, into plain datasets of a companion file
// <stem>.contacts.h5 beside the .xmf (rows in the record's order).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/format.hpp"
#include "io/h5.hpp"
#include "io/record_layout.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {

namespace fs = std::filesystem;

namespace {

// Escapes the characters XML reserves in attribute values and text.
std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Row k of an (F, N) dataset, or component c of row k of an (F, N, C)
// dataset (components > 0), as an XDMF HyperSlab data item of N values.
void hyperslab(std::ostream& o, const std::string& indent, const std::string& h5ref,
               const std::string& dataset, int k, int frames, int n, const char* number_type,
               int precision, int components = 0, int c = 0) {
  o << indent << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n
    << "\" Type=\"HyperSlab\">\n";
  // Rows of the selection: start, stride, count (one entry per dimension).
  if (components > 0) {
    o << indent << "  <DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 " << c
      << "  1 1 1  1 " << n << " 1</DataItem>\n";
  } else {
    o << indent << "  <DataItem Dimensions=\"3 2\" Format=\"XML\">" << k << " 0  1 1  1 " << n
      << "</DataItem>\n";
  }
  o << indent << "  <DataItem Dimensions=\"" << frames << " " << n;
  if (components > 0) o << " " << components;
  o << "\" NumberType=\"" << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">"
    << h5ref << ":" << dataset << "</DataItem>\n";
  o << indent << "</DataItem>\n";
}

// How the .xmf names the record: relative to the .xmf's folder, so the
// pair can be moved together.
std::string record_reference(const std::string& record_path, const std::string& xmf_path) {
  std::error_code ec;
  const fs::path rec = fs::weakly_canonical(fs::absolute(record_path, ec), ec);
  const fs::path dir = fs::weakly_canonical(fs::absolute(xmf_path, ec), ec).parent_path();
  fs::path rel = rec.lexically_relative(dir);
  if (rel.empty()) rel = rec;
  return rel.generic_string();
}

// The contact companion of an .xmf: "views/run.xmf" -> "views/run.contacts.h5".
std::string contacts_path(const std::string& xmf_path) {
  const std::string ext = ".xmf";
  std::string stem = xmf_path;
  if (stem.size() > ext.size() && stem.compare(stem.size() - ext.size(), ext.size(), ext) == 0) {
    stem.resize(stem.size() - ext.size());
  }
  return stem + ".contacts.h5";
}

// The columns of every frame's contacts, concatenated in frame order: frame
// k's rows are offset[k] .. offset[k] + count[k] - 1 (as in the record).
struct ContactColumns {
  std::vector<std::int32_t> pairs;  // (C x 2) i, j
  std::vector<double> fn, ft, mr;   // (C)
  std::vector<std::int32_t> flags, sliding, rolling;
  std::vector<std::int64_t> offset, count;  // (F)
};

ContactColumns contact_columns(const RecordReader& record) {
  ContactColumns c;
  for (int k = 0; k < record.frame_count(); ++k) {
    const RecordFrame fr = record.frame(k);
    c.offset.push_back(static_cast<std::int64_t>(c.fn.size()));
    c.count.push_back(static_cast<std::int64_t>(fr.contacts.size()));
    for (const Contact& ct : fr.contacts) {
      c.pairs.push_back(ct.i);
      c.pairs.push_back(ct.j);
      c.fn.push_back(ct.fn);
      c.ft.push_back(ct.ft);
      c.mr.push_back(ct.mr);
      c.flags.push_back(static_cast<std::int32_t>(ct.flags));
      c.sliding.push_back((ct.flags & kSliding) ? 1 : 0);
      c.rolling.push_back((ct.flags & kRolling) ? 1 : 0);
    }
  }
  return c;
}

// One column as a (rows x width) dataset, chunked and deflated (a run's
// contact table is large and compresses well).
template <class T>
void write_column(hid_t file, const char* name, const std::vector<T>& v, hsize_t width,
                  const char* unit, const h5::Where& w) {
  h5::Appendable a;
  std::vector<hsize_t> row;
  if (width > 1) row.push_back(width);
  a.create(file, name, h5::file_type<T>(), h5::native_type<T>(), row, 4096, true, w);
  if (!v.empty()) a.append(v.data(), v.size() / width, w);
  a.close();
  h5::write_unit(file, name, unit, w);
}

// Writes the companion file under a temporary name and renames it.
void write_contact_file(const std::string& path, const std::string& record_ref,
                        const ContactColumns& c) {
  h5::silence_errors();
  const std::string tmp = path + ".partial";
  const h5::Where w{path};
  {
    h5::Id f = h5::create_file(tmp, w);
    h5::write_attr(f, "format", std::string("rubble-xdmf-contacts"), w);
    h5::write_attr(f, "format_version", std::int64_t{1}, w);
    h5::write_attr(f, "record", record_ref, w);
    write_column(f, "pairs", c.pairs, 2, "1", w);
    write_column(f, "fn", c.fn, 1, "N", w);
    write_column(f, "ft", c.ft, 1, "N", w);
    write_column(f, "mr", c.mr, 1, "N m", w);
    write_column(f, "flags", c.flags, 1, "1", w);
    write_column(f, "sliding", c.sliding, 1, "1", w);
    write_column(f, "rolling", c.rolling, 1, "1", w);
    write_column(f, "offset", c.offset, 1, "1", w);
    write_column(f, "count", c.count, 1, "1", w);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot rename into place");
  }
}

// Rows [offset, offset + count) of a (rows) or (rows x 2) dataset.
void row_slab(std::ostream& o, const std::string& indent, const std::string& ref,
              const char* dataset, std::int64_t offset, std::int64_t count, std::int64_t rows,
              bool pairs, const char* number_type, int precision) {
  o << indent << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << count << (pairs ? " 2" : "")
    << "\" Type=\"HyperSlab\">\n";
  if (pairs) {
    o << indent << "  <DataItem Dimensions=\"3 2\" Format=\"XML\">" << offset << " 0  1 1  "
      << count << " 2</DataItem>\n";
  } else {
    o << indent << "  <DataItem Dimensions=\"3 1\" Format=\"XML\">" << offset << " 1 " << count
      << "</DataItem>\n";
  }
  o << indent << "  <DataItem Dimensions=\"" << rows << (pairs ? " 2" : "") << "\" NumberType=\""
    << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << ref << ":/"
    << dataset << "</DataItem>\n";
  o << indent << "</DataItem>\n";
}

// The "contacts" temporal collection: frame k's contacts as two-node
// polylines over frame k's particle positions.
void contact_grids(std::ostream& o, const std::string& h5ref, const std::string& cref,
                   const ContactColumns& c, const std::vector<double>& times,
                   const std::vector<std::int64_t>& steps, int n) {
  const int frames = static_cast<int>(c.offset.size());
  const auto rows = static_cast<std::int64_t>(c.fn.size());
  o << "    <Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (int k = 0; k < frames; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const std::int64_t off = c.offset[kk], cnt = c.count[kk];
    const std::string in = "        ";
    o << "      <Grid Name=\"contacts step " << steps[kk] << "\" GridType=\"Uniform\">\n"
      << in << "<Time Value=\"" << number(times[kk]) << "\"/>\n"
      << in << "<Topology TopologyType=\"Polyline\" NumberOfElements=\"" << cnt
      << "\" NodesPerElement=\"2\"";
    if (cnt == 0) {
      // No segments: a topology without data (a zero-length hyperslab makes
      // ParaView's reader complain) and no cell arrays.
      o << "/>\n";
    } else {
      o << ">\n";
      row_slab(o, in + "  ", cref, "pairs", off, cnt, rows, true, "Int", 4);
      o << in << "</Topology>\n";
    }
    o << in << "<Geometry GeometryType=\"X_Y\">\n";
    hyperslab(o, in + "  ", h5ref, "/frames/x", k, frames, n, "Float", 8);
    hyperslab(o, in + "  ", h5ref, "/frames/y", k, frames, n, "Float", 8);
    o << in << "</Geometry>\n";
    const struct {
      const char* name;
      const char* type;
      int precision;
    } cells[] = {{"fn", "Float", 8},  {"ft", "Float", 8},    {"mr", "Float", 8},
                 {"flags", "Int", 4}, {"sliding", "Int", 4}, {"rolling", "Int", 4}};
    for (const auto& a : cells) {
      if (cnt == 0) break;
      o << in << "<Attribute Name=\"" << a.name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
      row_slab(o, in + "  ", cref, a.name, off, cnt, rows, false, a.type, a.precision);
      o << in << "</Attribute>\n";
    }
    o << "      </Grid>\n";
  }
  o << "    </Grid>\n";
}

}  // namespace

void write_xdmf(const std::string& record_path, const std::string& xmf_path) {
  const RecordReader record(record_path);
  const int n = static_cast<int>(record.statics().radius.size());
  const int frames = record.frame_count();
  const FrameFields fields = record.fields();
  const std::string h5ref = xml_escape(record_reference(record_path, xmf_path));

  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<!-- rubble record " << xml_escape(record.meta().scenario_name) << ": " << frames
    << " frames of " << n << " particles; schema: docs/hdf5-schema.md -->\n"
    << "<Xdmf Version=\"2.0\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::vector<double> times = record.times();
  const std::vector<std::int64_t> steps = record.steps();
  for (int k = 0; k < frames; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const std::string in = "        ";
    o << "      <Grid Name=\"step " << steps[kk] << "\" GridType=\"Uniform\">\n"
      << in << "<Time Value=\"" << number(times[kk]) << "\"/>\n"
      << in << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\"/>\n"
      << in << "<Geometry GeometryType=\"X_Y\">\n";
    hyperslab(o, in + "  ", h5ref, "/frames/x", k, frames, n, "Float", 8);
    hyperslab(o, in + "  ", h5ref, "/frames/y", k, frames, n, "Float", 8);
    o << in << "</Geometry>\n";
    o << in << "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << in << "  <DataItem Dimensions=\"" << n
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5ref
      << ":/static/radius</DataItem>\n"
      << in << "</Attribute>\n";
    for (const io::FrameArray& a : io::kFrameArrays) {
      const std::string name = a.name;
      if (name == "x" || name == "y") continue;
      o << in << "<Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      hyperslab(o, in + "  ", h5ref, a.path, k, frames, n, "Float", 8);
      o << in << "</Attribute>\n";
    }
    if (fields.coordination) {
      o << in << "<Attribute Name=\"coordination\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      hyperslab(o, in + "  ", h5ref, "/frames/coordination", k, frames, n, "Int", 4);
      o << in << "</Attribute>\n";
    }
    if (fields.stress) {
      // XDMF has no 2x2 tensor type: the four components as scalars.
      const char* names[4] = {"stress_xx", "stress_xy", "stress_yx", "stress_yy"};
      for (int c = 0; c < 4; ++c) {
        o << in << "<Attribute Name=\"" << names[c]
          << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
        hyperslab(o, in + "  ", h5ref, "/frames/stress", k, frames, n, "Float", 8, 4, c);
        o << in << "</Attribute>\n";
      }
    }
    o << "      </Grid>\n";
  }
  o << "    </Grid>\n";
  if (fields.contacts) {
    const std::string cpath = contacts_path(xmf_path);
    const ContactColumns c = contact_columns(record);
    write_contact_file(cpath, record_reference(record_path, cpath), c);
    contact_grids(o, h5ref, xml_escape(record_reference(cpath, xmf_path)), c, times, steps, n);
  }
  o << "  </Domain>\n</Xdmf>\n";

  // Written under a temporary name and renamed: a reader never sees half.
  const std::string tmp = xmf_path + ".partial";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(xmf_path + ": cannot create (is the folder writable?)");
    out << o.str();
    out.close();
    if (!out) throw Error(xmf_path + ": cannot write (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, xmf_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(xmf_path + ": cannot rename into place");
  }
}

}  // namespace rubble
