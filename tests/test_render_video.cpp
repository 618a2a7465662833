// test_render_video.cpp — MP4 writing, checked with ffprobe.
#include "rubble/render/video.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "rubble/error.hpp"

namespace rubble::render {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(RUBBLE_BINARY_DIR) / name).string();
}

std::string run(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return out;
  std::array<char, 256> buf{};
  while (fgets(buf.data(), int(buf.size()), pipe.get())) out += buf.data();
  return out;
}

Image frame(int w, int h, int k) {
  // A moving bar so consecutive frames differ.
  Image img(w, h, {0, 0, 0, 1});
  for (int y = 0; y < h; ++y)
    for (int x = (k * 4) % w; x < std::min(w, (k * 4) % w + 16); ++x) {
      std::uint8_t* p = img.pixel(x, y);
      p[0] = 255, p[1] = std::uint8_t(8 * k), p[2] = 40;
    }
  return img;
}

TEST(Video, WritesAnH264Mp4ThatFfprobeReads) {
  const std::string path = temp_path("test_render_video.mp4");
  VideoWriter v;
  v.open(path, 320, 240, 30);
  EXPECT_EQ(v.encoder_name(), "libx264");  // Debian's FFmpeg has it
  EXPECT_TRUE(v.warning().empty());
  for (int k = 0; k < 30; ++k) v.add(frame(320, 240, k));
  v.close();
  EXPECT_EQ(v.frames(), 30);
  const std::string probe =
      run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
          "stream=codec_name,pix_fmt,width,height,nb_read_frames:format=duration "
          "-of default=noprint_wrappers=1 '" +
          path + "'");
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("pix_fmt=yuv420p"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=320"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=30"), std::string::npos) << probe;
  // 30 frames at 30 fps: one second (the container rounds to the ms).
  const auto d = probe.find("duration=");
  ASSERT_NE(d, std::string::npos) << probe;
  EXPECT_NEAR(std::stod(probe.substr(d + 9)), 1.0, 0.05);
}

TEST(Video, FaststartPutsTheIndexFirst) {
  const std::string path = temp_path("test_render_video_faststart.mp4");
  VideoWriter v;
  v.open(path, 64, 64, 10);
  for (int k = 0; k < 5; ++k) v.add(frame(64, 64, k));
  v.close();
  // With +faststart the 'moov' atom precedes 'mdat'.
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  ASSERT_TRUE(f);
  std::string head(4096, '\0');
  head.resize(std::fread(head.data(), 1, head.size(), f.get()));
  const auto moov = head.find("moov"), mdat = head.find("mdat");
  ASSERT_NE(moov, std::string::npos);
  EXPECT_TRUE(mdat == std::string::npos || moov < mdat);
}

TEST(Video, OddSizeDropsTheLastColumnAndRow) {
  const std::string path = temp_path("test_render_video_odd.mp4");
  VideoWriter v;
  v.open(path, 65, 33, 10);
  for (int k = 0; k < 3; ++k) v.add(frame(65, 33, k));
  v.close();
  const std::string probe =
      run("ffprobe -v error -show_entries stream=width,height "
          "-of default=noprint_wrappers=1 '" +
          path + "'");
  EXPECT_NE(probe.find("width=64"), std::string::npos) << probe;
  EXPECT_NE(probe.find("height=32"), std::string::npos) << probe;
}

TEST(Video, ErrorsNameTheProblem) {
  VideoWriter v;
  EXPECT_THROW(v.add(frame(8, 8, 0)), Error);
  EXPECT_THROW(v.open("/nonexistent/dir/x.mp4", 64, 64, 10), Error);
  EXPECT_FALSE(v.is_open());
  v.open(temp_path("test_render_video_size.mp4"), 64, 64, 10);
  try {
    v.add(frame(32, 32, 0));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("32x32"), std::string::npos);
  }
  v.close();
}

}  // namespace
}  // namespace rubble::render
