// test_record_xdmf.cpp — write_xdmf: a well-formed XDMF sidecar whose
// temporal collection references every frame of the record by hyperslab.
#include <cstdio>
#include <filesystem>

#include "test_record_util.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

// Checks that start and end tags nest properly (skipping the prolog,
// DOCTYPE and comments) and returns the number of elements, or -1.
int balanced_elements(const std::string& xml) {
  std::vector<std::string> open;
  int elements = 0;
  std::size_t pos = 0;
  while ((pos = xml.find('<', pos)) != std::string::npos) {
    const std::size_t end = xml.find('>', pos);
    if (end == std::string::npos) return -1;
    const std::string tag = xml.substr(pos + 1, end - pos - 1);
    pos = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return -1;
      open.pop_back();
      continue;
    }
    ++elements;
    const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
    if (tag.back() != '/') open.push_back(name);
  }
  return open.empty() ? elements : -1;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(RecordXdmf, ReferencesEveryFrameByHyperslab) {
  const std::string dir = test::temp_dir("xmf");
  const std::string rec_path = dir + "/record.h5";
  World world = test::make_cluster(4);
  std::vector<double> times;
  {
    RecordWriter rec(rec_path, {}, world, {.stress = true, .coordination = true}, false);
    const std::vector<double> stress(4 * 16, 0.0);
    const std::vector<std::int32_t> z(16, 3);
    for (int f = 0; f < 5; ++f) {
      rec.append_frame(world, &stress, &z);
      times.push_back(world.time());
      world.step(3);
    }
    rec.close();
  }
  write_xdmf(rec_path, dir + "/record.xmf");
  const std::string xml = test::read_bytes(dir + "/record.xmf");
  ASSERT_FALSE(xml.empty());
  EXPECT_FALSE(fs::exists(dir + "/record.xmf.partial"));
  EXPECT_GT(balanced_elements(xml), 0) << xml.substr(0, 2000);

  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count(xml, "<Grid Name=\"step "), 5u);
  EXPECT_EQ(count(xml, "TopologyType=\"Polyvertex\" NumberOfElements=\"16\""), 5u);
  EXPECT_EQ(count(xml, "GeometryType=\"X_Y\""), 5u);
  // The record is named relative to the .xmf, with the full dataset shape.
  EXPECT_EQ(count(xml,
                  "Dimensions=\"5 16\" NumberType=\"Float\" Precision=\"8\" "
                  "Format=\"HDF\">record.h5:/frames/x<"),
            5u);
  EXPECT_EQ(count(xml, "record.h5:/static/radius"), 5u);
  EXPECT_EQ(count(xml, "record.h5:/frames/coordination"), 5u);
  EXPECT_EQ(count(xml, "Dimensions=\"5 16 4\""), 20u);  // 4 stress components
  for (const char* a : {"radius", "vx", "vy", "omega", "angle", "fx", "fy", "torque",
                        "coordination", "stress_xx", "stress_yy"}) {
    std::string tag = "<Attribute Name=\"";
    tag.append(a).append("\"");
    EXPECT_EQ(count(xml, tag), 5u) << a;
  }
  // Frame k selects row k: start "k 0", stride "1 1", count "1 16".
  for (int k = 0; k < 5; ++k) {
    char slab[64];
    std::snprintf(slab, sizeof slab, ">%d 0  1 1  1 16<", k);
    EXPECT_EQ(count(xml, slab), 10u) << k;  // x, y and 8 attributes
    char t[64];
    std::snprintf(t, sizeof t, "<Time Value=\"%.17g\"/>", times[static_cast<std::size_t>(k)]);
    EXPECT_EQ(count(xml, t), 1u) << t;
  }
}

TEST(RecordXdmf, DrawsTheContactNetworkAsPolylines) {
  const std::string dir = test::temp_dir("net");
  const std::string rec_path = dir + "/record.h5";
  World world = test::make_cluster(4);
  std::vector<std::size_t> counts;
  {
    RecordWriter rec(rec_path, {}, world, {.contacts = true}, false);
    for (int f = 0; f < 3; ++f) {
      rec.append_frame(world);
      counts.push_back(world.contacts().size());
      world.step(3);
    }
    rec.close();
  }
  // Contacts exist from the first step on: frame 0 has none (a topology
  // without data), the later frames have some.
  ASSERT_EQ(counts[0], 0u);
  ASSERT_GT(counts[1], 0u);
  write_xdmf(rec_path, dir + "/record.xmf");
  const std::string xml = test::read_bytes(dir + "/record.xmf");
  EXPECT_GT(balanced_elements(xml), 0);
  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 2u);  // particles, contacts
  EXPECT_EQ(count(xml, "<Grid Name=\"contacts step "), 3u);
  EXPECT_EQ(count(xml, "NumberOfElements=\"0\" NodesPerElement=\"2\"/>"), 1u);
  for (std::size_t c : counts) {
    EXPECT_GE(count(xml, "TopologyType=\"Polyline\" NumberOfElements=\"" + std::to_string(c) +
                             "\" NodesPerElement=\"2\""),
              1u);
  }
  for (const char* a : {"fn", "ft", "mr", "flags", "sliding", "rolling"}) {
    std::string tag = "<Attribute Name=\"";
    tag.append(a).append("\" AttributeType=\"Scalar\" Center=\"Cell\"");
    EXPECT_EQ(count(xml, tag), 2u) << a;
  }
  EXPECT_EQ(count(xml, "record.contacts.h5:/pairs"), 2u);
  EXPECT_TRUE(fs::exists(dir + "/record.contacts.h5"));
  EXPECT_FALSE(fs::exists(dir + "/record.contacts.h5.partial"));
}

TEST(RecordXdmf, NoContactNetworkWithoutContacts) {
  const std::string dir = test::temp_dir("nonet");
  World world = test::make_cluster(3);
  RecordWriter rec(dir + "/record.h5", {}, world, {}, false);
  rec.append_frame(world);
  rec.close();
  write_xdmf(dir + "/record.h5", dir + "/record.xmf");
  const std::string xml = test::read_bytes(dir + "/record.xmf");
  EXPECT_EQ(count(xml, "Polyline"), 0u);
  EXPECT_FALSE(fs::exists(dir + "/record.contacts.h5"));
}

TEST(RecordXdmf, NamesTheRecordRelativeToTheSidecar) {
  const std::string dir = test::temp_dir("rel");
  fs::create_directories(dir + "/run");
  fs::create_directories(dir + "/views");
  World world = test::make_cluster(3);
  RecordWriter rec(dir + "/run/record.h5", {}, world, {}, false);
  rec.append_frame(world);
  rec.close();
  write_xdmf(dir + "/run/record.h5", dir + "/views/run.xmf");
  const std::string xml = test::read_bytes(dir + "/views/run.xmf");
  EXPECT_NE(xml.find(">../run/record.h5:/frames/x<"), std::string::npos);
}

TEST(RecordXdmf, FailsWithTheRecordsName) {
  const std::string dir = test::temp_dir("err");
  const std::string msg = test::error_of([&] { write_xdmf(dir + "/none.h5", dir + "/none.xmf"); });
  EXPECT_EQ(msg, dir + "/none.h5: no such file");
  EXPECT_FALSE(fs::exists(dir + "/none.xmf"));
}

}  // namespace
}  // namespace rubble
