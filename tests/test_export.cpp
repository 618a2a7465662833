// test_export.cpp — rubble/export.hpp: the H5MD writer's contact tuple list
// and the text exports. The H5MD layout against the specification is
// checked by tests/h5md_check.py (python/tests/test_h5md.py).
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rubble/export.hpp"
#include "test_record_util.hpp"

namespace rubble {
namespace {

// Two spheres that meet, touch for a few frames and part: the contact list
// is empty, then not, then empty again.
std::string touch_and_part(const std::string& dir) {
  WorldDef def = default_world_def();
  def.capacity = 2;
  def.dt = 1e-3;
  World w(def);
  w.add_particle({.x = 0, .y = 0, .radius = 5});
  w.add_particle({.x = 10.2, .y = 0, .radius = 5});
  w.set_velocity(0, 0.5, 0);
  w.set_velocity(1, -0.5, 0);
  FrameFields fields;
  fields.contacts = true;
  const std::string path = dir + "/record.h5";
  RecordWriter rec(path, RecordMeta{}, w, fields, false);
  for (int k = 0; k < 60; ++k) {
    rec.append_frame(w);
    w.step(10);
  }
  rec.close();
  return path;
}

TEST(ExportH5md, FramesAfterTheLastContactHoldOnlyFillValues) {
  const std::string dir = test::temp_dir("h5md");
  const RecordReader rec(touch_and_part(dir));
  int last_touching = -1;
  for (int k = 0; k < rec.frame_count(); ++k) {
    if (!rec.frame(k).contacts.empty()) last_touching = k;
  }
  ASSERT_GT(last_touching, 0);
  ASSERT_LT(last_touching, rec.frame_count() - 1) << "the spheres must part within the record";

  const std::string out = dir + "/export.h5md";
  EXPECT_EQ(write_h5md(rec, out, 1, "test"), rec.frame_count());
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));

  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/connectivity/contacts/value", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t space = H5Dget_space(d);
  hsize_t dims[3] = {0, 0, 0};
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 3);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], static_cast<hsize_t>(rec.frame_count()));
  EXPECT_EQ(dims[1], 1u);  // one pair at the most
  EXPECT_EQ(dims[2], 2u);
  std::vector<std::int32_t> ij(dims[0] * dims[1] * dims[2]);
  EXPECT_GE(H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ij.data()), 0);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  for (int k = 0; k < rec.frame_count(); ++k) {
    const bool touching = !rec.frame(k).contacts.empty();
    EXPECT_EQ(ij[2 * k], touching ? 0 : -1) << "frame " << k;
    EXPECT_EQ(ij[2 * k + 1], touching ? 1 : -1) << "frame " << k;
  }
}

TEST(ExportText, OneSnapshotPerExportedFrame) {
  const std::string dir = test::temp_dir("text");
  const RecordReader rec(touch_and_part(dir));
  EXPECT_EQ(write_xyz(rec, dir + "/a.xyz", 7), (rec.frame_count() + 6) / 7);
  EXPECT_EQ(write_lammps_dump(rec, dir + "/a.dump", 7), (rec.frame_count() + 6) / 7);
  const std::string dump = test::read_bytes(dir + "/a.dump");
  std::size_t snapshots = 0;
  for (std::size_t at = dump.find("ITEM: TIMESTEP"); at != std::string::npos;
       at = dump.find("ITEM: TIMESTEP", at + 1)) {
    ++snapshots;
  }
  EXPECT_EQ(snapshots, static_cast<std::size_t>((rec.frame_count() + 6) / 7));
  EXPECT_THROW(write_xyz(rec, dir + "/b.xyz", 0), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/b.xyz"));
}

}  // namespace
}  // namespace rubble
