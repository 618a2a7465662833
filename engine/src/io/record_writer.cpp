// record_writer.cpp — rubble::RecordWriter: a run's HDF5 record, frame by
// frame (layout: docs/hdf5-schema.md).
//
// Safety against a kill at any instant (SIGKILL included), chosen by
// measurement (docs/hdf5-schema.md, *Crash safety*): the record is written
// as "<path>.partial" in HDF5's latest format and switched to SWMR writing
// once its structure exists, so it is only ever appended to, and HDF5
// orders every flush so that the file on disk is consistent at all times
// (an SWMR reader may look at any instant). Each frame is flushed and then
// committed by rewriting the one-element dataset /frames_flushed in place
// and flushing again; readers take min(frames_flushed, every dataset's extent). The
// checkpoint, which needs new objects, lives in its own file beside the
// record, replaced whole by a rename; close() copies the record, adds the
// last checkpoint to the copy and renames it to <path>. An existing record
// (or .partial) is only replaced when asked to.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "io/checkpoint_io.hpp"
#include "io/format.hpp"
#include "io/record_layout.hpp"
#include "io/record_writer_impl.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {

namespace fs = std::filesystem;
using io::FrameArray;
using io::kFrameArrays;

namespace {

// Crash consistency rests on one rule: a compressed chunk is written once
// and never rewritten. A rewritten compressed chunk changes size and moves,
// and the space it leaves may be reused before the next flush while the
// on-disk index (as of that flush) still points there. So (F, N) datasets
// have one frame per chunk, and the tables that grow by partial chunks
// (time, step, contact index, contacts) are uncompressed: their chunks keep
// their address and are only ever extended in place.
constexpr hsize_t kFrameChunkRows = 1;
// The state's doubles are stored uncompressed: shuffle + deflate saved
// little of their (full-entropy mantissa) bytes and ran on the stepping
// thread at every frame (measured in bench/results/bench_record.txt).
// Coordination numbers (small integers) deflate well and stay compressed.
constexpr bool kCompressDoubles = false;
constexpr hsize_t kIndexChunk = 1024;    // rows of /frames/time, step, contact index
constexpr hsize_t kContactChunk = 4096;  // rows of /frames/contacts (304 KiB)

void write_meta(hid_t root, const RecordMeta& meta, const WorldDef& def, FrameFields fields, int n,
                const h5::Where& w) {
  io::write_provenance(root, io::kRecordFormat, w);
  h5::write_attr(root, "scenario_name", meta.scenario_name, w);
  h5::write_attr(root, "scenario_path", meta.scenario_path, w);
  h5::write_attr(root, "scenario_text", meta.scenario_text, w);
  h5::write_attr(root, "seed", meta.seed, w);
  h5::write_attr(root, "n_particles", std::int64_t{n}, w);
  io::write_world_def(root, def, w);
  const Units& u = meta.units;
  h5::write_attr(root, "units.l0", u.l0, w);
  h5::write_attr(root, "units.g_bar", u.g_bar, w);
  h5::write_attr(root, "units.t0", u.t0, w);
  h5::write_attr(root, "units.v0", u.v0, w);
  h5::write_attr(root, "units.sigma0", u.sigma0, w);
  h5::write_attr(root, "units.m_bar", u.m_bar, w);
  h5::write_attr_bool(root, "fields.contacts", fields.contacts, w);
  h5::write_attr_bool(root, "fields.stress", fields.stress, w);
  h5::write_attr_bool(root, "fields.coordination", fields.coordination, w);
  for (const auto& [key, value] : meta.extra) {
    if (key.empty()) h5::fail(w, "RecordMeta.extra: empty key");
    io::write_extra_attr(root, std::string(io::kExtraPrefix) + key, value, w);
  }
}

void write_statics(hid_t file, const World& world, const h5::Where& w) {
  h5::Id g = h5::create_group(file, "/static", w);
  const StateView s = world.state();
  h5::write_array<double>(file, "/static/radius", s.radius, w);
  h5::write_array<double>(file, "/static/mass", s.mass, w);
  h5::write_array<double>(file, "/static/inertia", s.inertia, w);
  // One material for every particle today; the index keeps the schema open.
  const std::vector<std::int32_t> material(s.size(), 0);
  h5::write_array<std::int32_t>(file, "/static/material", material, w);
  h5::write_unit(file, "/static/radius", "m", w);
  h5::write_unit(file, "/static/mass", "kg", w);
  h5::write_unit(file, "/static/inertia", "kg m^2", w);
  h5::write_unit(file, "/static/material", "1", w);
}

}  // namespace

void io::create_frames(RecordWriter::Impl& r) {
  const h5::Where& w = r.w;
  h5::Id g = h5::create_group(r.file, "/frames", w);
  const auto n = static_cast<hsize_t>(r.n);
  const hsize_t rows = kFrameChunkRows;
  const hsize_t row_n[1] = {n};
  const hsize_t row_n4[2] = {n, 4};

  for (std::size_t k = 0; k < std::size(kFrameArrays); ++k) {
    const FrameArray& a = kFrameArrays[k];
    r.arrays[k].create(r.file, a.path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, row_n, rows,
                       kCompressDoubles, w);
    h5::write_unit(r.file, a.path, a.unit, w);
  }
  if (r.fields.stress) {
    r.stress.create(r.file, "/frames/stress", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, row_n4, rows,
                    kCompressDoubles, w);
    h5::write_unit(r.file, "/frames/stress", "N/m", w);
  }
  if (r.fields.coordination) {
    r.coordination.create(r.file, "/frames/coordination", H5T_STD_I32LE, H5T_NATIVE_INT32, row_n,
                          rows, true, w);
    h5::write_unit(r.file, "/frames/coordination", "1", w);
  }
  if (r.fields.contacts) {
    h5::Id ftype = h5::contact_file_type();
    r.contacts.create(r.file, "/frames/contacts", ftype, r.contact_mtype, {}, kContactChunk, false,
                      w);
    io::write_contact_units(r.file, "/frames/contacts", w);
    r.contact_offset.create(r.file, "/frames/contact_offset", H5T_STD_I64LE, H5T_NATIVE_INT64, {},
                            kIndexChunk, false, w);
    h5::write_unit(r.file, "/frames/contact_offset", "1", w);
    r.contact_count.create(r.file, "/frames/contact_count", H5T_STD_I64LE, H5T_NATIVE_INT64, {},
                           kIndexChunk, false, w);
    h5::write_unit(r.file, "/frames/contact_count", "1", w);
  }
  r.time.create(r.file, "/frames/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, kIndexChunk, false,
                w);
  h5::write_unit(r.file, "/frames/time", "s", w);
  r.step.create(r.file, "/frames/step", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, kIndexChunk, false, w);
  h5::write_unit(r.file, "/frames/step", "1", w);
}

void io::start_swmr(RecordWriter::Impl& r) {
  // From the switch to SWMR writing on, no object or attribute is created
  // and the datasets only grow, so the frame count's dataset is made here
  // (contiguous, written at once: its storage exists before the switch).
  r.frames_flushed.reset();
  const std::int64_t count[] = {r.frames};
  h5::write_array<std::int64_t>(r.file, io::kFramesFlushed, count, r.w);
  h5::write_unit(r.file, io::kFramesFlushed, "1", r.w);
  r.flush();
  h5::start_swmr_write(r.file, r.w);
  r.open_frames_flushed();
}

// Leftovers of an earlier run of this record that a fresh one replaces:
// its checkpoint files and the temporary files of a killed close() or
// resume.
void io::remove_leftovers(const std::string& path) {
  std::error_code ec;
  for (const std::string& p :
       {io::checkpoint_sidecar(path), io::checkpoint_sidecar(path) + ".partial", path + ".closing",
        path + ".partial.resume", path + ".partial.creating"}) {
    fs::remove(p, ec);
  }
  for (const std::int64_t k : io::frame_checkpoint_sidecars(path)) {
    fs::remove(io::frame_checkpoint_sidecar(path, k), ec);
  }
}

RecordWriter::RecordWriter(const std::string& path, const RecordMeta& meta, const World& world,
                           FrameFields fields, bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.path = path;
  r.partial = path + ".partial";
  r.w = io::where(path);
  r.fields = fields;
  r.n = world.size();

  // Refuse before touching anything: neither a finished record nor the
  // .partial of an interrupted (resumable) run is replaced unasked.
  std::error_code ec;
  if (!overwrite && fs::exists(path, ec)) {
    h5::fail(r.w, "already exists; refusing to overwrite it (pass overwrite / --force)");
  }
  if (!overwrite && fs::exists(r.partial, ec)) {
    h5::fail(r.w, r.partial +
                      " exists (an interrupted run?); resume it or pass overwrite / "
                      "--force to start over");
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    h5::fail(r.w, "folder " + parent.string() + " does not exist");
  }

  bool created = false;
  const std::string creating = r.partial + ".creating";
  try {
    // A checkpoint file without its record belongs to no run: removed
    // (refused above if its .partial still exists).
    io::remove_leftovers(path);
    // Built under a temporary name and renamed once it is a complete,
    // SWMR-flushed file: a kill during creation leaves no .partial that
    // is not a record (HDF5 writes the superblock only when it flushes).
    r.file = h5::create_file(creating, r.w);
    created = true;
    r.contact_mtype = h5::contact_packed_native_type();
    const WorldDef def = meta.world.dt > 0 ? meta.world : world.def();
    write_meta(r.file, meta, def, fields, r.n, r.w);
    write_statics(r.file, world, r.w);
    io::create_frames(r);
    io::start_swmr(r);
    fs::rename(creating, r.partial, ec);
    if (ec) h5::fail(r.w, "cannot rename " + creating + " into place: " + ec.message());
  } catch (...) {
    // Only the file this constructor created is removed.
    r.close_datasets();
    r.file.reset();
    if (created) fs::remove(creating, ec);
    throw;
  }
}

RecordWriter::RecordWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RecordWriter::~RecordWriter() {
  // Without close() the handles are released (HDF5 flushes on close) and
  // the .partial file stays, holding every appended frame.
  if (impl_ && !impl_->closed) {
    impl_->close_datasets();
    impl_->file.reset();
  }
}

RecordWriter::RecordWriter(RecordWriter&&) noexcept = default;
RecordWriter& RecordWriter::operator=(RecordWriter&& o) noexcept {
  if (this != &o) {
    if (impl_ && !impl_->closed) {
      impl_->close_datasets();
      impl_->file.reset();
    }
    impl_ = std::move(o.impl_);
  }
  return *this;
}

RecordFrame frame_of(const World& world, FrameFields fields, const std::vector<double>* stress,
                     const std::vector<std::int32_t>* coordination) {
  RecordFrame f;
  f.step = world.step_count();
  f.time = world.time();
  const StateView s = world.state();
  for (const FrameArray& a : kFrameArrays) {
    const auto v = s.*a.view;
    (f.*a.frame).assign(v.begin(), v.end());
  }
  if (fields.contacts) {
    const std::span<const Contact> c = world.contacts();
    f.contacts.assign(c.begin(), c.end());
  }
  if (fields.stress && stress) f.stress = *stress;
  if (fields.coordination && coordination) f.coordination = *coordination;
  return f;
}

void RecordWriter::append_frame(const World& world, const std::vector<double>* stress,
                                const std::vector<std::int32_t>* coordination) {
  Impl& r = *impl_;
  const h5::Where& w = r.w;
  if (r.closed) h5::fail(w, "append_frame after close()");
  if (world.size() != r.n) {
    h5::fail(w, "append_frame: the world has " + std::to_string(world.size()) +
                    " particles, the record was created for " + std::to_string(r.n));
  }
  const auto n = static_cast<std::size_t>(r.n);
  if (r.fields.stress && (stress == nullptr || stress->size() != 4 * n)) {
    h5::fail(w, "append_frame: the record has a stress field; pass N x 4 = " +
                    std::to_string(4 * n) + " values");
  }
  if (r.fields.coordination && (coordination == nullptr || coordination->size() != n)) {
    h5::fail(w, "append_frame: the record has a coordination field; pass N = " + std::to_string(n) +
                    " values");
  }

  // Heavy data first, the frame's time and step last (see the top comment).
  const StateView s = world.state();
  for (std::size_t k = 0; k < std::size(kFrameArrays); ++k) {
    r.arrays[k].append((s.*kFrameArrays[k].view).data(), 1, w);
  }
  if (r.fields.stress) r.stress.append(stress->data(), 1, w);
  if (r.fields.coordination) r.coordination.append(coordination->data(), 1, w);
  if (r.fields.contacts) {
    const std::span<const Contact> c = world.contacts();
    const auto offset = static_cast<std::int64_t>(r.contacts.rows());
    const auto count = static_cast<std::int64_t>(c.size());
    h5::pack_contacts(c, r.contact_rows);
    r.contacts.append(r.contact_rows.data(), c.size(), w);
    r.contact_offset.append(&offset, 1, w);
    r.contact_count.append(&count, 1, w);
  }
  const double t = world.time();
  const std::int64_t step = world.step_count();
  r.time.append(&t, 1, w);
  r.step.append(&step, 1, w);
  r.flush();
  ++r.frames;
  r.last_step = step;
  r.commit_frames();
}

void RecordWriter::write_frame_checkpoint(const World& world) {
  Impl& r = *impl_;
  if (r.closed) h5::fail(r.w, "write_frame_checkpoint after close()");
  if (r.frames == 0 || world.step_count() != r.last_step || world.size() != r.n) {
    h5::fail(r.w, "write_frame_checkpoint: the world is not the state of the last frame");
  }
  const std::int64_t k = r.frames - 1;
  io::write_checkpoint_file(io::frame_checkpoint_sidecar(r.path, k), world, k + 1);
  if (r.frame_checkpoints.empty() || r.frame_checkpoints.back() != k) {
    r.frame_checkpoints.push_back(k);
  }
}

void RecordWriter::write_checkpoint(const World& world) {
  Impl& r = *impl_;
  if (r.closed) h5::fail(r.w, "write_checkpoint after close()");
  if (world.size() != r.n) {
    h5::fail(r.w, "write_checkpoint: the world has " + std::to_string(world.size()) +
                      " particles, the record was created for " + std::to_string(r.n));
  }
  // Its own file, swapped in by a rename: a kill at any moment leaves one
  // complete checkpoint, taken after the frame_count frames it names were
  // committed.
  io::write_checkpoint_file(io::checkpoint_sidecar(r.path), world, r.frames);
  r.checkpointed = true;
}

void RecordWriter::close() {
  Impl& r = *impl_;
  if (r.closed) return;
  r.flush();
  r.close_datasets();
  r.contact_mtype.reset();
  const herr_t status = H5Fclose(r.file.get());
  // The identifier is gone either way; forget it without closing twice.
  r.file = h5::Id();
  r.closed = true;
  h5::check_status(status, r.w, "close " + r.partial);
  std::error_code ec;
  const std::string sidecar = io::checkpoint_sidecar(r.path);
  if (!r.checkpointed && r.frame_checkpoints.empty()) {
    fs::rename(r.partial, r.path, ec);
    if (ec) h5::fail(r.w, "cannot rename " + r.partial + " into place: " + ec.message());
    return;
  }
  // The finished record holds its last checkpoint. Adding a group is a
  // structural change, so it is made to a copy: a kill leaves the .partial
  // and its checkpoint file untouched (resumable) or the finished record.
  const std::string closing = r.path + ".closing";
  fs::copy_file(r.partial, closing, fs::copy_options::overwrite_existing, ec);
  if (ec) h5::fail(r.w, "cannot copy " + r.partial + " to " + closing + ": " + ec.message());
  try {
    // Written anew from the reloaded world (its stored hash verified):
    // H5Ocopy of a group with many string attributes crashes HDF5 1.10.
    h5::Id dst = h5::open_file(closing, true, r.w);
    const auto copy_in = [&](const std::string& file, const std::string& group) {
      const h5::Where cw = io::where(file);
      h5::Id src = h5::open_file(file, false, cw);
      const std::int64_t fc = io::checkpoint_frame_count(src, "/checkpoint", cw);
      const World world = io::read_checkpoint_group(src, "/checkpoint", 1, cw);
      io::write_checkpoint_group(dst, group, world, fc, r.w);
    };
    if (r.checkpointed) copy_in(sidecar, "/checkpoint");
    if (!r.frame_checkpoints.empty()) {
      h5::Id g = h5::create_group(dst, io::kFrameCheckpoints, r.w);
      for (const std::int64_t k : r.frame_checkpoints) {
        copy_in(io::frame_checkpoint_sidecar(r.path, k), io::frame_checkpoint_group(k));
      }
      h5::write_array<std::int64_t>(dst, std::string(io::kFrameCheckpoints) + "/frames",
                                    r.frame_checkpoints, r.w);
      h5::write_unit(dst, std::string(io::kFrameCheckpoints) + "/frames", "1", r.w);
    }
    h5::check_status(H5Fflush(dst, H5F_SCOPE_LOCAL), r.w, "flush");
  } catch (...) {
    fs::remove(closing, ec);
    throw;
  }
  fs::rename(closing, r.path, ec);
  if (ec) h5::fail(r.w, "cannot rename " + closing + " into place: " + ec.message());
  fs::remove(r.partial, ec);
  fs::remove(sidecar, ec);
  // Every frame checkpoint file, also those an interrupted run left for
  // frames this one did not reach again.
  for (const std::int64_t k : io::frame_checkpoint_sidecars(r.path)) {
    fs::remove(io::frame_checkpoint_sidecar(r.path, k), ec);
  }
}

int RecordWriter::frames_written() const {
  return impl_->frames;
}

const std::string& RecordWriter::path() const {
  return impl_->path;
}

World RecordWriter::checkpoint_world(int threads) const {
  const Impl& r = *impl_;
  if (r.closed) h5::fail(r.w, "checkpoint_world after close()");
  const std::string sidecar = io::checkpoint_sidecar(r.path);
  const h5::Where sw = io::where(sidecar);
  std::error_code ec;
  if (!fs::exists(sidecar, ec)) h5::fail(r.w, "no checkpoint written yet");
  h5::Id file = h5::open_file(sidecar, false, sw);
  return io::read_checkpoint_group(file, "/checkpoint", threads, sw);
}

}  // namespace rubble
