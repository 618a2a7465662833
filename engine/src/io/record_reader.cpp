// record_reader.cpp — rubble::RecordReader: reads records (finished or left
// as .partial by a killed run) with errors that name the file and the
// missing piece (layout: docs/hdf5-schema.md).
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "io/checkpoint_io.hpp"
#include "io/format.hpp"
#include "io/record_layout.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {

using io::kFrameArrays;

struct RecordReader::Impl {
  std::string path;
  h5::Where w;
  h5::Id file;
  RecordMeta meta;
  RecordStatic statics;
  FrameFields fields;
  int n = 0;
  int frames = 0;
  bool checkpoint = false;
  std::string sidecar;  // the checkpoint's own file, if it is not in the record
  // Frame checkpoints: groups /checkpoints/frame_K, or (a running record)
  // files beside it named after `base`, the record's final path.
  std::vector<std::int64_t> frame_checkpoints;
  std::string base;
  bool frame_checkpoint_files = false;

  // Open frame datasets, kept for reading frame after frame.
  h5::Id time, step;
  h5::Id arrays[std::size(kFrameArrays)];
  h5::Id stress, coordination, contacts;
  h5::Id contact_mtype;
  std::vector<std::int64_t> contact_offset, contact_count;  // (frames)
};

namespace {

// Checks that every dataset a record must have is there before reading any
// of them, so a foreign or damaged file is reported by its first missing
// dataset.
void check_layout(hid_t file, FrameFields fields, bool fields_known, const h5::Where& w) {
  std::vector<std::string> required = {"/static/radius",   "/static/mass", "/static/inertia",
                                       "/static/material", "/frames/time", "/frames/step"};
  for (const io::FrameArray& a : kFrameArrays) required.emplace_back(a.path);
  if (fields_known && fields.stress) required.emplace_back("/frames/stress");
  if (fields_known && fields.coordination) required.emplace_back("/frames/coordination");
  if (fields_known && fields.contacts) {
    required.insert(required.end(),
                    {"/frames/contacts", "/frames/contact_offset", "/frames/contact_count"});
  }
  for (const std::string& name : required) {
    if (!h5::exists(file, name))
      h5::fail(w, "missing dataset " + name + " (" + io::kRecordHint + ")");
  }
}

// Rows of an (F, ...) frame dataset, checking its per-frame shape.
hsize_t frame_rows(hid_t dset, const std::string& name, std::vector<hsize_t> row,
                   const h5::Where& w) {
  const std::vector<hsize_t> dims = h5::shape(dset);
  if (dims.size() != row.size() + 1 || !std::equal(row.begin(), row.end(), dims.begin() + 1)) {
    std::string want = "(F";
    for (hsize_t r : row) want += ", " + std::to_string(r);
    h5::fail(w, name + " does not have the shape " + want + ")");
  }
  return dims[0];
}

}  // namespace

RecordReader::RecordReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.path = path;
  r.w = io::where(path);
  const h5::Where& w = r.w;
  r.file = h5::open_file(path, false, w);
  const hid_t f = r.file;

  // A file of another kind is named as such; a file without our format
  // attribute is reported by the first record dataset it lacks.
  const bool ours = h5::has_attr(f, "format");
  if (ours) io::check_provenance(f, io::kRecordFormat, w);
  check_layout(f, {}, false, w);
  if (!ours) io::check_provenance(f, io::kRecordFormat, w);

  // Root metadata.
  RecordMeta& m = r.meta;
  m.scenario_name = h5::read_attr_string(f, "/", "scenario_name", w);
  m.scenario_path = h5::read_attr_string(f, "/", "scenario_path", w);
  m.scenario_text = h5::read_attr_string(f, "/", "scenario_text", w);
  m.seed = h5::read_attr_uint(f, "/", "seed", w);
  m.engine_version = h5::read_attr_string(f, "/", "engine_version", w);
  m.git_revision = h5::read_attr_string(f, "/", "git_revision", w);
  m.world = io::read_world_def(f, "/", w);
  Units& u = m.units;
  u.l0 = h5::read_attr_double(f, "/", "units.l0", w);
  u.g_bar = h5::read_attr_double(f, "/", "units.g_bar", w);
  u.t0 = h5::read_attr_double(f, "/", "units.t0", w);
  u.v0 = h5::read_attr_double(f, "/", "units.v0", w);
  u.sigma0 = h5::read_attr_double(f, "/", "units.sigma0", w);
  u.m_bar = h5::read_attr_double(f, "/", "units.m_bar", w);
  const std::string prefix = io::kExtraPrefix;
  for (const std::string& name : h5::attr_names(f, w)) {
    if (name.rfind(prefix, 0) == 0) {
      m.extra[name.substr(prefix.size())] = io::read_extra_attr(f, name, w);
    }
  }
  r.fields.contacts = h5::read_attr_bool(f, "/", "fields.contacts", w);
  r.fields.stress = h5::read_attr_bool(f, "/", "fields.stress", w);
  r.fields.coordination = h5::read_attr_bool(f, "/", "fields.coordination", w);
  check_layout(f, r.fields, true, w);

  const std::int64_t n = h5::read_attr_int(f, "/", "n_particles", w);
  if (n < 0 || n > 2147483647LL) h5::fail(w, "n_particles = " + std::to_string(n) + " is invalid");
  r.n = static_cast<int>(n);

  // Static data.
  r.statics.radius = h5::read_array<double>(f, "/static/radius", n, w, io::kRecordHint);
  r.statics.mass = h5::read_array<double>(f, "/static/mass", n, w, io::kRecordHint);
  r.statics.inertia = h5::read_array<double>(f, "/static/inertia", n, w, io::kRecordHint);
  r.statics.material = h5::read_array<std::int32_t>(f, "/static/material", n, w, io::kRecordHint);

  // Frames: a killed writer may have extended some datasets for a frame it
  // never finished, so the frame count is the shortest extent.
  const auto un = static_cast<hsize_t>(n);
  r.time = h5::open_dataset(f, "/frames/time", w, io::kRecordHint);
  r.step = h5::open_dataset(f, "/frames/step", w, io::kRecordHint);
  hsize_t frames = std::min(frame_rows(r.time, "/frames/time", {}, w),
                            frame_rows(r.step, "/frames/step", {}, w));
  for (std::size_t k = 0; k < std::size(kFrameArrays); ++k) {
    r.arrays[k] = h5::open_dataset(f, kFrameArrays[k].path, w, io::kRecordHint);
    frames = std::min(frames, frame_rows(r.arrays[k], kFrameArrays[k].path, {un}, w));
  }
  if (r.fields.stress) {
    r.stress = h5::open_dataset(f, "/frames/stress", w, io::kRecordHint);
    frames = std::min(frames, frame_rows(r.stress, "/frames/stress", {un, 4}, w));
  }
  if (r.fields.coordination) {
    r.coordination = h5::open_dataset(f, "/frames/coordination", w, io::kRecordHint);
    frames = std::min(frames, frame_rows(r.coordination, "/frames/coordination", {un}, w));
  }
  if (r.fields.contacts) {
    r.contacts = h5::open_dataset(f, "/frames/contacts", w, io::kRecordHint);
    h5::check_contact_type(r.contacts, "/frames/contacts", w);
    r.contact_mtype = h5::contact_memory_type();
    const hsize_t table = frame_rows(r.contacts, "/frames/contacts", {}, w);
    r.contact_offset =
        h5::read_array<std::int64_t>(f, "/frames/contact_offset", -1, w, io::kRecordHint);
    r.contact_count =
        h5::read_array<std::int64_t>(f, "/frames/contact_count", -1, w, io::kRecordHint);
    frames = std::min({frames, static_cast<hsize_t>(r.contact_offset.size()),
                       static_cast<hsize_t>(r.contact_count.size())});
    // Drop trailing frames whose contacts did not all reach the table.
    while (frames > 0) {
      const std::int64_t o = r.contact_offset[frames - 1], c = r.contact_count[frames - 1];
      if (o >= 0 && c >= 0 && static_cast<hsize_t>(o + c) <= table) break;
      --frames;
    }
    r.contact_offset.resize(frames);
    r.contact_count.resize(frames);
  }
  // The writer's committed count bounds what a killed run left consistent.
  std::int64_t committed = -1;
  if (h5::exists(f, io::kFramesFlushed)) {
    committed = h5::read_array<std::int64_t>(f, io::kFramesFlushed, 1, w, io::kRecordHint)[0];
  } else if (h5::has_attr(f, io::kFramesFlushedAttr)) {  // records written before the dataset
    committed = h5::read_attr_int(f, "/", io::kFramesFlushedAttr, w);
  }
  if (committed >= 0) frames = std::min(frames, static_cast<hsize_t>(committed));
  r.frames = static_cast<int>(frames);
  r.checkpoint = h5::exists(f, "/checkpoint");
  // A running (or killed) record keeps its checkpoint in its own file.
  const std::string suffix = ".partial";
  std::error_code ec;
  if (!r.checkpoint && path.size() > suffix.size() && path.ends_with(suffix)) {
    const std::string sidecar = io::checkpoint_sidecar(path.substr(0, path.size() - suffix.size()));
    if (std::filesystem::exists(sidecar, ec)) {
      r.checkpoint = true;
      r.sidecar = sidecar;
    }
  }
  const std::string list = std::string(io::kFrameCheckpoints) + "/frames";
  r.base = path.ends_with(suffix) ? path.substr(0, path.size() - suffix.size()) : path;
  if (h5::exists(f, list)) {
    h5::Id d = h5::open_dataset(f, list, w, io::kRecordHint);
    const std::vector<hsize_t> dims = h5::shape(d);
    if (dims.size() != 1 || dims[0] > static_cast<hsize_t>(r.frames)) {
      h5::fail(w, list + " lists more frame checkpoints than the record has frames (damaged?)");
    }
    r.frame_checkpoints = h5::read_array<std::int64_t>(f, list, -1, w, io::kRecordHint);
  } else if (path.ends_with(suffix)) {
    r.frame_checkpoints = io::frame_checkpoint_sidecars(r.base);
    r.frame_checkpoint_files = true;
  }
}

RecordReader::~RecordReader() = default;
RecordReader::RecordReader(RecordReader&&) noexcept = default;
RecordReader& RecordReader::operator=(RecordReader&&) noexcept = default;

const RecordMeta& RecordReader::meta() const {
  return impl_->meta;
}
const RecordStatic& RecordReader::statics() const {
  return impl_->statics;
}
int RecordReader::frame_count() const {
  return impl_->frames;
}
FrameFields RecordReader::fields() const {
  return impl_->fields;
}
bool RecordReader::has_checkpoint() const {
  return impl_->checkpoint;
}
const std::string& RecordReader::path() const {
  return impl_->path;
}

RecordFrame RecordReader::frame(int k) const {
  const Impl& r = *impl_;
  const h5::Where& w = r.w;
  if (k < 0 || k >= r.frames) {
    h5::fail(w, "frame " + std::to_string(k) + " out of range (the record holds " +
                    std::to_string(r.frames) + " frames)");
  }
  const auto row = static_cast<hsize_t>(k);
  const auto n = static_cast<std::size_t>(r.n);
  RecordFrame out;
  h5::read_rows(r.time, H5T_NATIVE_DOUBLE, row, 1, &out.time, "/frames/time", w);
  h5::read_rows(r.step, H5T_NATIVE_INT64, row, 1, &out.step, "/frames/step", w);
  for (std::size_t a = 0; a < std::size(kFrameArrays); ++a) {
    std::vector<double>& v = out.*kFrameArrays[a].frame;
    v.resize(n);
    h5::read_rows(r.arrays[a], H5T_NATIVE_DOUBLE, row, 1, v.data(), kFrameArrays[a].path, w);
  }
  if (r.fields.stress) {
    out.stress.resize(4 * n);
    h5::read_rows(r.stress, H5T_NATIVE_DOUBLE, row, 1, out.stress.data(), "/frames/stress", w);
  }
  if (r.fields.coordination) {
    out.coordination.resize(n);
    h5::read_rows(r.coordination, H5T_NATIVE_INT32, row, 1, out.coordination.data(),
                  "/frames/coordination", w);
  }
  if (r.fields.contacts) {
    const auto offset = static_cast<hsize_t>(r.contact_offset[row]);
    const auto count = static_cast<hsize_t>(r.contact_count[row]);
    out.contacts.resize(count);
    h5::read_rows(r.contacts, r.contact_mtype, offset, count, out.contacts.data(),
                  "/frames/contacts", w);
  }
  return out;
}

std::vector<double> RecordReader::times() const {
  const Impl& r = *impl_;
  std::vector<double> t(static_cast<std::size_t>(r.frames));
  h5::read_rows(r.time, H5T_NATIVE_DOUBLE, 0, t.size(), t.data(), "/frames/time", r.w);
  return t;
}

std::vector<std::int64_t> RecordReader::steps() const {
  const Impl& r = *impl_;
  std::vector<std::int64_t> s(static_cast<std::size_t>(r.frames));
  h5::read_rows(r.step, H5T_NATIVE_INT64, 0, s.size(), s.data(), "/frames/step", r.w);
  return s;
}

std::vector<int> RecordReader::restart_frames() const {
  const Impl& r = *impl_;
  std::vector<int> out;
  for (const std::int64_t k : r.frame_checkpoints) {
    if (k >= 0 && k < r.frames) out.push_back(static_cast<int>(k));
  }
  // The final checkpoint is the state of the last frame when it was taken
  // right after that frame (the end of a run).
  if (r.checkpoint && r.frames > 0 && r.sidecar.empty()) {
    const std::int64_t fc = io::checkpoint_frame_count(r.file, "/checkpoint", r.w);
    std::int64_t last_step = 0;
    h5::read_rows(r.step, H5T_NATIVE_INT64, static_cast<hsize_t>(r.frames - 1), 1, &last_step,
                  "/frames/step", r.w);
    if (fc == r.frames && io::checkpoint_step(r.file, "/checkpoint", r.w) == last_step) {
      out.push_back(r.frames - 1);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

World RecordReader::load_frame_state(int k, int threads) const {
  const Impl& r = *impl_;
  const std::vector<int> ok = restart_frames();
  if (!std::binary_search(ok.begin(), ok.end(), k)) {
    h5::fail(r.w, "frame " + std::to_string(k) + " has no full state stored");
  }
  std::int64_t step = 0;
  h5::read_rows(r.step, H5T_NATIVE_INT64, static_cast<hsize_t>(k), 1, &step, "/frames/step", r.w);
  const auto check = [&](World w) {
    if (w.step_count() != step) {
      h5::fail(r.w, "the stored state of frame " + std::to_string(k) + " is at step " +
                        std::to_string(w.step_count()) + ", the frame at step " +
                        std::to_string(step) + " (damaged record?)");
    }
    return w;
  };
  if (std::find(r.frame_checkpoints.begin(), r.frame_checkpoints.end(), k) !=
      r.frame_checkpoints.end()) {
    if (r.frame_checkpoint_files) {
      const std::string file = io::frame_checkpoint_sidecar(r.base, k);
      const h5::Where fw = io::where(file);
      h5::Id fh = h5::open_file(file, false, fw);
      return check(io::read_checkpoint_group(fh, "/checkpoint", threads, fw));
    }
    return check(io::read_checkpoint_group(r.file, io::frame_checkpoint_group(k), threads, r.w));
  }
  return check(io::read_checkpoint_group(r.file, "/checkpoint", threads, r.w));
}

World RecordReader::load_checkpoint(int threads) const {
  const Impl& r = *impl_;
  if (!r.checkpoint) {
    h5::fail(r.w, "has no /checkpoint (the run wrote none; set a checkpoint cadence)");
  }
  if (!r.sidecar.empty()) {
    const h5::Where sw = io::where(r.sidecar);
    h5::Id file = h5::open_file(r.sidecar, false, sw);
    return io::read_checkpoint_group(file, "/checkpoint", threads, sw);
  }
  return io::read_checkpoint_group(r.file, "/checkpoint", threads, r.w);
}

}  // namespace rubble
