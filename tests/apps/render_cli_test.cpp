// End-to-end tests of `ite render`: short clips are valid MP4/GIF files with the frames the trial
// needs, and bad input gets clear errors.
#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;
using ite::test::CliRun;
using ite::test::run_cli;

fs::path scratch(const std::string& name) { return ite::test::scratch_dir("render_test", name); }

std::string head(const fs::path& p, std::size_t n) {
  std::ifstream in(p, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

/// What ffprobe (Debian's ffmpeg) finds in the file: "codec,width,height,frames".
std::string probe(const fs::path& p) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" +
                          p.string() + "'";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[256];
  while (pipe != nullptr && std::fgets(buf, sizeof buf, pipe) != nullptr) {
    out += buf;
  }
  if (pipe != nullptr) {
    pclose(pipe);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) {
    out.pop_back();
  }
  return out;
}

/// the text just before `suffix` in `out` made of `chars` (std::regex is avoided: GCC 12 warns
/// falsely inside it under -O1 + ASan), or empty
std::string token_before(const std::string& out, const std::string& suffix,
                         const std::string& chars) {
  const std::size_t end = out.find(suffix);
  if (end == std::string::npos) {
    return "";
  }
  std::size_t begin = end;
  while (begin > 0 && chars.find(out[begin - 1]) != std::string::npos) {
    --begin;
  }
  return out.substr(begin, end - begin);
}

int printed_frames(const std::string& out) {
  const std::string n = token_before(out, " frames ->", "0123456789");
  return n.empty() ? -1 : std::stoi(n);
}

TEST(RenderCliTest, ShortMp4ClipOfTheReferenceGait) {
  const fs::path dir = scratch("mp4");
  const fs::path out = dir / "gait.mp4";
  const CliRun r = run_cli("render --reference --duration 0.6 --width 160 --height 120 --fps 20 "
                           "--quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(head(out, 8).substr(4, 4), "ftyp");  // an ISO media file
  // 0.6 s of trial at 20 fps: frames at 0, 0.05, ..., up to the last sample (>= 0.6 s)
  const int frames = printed_frames(r.out);
  EXPECT_GE(frames, 13);
  EXPECT_LE(frames, 14);
  EXPECT_EQ(probe(out), "h264,160,120," + std::to_string(frames));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1)
      << "the video only, no temporary file left";
  fs::remove_all(dir);
}

TEST(RenderCliTest, GifOfAMapEntryWithDamage) {
  const fs::path dir = scratch("gif");
  const fs::path out = dir / "entry.gif";
  const std::string map = std::string(ITE_SOURCE_DATA_DIR) + "/maps/hexapod_duty";
  const CliRun r = run_cli("render --map " + map + " --entry 0 --damage missing:1 --duration 0.3 "
                           "--width 96 --height 72 --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(head(out, 6), "GIF89a");
  EXPECT_THAT(probe(out), testing::StartsWith("gif,96,72,"));
  fs::remove_all(dir);
}

TEST(RenderCliTest, MujocoSimulatedTrialRendersToo) {
  const fs::path dir = scratch("mujoco");
  const fs::path out = dir / "mj.mp4";
  const CliRun r = run_cli("render --reference --physics mujoco --duration 0.3 --width 96 "
                           "--height 72 --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(probe(out), testing::StartsWith("h264,96,72,"));
  const CliRun bad = run_cli("render --reference --physics bullet --out " + out.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("bullet"));
  fs::remove_all(dir);
}

#ifdef ITE_WITH_MUJOCO
TEST(RenderCliTest, OwnMjcfRobotRendersTheTrialItIsEvaluatedOn) {
  const fs::path dir = scratch("mjcf");
  const fs::path out = dir / "quadruped.mp4";
  const std::string robot = "--robot mjcf:" + std::string(ITE_SOURCE_DATA_DIR)
                            + "/../examples/quadruped.xml";
  const std::string map = std::string(ITE_SOURCE_DATA_DIR) + "/maps/quadruped_duty";
  // the robot config's whole 5 s trial at 4 frames per second: frames at 0, 0.25, ..., 5 s
  const CliRun r = run_cli("render " + robot + " --map " + map + " --entry 7 --damage "
                           "missing:fl_thigh --fps 4 --width 64 --height 48 --quiet --out "
                           + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(printed_frames(r.out), 21);
  EXPECT_EQ(probe(out), "h264,64,48,21");
  // the video shows the trial `ite eval` scores: the same distance
  const CliRun csv = run_cli("map export --format csv " + map);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  std::istringstream rows(csv.out);
  std::string row;
  for (int i = 0; i <= 8; ++i) {  // the header and entries 0..7
    std::getline(rows, row);
  }
  std::vector<std::string> f;
  std::istringstream fields(row);
  for (std::string v; std::getline(fields, v, ',');) {
    f.push_back(v);
  }
  ASSERT_EQ(f.size(), 3U + 4U + 24U) << row;  // cell, evaluation, fitness, 4 duty factors, genome
  std::string params;
  for (std::size_t k = 7; k < f.size(); ++k) {
    params += f[k] + " ";
  }
  const CliRun eval = run_cli("eval " + robot + " --damage missing:fl_thigh --params \""
                              + params + "\"");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const std::size_t at = r.out.find("the trial: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string rest = r.out.substr(at + 11);
  const std::string shown = rest.substr(0, rest.find_first_not_of("-0123456789."));
  ASSERT_FALSE(shown.empty()) << r.out;
  ASSERT_EQ(rest.compare(shown.size(), 2, " m"), 0) << r.out;
  EXPECT_THAT(eval.out, HasSubstr(shown)) << "render: " << r.out << "eval: " << eval.out;
  // flags of the hexapod's trial are refused by name
  const CliRun bad = run_cli("render " + robot + " --reference --variant map --out "
                             + (dir / "x.gif").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--reference, --variant do not apply to an MJCF robot"));
  const CliRun wrong = run_cli("render " + robot + " --params \"0.5 0.5\" --out "
                               + (dir / "x.gif").string());
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("2 numbers, expected 24"));
  fs::remove_all(dir);
}
#endif

TEST(RenderCliTest, BadInputsGiveClearErrors) {
  const fs::path dir = scratch("errors");
  CliRun r = run_cli("render --reference --out " + (dir / "gait.avi").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("gait.avi: expected a video file ending in .mp4 or .gif"));
  r = run_cli("render --reference --params \"0.5\" --out x.mp4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("exactly one of --reference, --params or --map"));
  const std::string map = std::string(ITE_SOURCE_DATA_DIR) + "/maps/hexapod_duty";
  r = run_cli("render --map " + map + " --entry 99999999 --out " + (dir / "x.mp4").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--entry 99999999: expected an entry index"));
  r = run_cli("render --reference --width 161 --out " + (dir / "x.mp4").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("render.width = 161: expected an even number"));
  r = run_cli("render --reference --out /nonexistent/dir/x.mp4");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("does not exist"));
  EXPECT_TRUE(fs::is_empty(dir)) << "nothing written on errors";
  fs::remove_all(dir);
}

}  // namespace
