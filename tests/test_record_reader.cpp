// test_record_reader.cpp — RecordReader: clear errors for truncated,
// foreign and incomplete files, and frames cut short by a killed writer.
#include <hdf5.h>

#include <filesystem>

#include "test_record_util.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;
using test::error_of;

// A finished record of `frames` frames with contacts.
std::string write_record(const std::string& dir, int frames) {
  const std::string path = dir + "/record.h5";
  World world = test::make_cluster(6);
  RecordMeta meta;
  meta.scenario_name = "reader-test";
  RecordWriter rec(path, meta, world, {.contacts = true}, false);
  for (int f = 0; f < frames; ++f) {
    rec.append_frame(world);
    world.step(3);
  }
  rec.close();
  return path;
}

TEST(RecordReader, ReadsWhatTheWriterWrote) {
  const std::string path = write_record(test::temp_dir("ok"), 4);
  RecordReader r(path);
  EXPECT_EQ(r.meta().scenario_name, "reader-test");
  EXPECT_EQ(r.frame_count(), 4);
  EXPECT_EQ(r.frame(3).step, 9);
  EXPECT_EQ(r.steps(), (std::vector<std::int64_t>{0, 3, 6, 9}));
  ASSERT_EQ(r.times().size(), 4u);
  EXPECT_EQ(r.times()[3], r.frame(3).time);
  EXPECT_EQ(r.path(), path);
  EXPECT_EQ(r.statics().radius.size(), 36u);
}

TEST(RecordReader, NamesAMissingOrNonHdf5File) {
  const std::string dir = test::temp_dir("nf");
  EXPECT_EQ(error_of([&] { RecordReader(dir + "/nope.h5"); }), dir + "/nope.h5: no such file");
  test::write_bytes(dir + "/text.h5", "this is not HDF5");
  EXPECT_EQ(error_of([&] { RecordReader(dir + "/text.h5"); }), dir + "/text.h5: not an HDF5 file");
}

TEST(RecordReader, ReportsATruncatedFile) {
  const std::string dir = test::temp_dir("trunc");
  const std::string path = write_record(dir, 20);
  const std::string cut = dir + "/cut.h5";
  const std::string bytes = test::read_bytes(path);
  test::write_bytes(cut, bytes.substr(0, bytes.size() / 2));
  const std::string msg = error_of([&] { RecordReader{cut}; });
  EXPECT_EQ(msg.rfind(cut + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  // The original is untouched and still reads.
  EXPECT_EQ(RecordReader(path).frame_count(), 20);
}

TEST(RecordReader, NamesTheFirstDatasetAForeignFileLacks) {
  const std::string path = test::temp_dir("foreign") + "/foreign.h5";
  {
    // Some other program's HDF5 file: one dataset, no rubble attributes.
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t n = 3;
    const double v[3] = {1, 2, 3};
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d =
        H5Dcreate2(f, "/data", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
    H5Sclose(space);
    H5Fclose(f);
  }
  EXPECT_EQ(error_of([&] { RecordReader{path}; }),
            path + ": missing dataset /static/radius (truncated or not a rubble record?)");
}

TEST(RecordReader, NamesADatasetMissingFromARecord) {
  const std::string dir = test::temp_dir("missing");
  const std::string path = write_record(dir, 3);
  for (const char* name : {"/frames/x", "/frames/contacts", "/static/mass"}) {
    SCOPED_TRACE(name);
    const std::string copy = dir + "/copy.h5";
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    const hid_t f = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, name, H5P_DEFAULT), 0);
    H5Fclose(f);
    EXPECT_EQ(error_of([&] { RecordReader{copy}; }),
              copy + ": missing dataset " + name + " (truncated or not a rubble record?)");
  }
}

TEST(RecordReader, RejectsACheckpointFileByName) {
  const std::string path = test::temp_dir("ckpt") + "/state.h5";
  World world = test::make_cluster(3);
  save_checkpoint(world, path);
  EXPECT_EQ(error_of([&] { RecordReader{path}; }),
            path + ": is a 'rubble-checkpoint' file, expected a 'rubble-record' file");
}

TEST(RecordReader, RejectsANewerFormatVersion) {
  const std::string dir = test::temp_dir("ver");
  const std::string path = write_record(dir, 1);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  const std::int64_t v = 99;
  H5Awrite(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  H5Fclose(f);
  const std::string msg = error_of([&] { RecordReader{path}; });
  EXPECT_NE(msg.find("format_version 99 is not readable"), std::string::npos) << msg;
}

// A writer killed in the middle of a frame may leave some datasets one row
// longer than the others, or a frame not yet committed: neither is read.
TEST(RecordReader, IgnoresAFrameTheWriterDidNotFinish) {
  const std::string dir = test::temp_dir("half");
  const std::string path = write_record(dir, 5);
  auto extend = [&](const char* name, std::vector<hsize_t> dims) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(H5Dset_extent(d, dims.data()), 0);
    H5Dclose(d);
    H5Fclose(f);
  };
  // Heavy data written for a 6th frame, its time and step not yet.
  extend("/frames/x", {6, 36});
  extend("/frames/vx", {6, 36});
  EXPECT_EQ(RecordReader(path).frame_count(), 5);
  // Everything extended, but the frame count never committed.
  for (const auto& a : {"/frames/y", "/frames/vy", "/frames/angle", "/frames/omega", "/frames/fx",
                        "/frames/fy", "/frames/torque"}) {
    extend(a, {6, 36});
  }
  extend("/frames/time", {6});
  extend("/frames/step", {6});
  extend("/frames/contact_offset", {6});
  extend("/frames/contact_count", {6});
  EXPECT_EQ(RecordReader(path).frame_count(), 5);
}

// The committed count is the one-element dataset /frames_flushed, rewritten
// in place (never a root attribute, whose rewrite under SWMR changes the
// root's dense attribute storage); records that kept it as a root
// attribute still read.
TEST(RecordReader, TheCommittedCountBoundsTheFramesInEitherForm) {
  const std::string dir = test::temp_dir("committed");
  const std::string path = write_record(dir, 5);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(H5Aexists(f, "frames_flushed"), 0);
  const hid_t d = H5Dopen2(f, "/frames_flushed", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  std::int64_t v = -1;
  ASSERT_GE(H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), 0);
  EXPECT_EQ(v, 5);
  v = 3;
  ASSERT_GE(H5Dwrite(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), 0);
  H5Dclose(d);
  H5Fclose(f);
  EXPECT_EQ(RecordReader(path).frame_count(), 3);

  // The older form: no dataset, a root attribute.
  const hid_t g = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Ldelete(g, "/frames_flushed", H5P_DEFAULT), 0);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(g, "frames_flushed", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  v = 2;
  ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &v), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Fclose(g);
  EXPECT_EQ(RecordReader(path).frame_count(), 2);
}

}  // namespace
}  // namespace rubble
