// text_export.cpp — a record's frames as text for particle tools (see
// rubble/export.hpp): a LAMMPS dump and extended XYZ, numbers with 17
// significant digits so that they read back bit for bit.
#include <algorithm>
#include <cstdio>
#include <string>

#include "io/text_file.hpp"
#include "rubble/error.hpp"
#include "rubble/export.hpp"

namespace rubble {

namespace {

// LAMMPS dump ("atom" custom columns): one snapshot per frame, the box the
// frame's bounding box grown by the largest radius (non-periodic: ff).
void dump_frame(std::FILE* f, const RecordFrame& fr, const RecordStatic& st) {
  const std::size_t n = fr.x.size();
  const double rmax = *std::max_element(st.radius.begin(), st.radius.end());
  const auto [xlo, xhi] = std::minmax_element(fr.x.begin(), fr.x.end());
  const auto [ylo, yhi] = std::minmax_element(fr.y.begin(), fr.y.end());
  std::fprintf(f, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\n",
               static_cast<long long>(fr.step), n);
  std::fprintf(f, "ITEM: BOX BOUNDS ff ff ff\n%.17g %.17g\n%.17g %.17g\n%.17g %.17g\n", *xlo - rmax,
               *xhi + rmax, *ylo - rmax, *yhi + rmax, -rmax, rmax);
  std::fprintf(f, "ITEM: ATOMS id type x y z vx vy vz fx fy fz radius omegaz mass\n");
  for (std::size_t p = 0; p < n; ++p) {
    std::fprintf(f, "%zu 1 %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g %.17g\n", p + 1,
                 fr.x[p], fr.y[p], fr.vx[p], fr.vy[p], fr.fx[p], fr.fy[p], st.radius[p],
                 fr.omega[p], st.mass[p]);
  }
}

// Extended XYZ (as OVITO and ASE read it): the count, a comment line with
// Properties= naming the columns, then one row per particle.
void xyz_frame(std::FILE* f, const RecordFrame& fr, const RecordStatic& st) {
  const std::size_t n = fr.x.size();
  std::fprintf(f,
               "%zu\nProperties=species:S:1:pos:R:3:velo:R:3:force:R:3:radius:R:1:omega:R:1 "
               "Time=%.17g Step=%lld pbc=\"F F F\"\n",
               n, fr.time, static_cast<long long>(fr.step));
  for (std::size_t p = 0; p < n; ++p) {
    std::fprintf(f, "P %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g\n", fr.x[p], fr.y[p],
                 fr.vx[p], fr.vy[p], fr.fx[p], fr.fy[p], st.radius[p], fr.omega[p]);
  }
}

using FrameWriter = void (*)(std::FILE*, const RecordFrame&, const RecordStatic&);

// Every `every`-th frame of rec through `frame` into path.
int write_text(const RecordReader& rec, const std::string& path, int every, FrameWriter frame) {
  if (every < 1) throw Error(path + ": every = " + std::to_string(every) + ": must be >= 1");
  io::TextFile out(path);
  int written = 0;
  for (int k = 0; k < rec.frame_count(); k += every) {
    frame(out.file(), rec.frame(k), rec.statics());
    ++written;
  }
  out.close();
  return written;
}

}  // namespace

int write_lammps_dump(const RecordReader& rec, const std::string& path, int every) {
  return write_text(rec, path, every, dump_frame);
}

int write_xyz(const RecordReader& rec, const std::string& path, int every) {
  return write_text(rec, path, every, xyz_frame);
}

}  // namespace rubble
