// record_resume.cpp — RecordWriter::resume(): continuing a record from its
// last checkpoint without ever modifying the record it starts from.
//
// The record to resume is only read: its metadata, static data and the
// frames up to the checkpoint are copied into a new file
// "<path>.partial.resume", which is switched to SWMR writing and then
// renamed over "<path>.partial". A resume that fails (damaged file, hash
// mismatch, a kill half-way) leaves the record byte for byte as it was; a
// finished <path> stays in place until the resumed run's close() replaces
// it.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/checkpoint_io.hpp"
#include "io/format.hpp"
#include "io/record_layout.hpp"
#include "io/record_writer_impl.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {

namespace fs = std::filesystem;
using io::kFrameArrays;

namespace {

// Copies every attribute of src onto dst (the root metadata of a record),
// in the file's own types; variable-length strings are read as such and
// their memory released afterwards.
void copy_attrs(hid_t src, hid_t dst, const h5::Where& w) {
  for (const std::string& name : h5::attr_names(src, w)) {
    h5::Id a(h5::check(H5Aopen(src, name.c_str(), H5P_DEFAULT), w, "open attribute " + name));
    h5::Id type(h5::check(H5Aget_type(a), w, "read the type of attribute " + name));
    h5::Id space(h5::check(H5Aget_space(a), w, "read the shape of attribute " + name));
    const hssize_t points = H5Sget_simple_extent_npoints(space);
    const std::size_t size = H5Tget_size(type);
    if (points < 0 || size == 0 || static_cast<std::size_t>(points) * size > (1u << 20)) {
      h5::fail(w, "attribute " + name + " on / has an implausible size (damaged record?)");
    }
    std::vector<unsigned char> buf(static_cast<std::size_t>(points) * size);
    h5::check_status(H5Aread(a, type, buf.data()), w, "read attribute " + name);
    h5::Id b(h5::check(H5Acreate2(dst, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), w,
                       "create attribute " + name));
    const herr_t status = H5Awrite(b, type, buf.data());
    if (H5Tdetect_class(type, H5T_VLEN) > 0 || H5Tis_variable_str(type) > 0) {
      H5Dvlen_reclaim(type, space, H5P_DEFAULT, buf.data());
    }
    h5::check_status(status, w, "write attribute " + name);
  }
}

// Appends frames [0, count) of the reader to the new record.
void copy_frames(const RecordReader& src, RecordWriter::Impl& r, int count) {
  const h5::Where& w = r.w;
  for (int k = 0; k < count; ++k) {
    const RecordFrame f = src.frame(k);
    for (std::size_t a = 0; a < std::size(kFrameArrays); ++a) {
      r.arrays[a].append((f.*kFrameArrays[a].frame).data(), 1, w);
    }
    if (r.fields.stress) r.stress.append(f.stress.data(), 1, w);
    if (r.fields.coordination) r.coordination.append(f.coordination.data(), 1, w);
    if (r.fields.contacts) {
      const auto offset = static_cast<std::int64_t>(r.contacts.rows());
      const auto n = static_cast<std::int64_t>(f.contacts.size());
      h5::pack_contacts(f.contacts, r.contact_rows);
      r.contacts.append(r.contact_rows.data(), f.contacts.size(), w);
      r.contact_offset.append(&offset, 1, w);
      r.contact_count.append(&n, 1, w);
    }
    r.time.append(&f.time, 1, w);
    r.step.append(&f.step, 1, w);
  }
  r.frames = count;
  if (count > 0) r.last_step = src.frame(count - 1).step;
}

// Creates `fresh` for r with the source's root attributes (then `extra`,
// replacing any of the same name), statics and frames [0, count), switched
// to SWMR writing.
void build_copy(RecordWriter::Impl& r, const RecordReader& src, hid_t in, const h5::Where& sw,
                const std::string& fresh, int count,
                const std::vector<std::pair<std::string, std::string>>& extra) {
  r.file = h5::create_file(fresh, r.w);
  r.contact_mtype = h5::contact_packed_native_type();
  r.fields = src.fields();
  r.n = static_cast<int>(src.statics().radius.size());
  copy_attrs(in, r.file, sw);
  for (const auto& [name, value] : extra) {
    if (h5::has_attr(r.file, name)) {
      h5::check_status(H5Adelete(r.file, name.c_str()), r.w, "replace attribute " + name);
    }
    io::write_extra_attr(r.file, name, value, r.w);
  }
  {
    // Rewritten rather than H5Ocopy'd: HDF5 1.10's object copy mishandles
    // string attributes.
    const RecordStatic& st = src.statics();
    h5::Id g = h5::create_group(r.file, "/static", r.w);
    h5::write_array<double>(r.file, "/static/radius", st.radius, r.w);
    h5::write_array<double>(r.file, "/static/mass", st.mass, r.w);
    h5::write_array<double>(r.file, "/static/inertia", st.inertia, r.w);
    h5::write_array<std::int32_t>(r.file, "/static/material", st.material, r.w);
    h5::write_unit(r.file, "/static/radius", "m", r.w);
    h5::write_unit(r.file, "/static/mass", "kg", r.w);
    h5::write_unit(r.file, "/static/inertia", "kg m^2", r.w);
    h5::write_unit(r.file, "/static/material", "1", r.w);
  }
  io::create_frames(r);
  copy_frames(src, r, count);
  io::start_swmr(r);
}

// Builds the new record in `fresh` (build(), which may throw) and moves it
// to r.partial; on any failure nothing of it is left and the source is
// untouched.
template <class Build>
void build_and_install(RecordWriter::Impl& r, const std::string& fresh, const char* what,
                       Build build) {
  std::error_code ec;
  try {
    build();
  } catch (...) {
    r.close_datasets();
    r.file.reset();
    fs::remove(fresh, ec);
    throw;
  }
  fs::rename(fresh, r.partial, ec);
  if (ec) {
    r.close_datasets();
    r.file.reset();
    fs::remove(fresh, ec);
    h5::fail(io::where(r.partial), std::string("cannot move the ") + what + " record into place");
  }
}

}  // namespace

RecordWriter RecordWriter::resume(const std::string& given) {
  // Either name of the record is accepted: <path> or <path>.partial.
  std::string path = given;
  const std::string suffix = ".partial";
  if (path.size() > suffix.size() && path.ends_with(suffix))
    path.resize(path.size() - suffix.size());
  auto impl = std::make_unique<Impl>();
  Impl& r = *impl;
  r.path = path;
  r.partial = path + suffix;
  std::error_code ec;

  // An interrupted run left <path>.partial (and its checkpoint file); a
  // finished record holds its checkpoint inside.
  const bool finished = !fs::exists(r.partial, ec);
  const std::string source = finished ? path : r.partial;
  if (finished && !fs::exists(path, ec)) {
    h5::fail(io::where(path), "no such record (nor " + r.partial + ")");
  }
  const h5::Where sw = io::where(source);
  const std::string sidecar = io::checkpoint_sidecar(path);
  const bool own_file = !finished && fs::exists(sidecar, ec);

  // Everything is checked read-only first, the checkpoint loaded (its
  // stored state hash verified) before anything is written.
  const RecordReader src(source);
  if (!src.has_checkpoint()) {
    h5::fail(sw, "has no /checkpoint to resume from (the run wrote none before it stopped)");
  }
  const std::string ckpt = own_file ? sidecar : source;
  const h5::Where cw = io::where(ckpt);
  std::int64_t fc = 0;
  const World world = [&] {
    h5::Id cf = h5::open_file(ckpt, false, cw);
    fc = io::checkpoint_frame_count(cf, "/checkpoint", cw);
    return io::read_checkpoint_group(cf, "/checkpoint", 1, cw);
  }();
  if (static_cast<std::size_t>(world.size()) != src.statics().radius.size()) {
    h5::fail(sw, "the checkpoint holds " + std::to_string(world.size()) +
                     " particles, the record " + std::to_string(src.statics().radius.size()));
  }
  if (fc < 0 || fc > src.frame_count()) {
    h5::fail(sw, "/checkpoint was taken after frame " + std::to_string(fc) + " but only " +
                     std::to_string(src.frame_count()) + " frames are readable (damaged record?)");
  }

  const std::string fresh = r.partial + ".resume";
  r.w = io::where(fresh);
  build_and_install(r, fresh, "resumed", [&] {
    h5::Id in = h5::open_file(source, false, sw);
    build_copy(r, src, in, sw, fresh, static_cast<int>(fc), {});
    // A checkpoint stored inside the record (a finished one, or one written
    // before checkpoints had their own file) gets its own file now.
    if (!own_file) io::write_checkpoint_file(sidecar, world, fc);
    // Frame checkpoints of the frames kept: an interrupted run's files stay,
    // a finished record's groups get their files back (close() stores them
    // again). Later frames are stepped again and write their own.
    if (finished) {
      if (h5::exists(in, std::string(io::kFrameCheckpoints) + "/frames")) {
        const std::string list = std::string(io::kFrameCheckpoints) + "/frames";
        for (const std::int64_t k :
             h5::read_array<std::int64_t>(in, list, -1, sw, io::kRecordHint)) {
          if (k < 0 || k >= fc) continue;
          const World fw = io::read_checkpoint_group(in, io::frame_checkpoint_group(k), 1, sw);
          io::write_checkpoint_file(io::frame_checkpoint_sidecar(path, k), fw, k + 1);
          r.frame_checkpoints.push_back(k);
        }
      }
    } else {
      for (const std::int64_t k : io::frame_checkpoint_sidecars(path)) {
        if (k < fc) r.frame_checkpoints.push_back(k);
      }
    }
  });
  r.checkpointed = true;
  r.w = io::where(path);
  return RecordWriter(std::move(impl));
}

}  // namespace rubble

namespace rubble {

RecordWriter RecordWriter::restart(const std::string& source, int frame, const std::string& path,
                                   bool overwrite) {
  auto impl = std::make_unique<Impl>();
  Impl& r = *impl;
  r.path = path;
  r.partial = path + ".partial";
  r.w = io::where(path);
  std::error_code ec;
  if (!overwrite && fs::exists(path, ec)) {
    h5::fail(r.w, "already exists; refusing to overwrite it (pass overwrite / --force)");
  }
  if (!overwrite && fs::exists(r.partial, ec)) {
    h5::fail(r.w, r.partial + " exists (an interrupted run?); pass overwrite / --force");
  }
  const h5::Where sw = io::where(source);
  const RecordReader src(source);
  const World world = src.load_frame_state(frame, 1);
  io::remove_leftovers(path);
  const std::string fresh = r.partial + ".creating";
  r.w = io::where(fresh);
  build_and_install(r, fresh, "new", [&] {
    h5::Id in = h5::open_file(source, false, sw);
    build_copy(r, src, in, sw, fresh, frame + 1,
               {{std::string(io::kExtraPrefix) + "restart.from", source},
                {std::string(io::kExtraPrefix) + "restart.frame", std::to_string(frame)}});
    io::write_checkpoint_file(io::checkpoint_sidecar(path), world, frame + 1);
    io::write_checkpoint_file(io::frame_checkpoint_sidecar(path, frame), world, frame + 1);
  });
  r.checkpointed = true;
  r.frame_checkpoints.push_back(frame);
  r.w = io::where(path);
  return RecordWriter(std::move(impl));
}

}  // namespace rubble
