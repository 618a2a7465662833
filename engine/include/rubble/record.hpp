// rubble/record.hpp — HDF5 records of a run: metadata, static particle data
// and frames at the output cadence. Schema: docs/hdf5-schema.md.
//
// A record is written to "<path>.partial" and renamed to <path> by close();
// every appended frame is flushed, so a killed run leaves a .partial file
// that opens and holds every frame flushed before the kill.
//
// Typical use (rubble run -o DIR):
//   rubble::RecordWriter rec(dir + "/record.h5", meta, world, fields, force);
//   rec.append_frame(world);                  // at the output cadence
//   rec.write_checkpoint(world);              // at the checkpoint cadence
//   rec.close();                              // renames record.h5.partial
//   rubble::write_xdmf(dir + "/record.h5", dir + "/record.xmf");
// and to continue (rubble run --resume DIR/record.h5):
//   rubble::RecordWriter rec = rubble::RecordWriter::resume(path);
//   rubble::World world = rec.checkpoint_world(threads);
//   ... step and append as before; rec.close();
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble {

// What a record's root holds besides the frames.
struct RecordMeta {
  std::string scenario_name;
  std::string scenario_text;  // the scenario file's full text
  std::string scenario_path;
  std::uint64_t seed = 0;
  // dt, material, effects, threads, G. Left default (dt == 0), the writer
  // stores the world's own definition.
  WorldDef world{};
  Units units{};  // nondimensional units (pre-impact)
  // Free-form extra attributes (string key -> string value), e.g. the
  // impact description; stored as root attributes "extra.<key>".
  std::map<std::string, std::string> extra;
  // Provenance, filled by RecordReader (the writer always stores its own
  // build's values and ignores these).
  std::string engine_version;
  std::string git_revision;
};

// The impulse a run applied, as its record stores it (root attributes
// extra.impact.target, .direction_x, .direction_y, .speed, .u_impact, .time,
// .description; numbers as numbers, docs/hdf5-schema.md).
struct ImpactRecord {
  int particle = -1;             // the impacted particle (its id in the record)
  double direction[2] = {0, 0};  // unit vector of the velocity impulse
  double speed = 0;              // |impulse| (m/s)
  double u_impact = 0;           // speed / v0
  double time = 0;               // run time of the impulse (s)
  std::string description;       // one line for people
  double angle() const;          // direction angle (rad) anticlockwise from +x
};

// Stores `impact` in meta.extra (the attributes above), as `rubble run` does.
void set_impact(RecordMeta& meta, const ImpactRecord& impact);
// The impact a record's metadata holds: false when it has none
// (extra.impact.target absent). Keys it lacks keep ImpactRecord's defaults.
// Throws rubble::Error naming the key when a value is not a number.
bool impact_of(const RecordMeta& meta, ImpactRecord& out);

// Optional per-frame fields, written only when the scene asks for them.
struct FrameFields {
  bool contacts = false;      // contact list with forces and failure flags
  bool stress = false;        // per-particle stress tensor (4 per particle)
  bool coordination = false;  // per-particle coordination number
};

// One frame as read back.
struct RecordFrame {
  std::int64_t step = 0;
  double time = 0;                                 // s
  std::vector<double> x, y, vx, vy, angle, omega;  // (N)
  std::vector<double> fx, fy, torque;              // (N) total force / torque
  std::vector<Contact> contacts;                   // empty unless recorded
  std::vector<double> stress;                      // (N x 4) sxx, sxy, syx, syy (SI, N/m), or empty
  std::vector<std::int32_t> coordination;          // (N) or empty
};

// Static (per-particle, time-independent) data.
struct RecordStatic {
  std::vector<double> radius, mass, inertia;  // (N)
  std::vector<std::int32_t> material;         // (N) material index (0)
};

// The frame append_frame writes for the world's current state, as
// RecordReader::frame will read it back: the state arrays, and contacts,
// stress and coordination when `fields` has them (stress and coordination
// from the caller, as for append_frame). For consumers that want the frames
// while a run steps (rendering during `rubble run`).
RecordFrame frame_of(const World& world, FrameFields fields,
                     const std::vector<double>* stress = nullptr,
                     const std::vector<std::int32_t>* coordination = nullptr);

class RecordWriter {
 public:
  // Creates <path>.partial for a world of world.size() particles (fixed for
  // the record). Throws rubble::Error, touching no existing file, if <path>
  // or <path>.partial exists and !overwrite, or if the folder is missing or
  // not writable.
  RecordWriter(const std::string& path, const RecordMeta& meta, const World& world,
               FrameFields fields, bool overwrite);
  ~RecordWriter();  // a writer destroyed without close() leaves the .partial file
  RecordWriter(RecordWriter&&) noexcept;
  RecordWriter& operator=(RecordWriter&&) noexcept;
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // Continues a record from its checkpoint: reads <path>.partial (left by
  // an interrupted run, with its checkpoint file) or else the finished
  // <path>, copies its frames up to the checkpoint into a new <path>.partial
  // and appends after them. The record it starts from is only read: a
  // failure (no checkpoint, damaged file, hash mismatch) leaves it as it
  // was, and a finished <path> stays until close() replaces it.
  static RecordWriter resume(const std::string& path);
  // A new record at `path` continuing `source` from its frame `frame` (one
  // of RecordReader::restart_frames()): the source's metadata, statics and
  // frames 0..frame are copied, the source is only read. Refuses like the
  // constructor if <path> or <path>.partial exists and !overwrite.
  // checkpoint_world() gives the world at that frame.
  static RecordWriter restart(const std::string& source, int frame, const std::string& path,
                              bool overwrite);
  // The world stored in this record's /checkpoint (threads > 0 overrides
  // the stored thread count).
  World checkpoint_world(int threads) const;

  // Appends the world's current state as a frame and flushes. stress: (N x 4)
  // when fields.stress, coordination: (N) when fields.coordination (both
  // required then, ignored otherwise). Throws if world.size() changed.
  void append_frame(const World& world, const std::vector<double>* stress = nullptr,
                    const std::vector<std::int32_t>* coordination = nullptr);
  // Stores a checkpoint of the world in the record's checkpoint file
  // (<stem>.checkpoint.h5, replaced whole by a rename); close() puts the
  // last one into the finished record as /checkpoint.
  void write_checkpoint(const World& world);
  // Keeps the full state of the frame just appended (the world must not have
  // stepped since): `rubble run --from RECORD --frame K` restarts from it.
  // Its own file until close() stores it as /checkpoints/frame_K.
  void write_frame_checkpoint(const World& world);
  // Flushes, closes and renames <path>.partial to <path>.
  void close();
  int frames_written() const;
  const std::string& path() const;  // the final path (without .partial)

  struct Impl;

 private:
  explicit RecordWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class RecordReader {
 public:
  // Opens a record (or a .partial one). Throws rubble::Error naming the file
  // and what is missing for a truncated, foreign or incomplete file.
  explicit RecordReader(const std::string& path);
  ~RecordReader();
  RecordReader(RecordReader&&) noexcept;
  RecordReader& operator=(RecordReader&&) noexcept;

  const RecordMeta& meta() const;
  const RecordStatic& statics() const;
  int frame_count() const;
  FrameFields fields() const;
  RecordFrame frame(int k) const;  // throws for k out of range
  // Time (s) and step of every frame, without reading the frames.
  std::vector<double> times() const;
  std::vector<std::int64_t> steps() const;
  bool has_checkpoint() const;
  // Loads the stored checkpoint into a new world built from the definition
  // stored with it (threads > 0 overrides the thread count). Throws if there
  // is none.
  World load_checkpoint(int threads) const;
  // Frames whose full state the record keeps, ascending: those of [output]
  // checkpoint_frames, and the last frame when the final checkpoint was
  // taken at it. A run restarts bit for bit from any of them.
  std::vector<int> restart_frames() const;
  // The world at frame k (threads > 0 overrides the stored thread count).
  // Throws rubble::Error if frame k is not one of restart_frames().
  World load_frame_state(int k, int threads) const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Standalone checkpoint files (the same /checkpoint group, alone): the
// world's definition, every particle array, the last forces, the gravity
// cache, the contacts with their spring history, the clock and the
// counters, so that the loaded world continues bit for bit (equal
// state_hash() and equal future steps, for any thread count).
//
// save_checkpoint writes <path>.partial and renames it to <path>, so a crash
// leaves the old file or the new one, never half of one. Throws
// rubble::Error naming the path, leaving any existing file untouched, if
// <path> exists and !overwrite, or if it cannot be written (missing folder,
// no permission, disk full; the .partial file is removed).
void save_checkpoint(const World& world, const std::string& path, bool overwrite = false);
// load_checkpoint also accepts a record (its /checkpoint); threads > 0
// overrides the stored thread count, 0 keeps it. Throws rubble::Error naming
// the path and the reason: no such file, not a regular file, not an HDF5
// file, not a rubble checkpoint or record (missing group, dataset or
// attribute), a record without checkpoint, a format_version this build
// cannot read, or a damaged checkpoint (the reloaded state's hash differs
// from the stored one).
World load_checkpoint(const std::string& path, int threads);

// Aggregate files (what `rubble form` and a sweep's formations write): a
// record with one frame (contacts, stress, coordination) and the checkpoint,
// its units and structure in the metadata (extra.filling_fraction and
// extra.coordination_no_rattlers, "%.6f"; extra.filling_fraction_hull, the
// convex-hull rule; extra.particle_order = "spatial").
// The world should be at rest with its clock reset. Throws like
// RecordWriter. Returns the structure it stored.
struct AggregateSummary {
  Units units{};  // computed from the world's state
  double filling_fraction = 0, coordination_no_rattlers = 0;
  double filling_fraction_hull = 0;  // StructureReport::filling_fraction_hull
  int rattlers = 0;
};
AggregateSummary write_aggregate(const World& world, RecordMeta meta, const std::string& path,
                                 bool overwrite);

// Writes the XDMF sidecar for a record so ParaView opens its frames: a
// temporal collection of Polyvertex grids whose geometry and attributes are
// hyperslabs of the record's datasets (referenced relative to the .xmf's
// folder). A record with contacts also gets its contact network, a temporal
// collection of Polyline grids (one segment per contact between the
// partners' centres, cell arrays fn, ft, mr, flags, sliding, rolling) whose
// columns are copied into <xmf stem>.contacts.h5 beside the .xmf. Replaces
// both files atomically.
void write_xdmf(const std::string& record_path, const std::string& xmf_path);

}  // namespace rubble
