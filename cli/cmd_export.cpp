// cmd_export.cpp — `rubble export --format h5md|lammps-dump|xyz RECORD -o FILE`:
// a record's frames in the formats that particle viewers and analysis tools
// read (OVITO opens all three; LAMMPS reads the dump with read_dump/rerun;
// H5MD is written by export_h5md.cpp).
// The plane is z = 0; ids are 1-based in the dump (LAMMPS convention) and
// rows follow the record's particle order in both formats.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "export_h5md.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/record.hpp"

namespace rubble::cli {

namespace {

struct ExportOptions {
  std::string record, out, format, author;
  int every = 1;
  bool force = false;
};

// A text file written as <path>.partial and renamed by close(): a failed
// export leaves no half file under the final name.
class TextOut {
 public:
  explicit TextOut(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
    f_ = std::fopen(tmp_.c_str(), "w");
    if (!f_) throw Error(path_ + ": cannot create (is the folder writable?)");
  }
  ~TextOut() {
    if (f_) {
      std::fclose(f_);
      std::remove(tmp_.c_str());
    }
  }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;
  std::FILE* file() { return f_; }
  void close() {
    const bool bad = std::ferror(f_) != 0;
    const bool failed = std::fclose(f_) != 0;
    f_ = nullptr;
    std::error_code ec;
    if (bad || failed) {
      std::filesystem::remove(tmp_, ec);
      throw Error(path_ + ": write failed (disk full?)");
    }
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw Error(path_ + ": cannot rename into place: " + ec.message());
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

// LAMMPS dump ("atom" custom columns): one snapshot per frame, the box the
// frame's bounding box grown by the largest radius (non-periodic: ff).
void write_dump(std::FILE* f, const RecordFrame& fr, const RecordStatic& st) {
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
void write_xyz(std::FILE* f, const RecordFrame& fr, const RecordStatic& st) {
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

void run_export(const ExportOptions& o) {
  if (o.format != "h5md" && o.format != "lammps-dump" && o.format != "xyz") {
    throw Error("--format " + o.format + ": expected h5md, lammps-dump or xyz");
  }
  if (o.every < 1) throw Error("--every " + std::to_string(o.every) + ": must be >= 1");
  const FolderLock lock = lock_folder_of(o.out);  // one writer per folder
  std::error_code ec;
  if (std::filesystem::exists(o.out, ec)) {
    // Not even --force replaces the record being read.
    if (std::filesystem::equivalent(o.out, o.record, ec)) {
      throw Error(o.out + ": is the record being exported; choose another -o");
    }
    if (!o.force) throw Error(o.out + ": exists (use --force to replace it)");
  }
  const RecordReader rec(o.record);
  if (rec.frame_count() == 0) throw Error(o.record + ": the record has no frames");
  const RecordStatic& st = rec.statics();
  if (o.format == "h5md") {
    write_h5md(rec, o.out, o.every, o.author);
    std::printf("%s: %d frames of %zu particles -> %s (h5md)\n", o.record.c_str(),
                (rec.frame_count() + o.every - 1) / o.every, st.radius.size(), o.out.c_str());
    return;
  }
  TextOut out(o.out);
  int written = 0;
  for (int k = 0; k < rec.frame_count(); k += o.every) {
    const RecordFrame fr = rec.frame(k);
    if (o.format == "xyz") {
      write_xyz(out.file(), fr, st);
    } else {
      write_dump(out.file(), fr, st);
    }
    ++written;
  }
  out.close();
  std::printf("%s: %d frames of %zu particles -> %s (%s)\n", o.record.c_str(), written,
              st.radius.size(), o.out.c_str(), o.format.c_str());
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export",
      "A record's frames as H5MD, a LAMMPS dump or extended XYZ (OVITO, LAMMPS read_dump)");
  auto opt = std::make_shared<ExportOptions>();
  cmd->add_option("record", opt->record, "Record (.h5) written by rubble run")->required();
  cmd->add_option("--format", opt->format, "h5md, lammps-dump or xyz")->required();
  cmd->add_option("-o,--out", opt->out, "Output file")->required();
  cmd->add_option("--every", opt->every, "Every k-th frame")->capture_default_str();
  cmd->add_flag("--force", opt->force, "Replace an existing output file");
  // H5MD requires an author; the login name unless given.
  const char* user = std::getenv("USER");
  opt->author = user && *user ? user : "unknown";
  cmd->add_option("--author", opt->author, "h5md: the author's name (h5md/author)")
      ->capture_default_str();
  cmd->callback([opt] { run_export(*opt); });
}

}  // namespace rubble::cli
