// Videos through ffmpeg (skipped where ffmpeg is not installed, outside CI).
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/render/video.h"

using namespace tryon;
namespace fs = std::filesystem;

namespace {

std::vector<render::Image> moving_square(int w, int h, int n) {
  std::vector<render::Image> frames;
  for (int i = 0; i < n; ++i) {
    render::Image im(w, h, 240, 240, 240);
    for (int y = h / 4; y < h / 2; ++y)
      for (int x = i * 3; x < i * 3 + w / 4 && x < w; ++x) im.pixel(x, y)[0] = 200, im.pixel(x, y)[1] = 30;
    frames.push_back(im);
  }
  return frames;
}

bool has_ffmpeg() {
  if (render::find_ffmpeg()) return true;
  if (test::is_ci()) FAIL("CI=true and ffmpeg is not on PATH: apt-get install -y ffmpeg");
  test::skip_test("ffmpeg not on PATH (Debian package ffmpeg)");
  return false;
}

}  // namespace

TEST_CASE("write_video encodes an MP4 through ffmpeg, reproducibly", "[render][video]") {
  if (!has_ffmpeg()) return;
  test::ScratchDir dir;
  const auto frames = moving_square(65, 49, 12);  // odd size: padded to even
  render::VideoOptions o;
  o.frames_per_second = 12;
  render::write_video(dir / "a.mp4", frames, o);
  render::write_video(dir / "b.mp4", frames, o);
  const std::string a = read_file_to_string(dir / "a.mp4"), b = read_file_to_string(dir / "b.mp4");
  REQUIRE(a.size() > 100);
  REQUIRE(a.compare(4, 4, "ftyp") == 0);
  REQUIRE(a == b);
  // Only the two videos: no temporary or log left behind.
  REQUIRE(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 2);
}

TEST_CASE("write_video reports bad input and a failing encoder", "[render][video]") {
  test::ScratchDir dir;
  auto frames = moving_square(32, 32, 3);
  REQUIRE_THROWS_AS(render::write_video(dir / "a.mp4", {}), InvalidInput);
  frames.push_back(render::Image(16, 16));
  REQUIRE_THROWS_AS(render::write_video(dir / "a.mp4", frames), InvalidInput);
  frames.pop_back();
  render::VideoOptions o;
  o.frames_per_second = 0;
  REQUIRE_THROWS_AS(render::write_video(dir / "a.mp4", frames, o), InvalidInput);
  // A program that exits with an error: IoError, nothing written.
  o = {};
  o.ffmpeg = "/bin/false";
  REQUIRE_THROWS_AS(render::write_video(dir / "a.mp4", frames, o), IoError);
  o.ffmpeg = dir / "no-such-program";
  REQUIRE_THROWS_AS(render::write_video(dir / "a.mp4", frames, o), IoError);
  REQUIRE(fs::is_empty(dir.path()));
  REQUIRE(render::find_executable("sh").has_value());
  REQUIRE_FALSE(render::find_executable("tryon-no-such-program-xyz").has_value());
}
