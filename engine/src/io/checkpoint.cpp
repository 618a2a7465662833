// checkpoint.cpp — the /checkpoint group and standalone checkpoint files.
//
// A checkpoint holds a WorldState (rubble/world.hpp), exactly what
// World::step() reads: the definition, the particle arrays of kStateArrays
// (including the derived mass/inertia and their inverses, so a reload never
// recomputes them), the last forces, the gravity cache (kept between
// refreshes when gravity_every > 1), the contact list with its spring
// history, step_count, time and forces_current (attribute forces_valid).
// Loading reads the state and restores a world from it. The broadphase is
// not stored: its pair list is a deterministic function of positions and
// radii and is rebuilt on the first step, and candidate pairs are only a
// superset filter for the narrow phase.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "io/checkpoint_io.hpp"
#include "io/format.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/world.hpp"

namespace rubble::io {

namespace {

// Counters, by attribute name.
struct CounterRef {
  const char* name;
  std::int64_t Counters::*member;
};

constexpr CounterRef kCounters[] = {
    {"counters.steps", &Counters::steps},
    {"counters.gravity_evaluations", &Counters::gravity_evaluations},
    {"counters.contact_evaluations", &Counters::contact_evaluations},
    {"counters.proxy_moves", &Counters::proxy_moves},
    {"counters.sliding_events", &Counters::sliding_events},
    {"counters.rolling_events", &Counters::rolling_events},
};

}  // namespace

void write_checkpoint_group(hid_t file, const std::string& name, const World& world,
                            std::int64_t frame_count, const h5::Where& w) {
  const WorldState s = world.snapshot();
  h5::Id g = h5::create_group(file, name, w);
  write_world_def(g, s.def, w);
  h5::write_attr(g, "n", static_cast<std::int64_t>(s.size()), w);
  h5::write_attr(g, "step_count", s.step_count, w);
  h5::write_attr(g, "time", s.time, w);
  h5::write_attr_bool(g, "forces_valid", s.forces_current, w);
  h5::write_attr(g, "frame_count", frame_count, w);
  h5::write_attr(g, "state_hash", world.state_hash(), w);
  for (const CounterRef& c : kCounters) h5::write_attr(g, c.name, s.counters.*c.member, w);
  for (const StateArray& a : kStateArrays) {
    const std::string path = name + "/" + a.name;
    h5::write_array<double>(file, path, std::span<const double>(s.*a.member), w);
    h5::write_unit(file, path, a.unit, w);
  }
  h5::write_contacts(file, name + "/contacts", s.contacts, w);
  write_contact_units(file, name + "/contacts", w);
  if (!s.gravity_tree_x.empty()) {
    for (const auto& [member, suffix] :
         {std::pair{&WorldState::gravity_tree_x, "/gravity_tree_x"},
          std::pair{&WorldState::gravity_tree_y, "/gravity_tree_y"}}) {
      h5::write_array<double>(file, name + suffix, std::span<const double>(s.*member), w);
      h5::write_unit(file, name + suffix, "m", w);
    }
  }
}

World read_checkpoint_group(hid_t file, const std::string& name, int threads, const h5::Where& w) {
  h5::Id g = h5::open_group(file, name, w, kCheckpointHint);
  // Read everything before building the world, so a damaged file fails
  // with the file's name rather than half-way through.
  WorldState s;
  s.def = read_world_def(g, name, w);
  if (threads > 0) s.def.threads = threads;
  const std::int64_t n = h5::read_attr_int(g, name, "n", w);
  if (n < 0 || n > s.def.capacity) {
    h5::fail(w, name + ": n = " + std::to_string(n) + " does not fit capacity " +
                    std::to_string(s.def.capacity));
  }
  for (const StateArray& a : kStateArrays) {
    s.*a.member = h5::read_array<double>(file, name + "/" + a.name, n, w, kCheckpointHint);
  }
  s.contacts = h5::read_contacts(file, name + "/contacts", w, kCheckpointHint);
  // Sliced gravity: the positions of the cycle's tree (absent otherwise).
  if (h5::exists(file, name + "/gravity_tree_x")) {
    s.gravity_tree_x =
        h5::read_array<double>(file, name + "/gravity_tree_x", n, w, kCheckpointHint);
    s.gravity_tree_y =
        h5::read_array<double>(file, name + "/gravity_tree_y", n, w, kCheckpointHint);
  }
  s.step_count = h5::read_attr_int(g, name, "step_count", w);
  s.time = h5::read_attr_double(g, name, "time", w);
  for (const CounterRef& c : kCounters) {
    s.counters.*c.member = h5::read_attr_int(g, name, c.name, w);
  }
  s.forces_current = h5::read_attr_bool(g, name, "forces_valid", w);

  World world = [&] {
    try {
      return World(s);
    } catch (const Error& e) {
      h5::fail(w, name + ": stored state rejected: " + e.what());
    }
  }();
  // The stored hash proves the reload is bit-exact (and catches a reader
  // that forgot a field the engine hashes).
  if (h5::has_attr(g, "state_hash")) {
    const std::uint64_t stored = h5::read_attr_uint(g, name, "state_hash", w);
    if (stored != world.state_hash()) {
      h5::fail(w, name + ": state hash of the reloaded world differs from the stored one " +
                      "(damaged checkpoint, or written by an incompatible engine)");
    }
  }
  return world;
}

std::int64_t checkpoint_frame_count(hid_t file, const std::string& name, const h5::Where& w) {
  h5::Id g = h5::open_group(file, name, w, kCheckpointHint);
  return h5::read_attr_int(g, name, "frame_count", w);
}

std::string checkpoint_sidecar(const std::string& record_path) {
  const std::string ext = ".h5";
  std::string base = record_path;
  if (base.size() > ext.size() && base.ends_with(ext)) base.resize(base.size() - ext.size());
  return base + ".checkpoint.h5";
}

std::string frame_checkpoint_sidecar(const std::string& record_path, std::int64_t frame) {
  const std::string c = checkpoint_sidecar(record_path);
  const std::string tail = ".checkpoint.h5";
  return c.substr(0, c.size() - tail.size()) + ".frame-" + std::to_string(frame) + tail;
}

std::vector<std::int64_t> frame_checkpoint_sidecars(const std::string& record_path) {
  namespace fs = std::filesystem;
  const std::string probe = fs::path(frame_checkpoint_sidecar(record_path, 0)).filename().string();
  const std::string head = probe.substr(0, probe.size() - std::string("0.checkpoint.h5").size());
  const std::string tail = ".checkpoint.h5";
  fs::path dir = fs::path(record_path).parent_path();
  if (dir.empty()) dir = ".";
  std::vector<std::int64_t> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= head.size() + tail.size() || !name.starts_with(head) ||
        !name.ends_with(tail)) {
      continue;
    }
    const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
    if (digits.size() > 12 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    out.push_back(std::stoll(digits));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string frame_checkpoint_group(std::int64_t frame) {
  return std::string(kFrameCheckpoints) + "/frame_" + std::to_string(frame);
}

std::int64_t checkpoint_step(hid_t file, const std::string& name, const h5::Where& w) {
  h5::Id g = h5::open_group(file, name, w, kCheckpointHint);
  return h5::read_attr_int(g, name, "step_count", w);
}

void write_checkpoint_file(const std::string& path, const World& world, std::int64_t frame_count) {
  const h5::Where w = io::where(path);
  std::error_code ec;
  const std::string partial = path + ".partial";
  try {
    h5::Id file = h5::create_file(partial, w);
    io::write_provenance(file, io::kCheckpointFormat, w);
    io::write_checkpoint_group(file, "/checkpoint", world, frame_count, w);
    h5::check_status(H5Fflush(file, H5F_SCOPE_LOCAL), w, "flush");
  } catch (...) {
    std::filesystem::remove(partial, ec);
    throw;
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) h5::fail(w, "cannot rename " + partial + " into place: " + ec.message());
}

}  // namespace rubble::io

namespace rubble {

void save_checkpoint(const World& world, const std::string& path, bool overwrite) {
  const h5::Where w = io::where(path);
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) {
    h5::fail(w, "already exists; refusing to overwrite it (pass overwrite / --force)");
  }
  io::write_checkpoint_file(path, world, -1);
}

World load_checkpoint(const std::string& path, int threads) {
  const h5::Where w = io::where(path);
  h5::Id file = h5::open_file(path, false, w);
  // A record holds a checkpoint too; accept either kind of file.
  const std::string format =
      h5::has_attr(file, "format") ? h5::read_attr_string(file, "/", "format", w) : "";
  io::check_provenance(file,
                       format == io::kRecordFormat ? io::kRecordFormat : io::kCheckpointFormat, w);
  return io::read_checkpoint_group(file, "/checkpoint", threads, w);
}

}  // namespace rubble
