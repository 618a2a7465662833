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
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/format.hpp"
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
  o << "    </Grid>\n  </Domain>\n</Xdmf>\n";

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
