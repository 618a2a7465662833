// cmd_export.cpp — `rubble export --format h5md|lammps-dump|xyz RECORD -o FILE`:
// a record's frames in the formats that particle viewers and analysis tools
// read (the writers: rubble/export.hpp, engine/src/io/h5md.cpp and
// text_export.cpp). The command refuses what would replace its input or an
// existing file unasked, then writes.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "rubble/error.hpp"
#include "rubble/export.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/record.hpp"

namespace rubble::cli {

namespace {

struct ExportOptions {
  std::string record, out, format, author;
  int every = 1;
  bool force = false;
};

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
  const int written = o.format == "h5md"  ? write_h5md(rec, o.out, o.every, o.author)
                      : o.format == "xyz" ? write_xyz(rec, o.out, o.every)
                                          : write_lammps_dump(rec, o.out, o.every);
  std::printf("%s: %d frames of %zu particles -> %s (%s)\n", o.record.c_str(), written,
              rec.statics().radius.size(), o.out.c_str(), o.format.c_str());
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
