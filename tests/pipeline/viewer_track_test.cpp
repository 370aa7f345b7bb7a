// viewer.bin, the 3D viewer's copy of the animation (issue 22): decoded as
// docs/report.md describes it, each kept frame's positions are the frame as
// verified (the exported PLY frames) within half a quantisation step, its
// red faces are there exactly on violating frames, and a small budget keeps
// every violation event's worst frame and states the subset.
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/io/mesh_io.h"

#include <catch2/catch.hpp>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

using namespace tryon;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string inflate_zlib(const std::string& in) {
  z_stream z{};
  REQUIRE(inflateInit(&z) == Z_OK);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  std::string out;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    unsigned char chunk[1 << 16];
    z.next_out = chunk;
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    REQUIRE((rc == Z_OK || rc == Z_STREAM_END));
    out.append(reinterpret_cast<const char*>(chunk), sizeof chunk - z.avail_out);
  }
  inflateEnd(&z);
  return out;
}

class Reader {
 public:
  explicit Reader(const std::string& bytes) : b_(bytes) {}
  std::uint32_t u32() {
    REQUIRE(at_ + 4 <= b_.size());
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b_[at_ + k])) << (8 * k);
    at_ += 4;
    return v;
  }
  unsigned u16() {
    REQUIRE(at_ + 2 <= b_.size());
    const unsigned v = static_cast<unsigned char>(b_[at_]) | static_cast<unsigned char>(b_[at_ + 1]) << 8;
    at_ += 2;
    return v;
  }
  bool at_end() const { return at_ == b_.size(); }

 private:
  const std::string& b_;
  std::size_t at_ = 0;
};

// The quick demo's configuration with frames exported and the given budget.
json run_with_budget(const fs::path& dir, long long max_bytes) {
  const fs::path& demo = test::quick_demo_output();
  json config = test::read_json(demo / "config.json");
  config["output"]["frames"] = "ply";
  config["output"]["viewer_max_bytes"] = max_bytes;
  config["output"]["pictures"] = false;
  write_file_atomically(dir / "config.json", config.dump(2));
  const test::CommandResult r =
      test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--out", (dir / "out").string(), "--no-fail"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return test::read_json(dir / "out" / "report.json");
}

}  // namespace

TEST_CASE("viewer.bin holds each kept frame as verified, and a small budget keeps every event's worst frame",
          "[pipeline][report][viewer][quick_demo]") {
  test::ScratchDir dir;
  const json report = run_with_budget(dir.path(), 250000);
  const fs::path out = dir / "out";
  const json& meta = report.at("viewer");
  REQUIRE(meta.is_object());
  REQUIRE_FALSE(meta.contains("omitted"));
  const std::string packed = read_file_to_string(out / "viewer.bin");
  CHECK(meta.at("bytes") == packed.size());
  CHECK(static_cast<long long>(packed.size()) <= 250000);
  // The budget forced a subset, which keeps every event's worst frame and the last frame, and says so.
  const std::vector<int> kept = meta.at("frames");
  const int verified = meta.at("frames_verified");
  CHECK(static_cast<int>(kept.size()) < verified);
  CHECK(meta.at("subset").get<std::string>().find("of " + std::to_string(verified)) != std::string::npos);
  CHECK(kept.back() == verified - 1);
  REQUIRE(report.at("events").size() > 0);
  for (const json& e : report.at("events")) CHECK(std::count(kept.begin(), kept.end(), e.at("worst_frame").get<int>()) == 1);

  const std::string bytes = inflate_zlib(packed);
  Reader in(bytes);
  const TriangleMesh rest_body = io::read_mesh(out / "frames" / "rest_body.ply");
  const TriangleMesh rest_garment = io::read_mesh(out / "frames" / "rest_garment.ply");
  const std::vector<const TriangleMesh*> rest = {&rest_body, &rest_garment};
  REQUIRE(meta.at("meshes").size() == 2);
  for (std::size_t m = 0; m < 2; ++m) {
    REQUIRE(meta.at("meshes")[m].at("faces") == rest[m]->num_faces());
    bool same = true;
    for (int f = 0; f < rest[m]->num_faces(); ++f)
      for (int c = 0; c < 3; ++c) same = same && static_cast<int>(in.u32()) == rest[m]->F(f, c);
    CHECK(same);
  }
  const std::vector<double> lo = meta.at("box_min_m"), step = meta.at("step_m");
  std::vector<std::vector<unsigned>> q = {std::vector<unsigned>(3 * rest_body.num_vertices(), 0u),
                                          std::vector<unsigned>(3 * rest_garment.num_vertices(), 0u)};
  for (int k : kept) {
    const TriangleMesh body = io::read_mesh(out / "frames" / ("body_" + std::to_string(k) + ".ply"));
    const TriangleMesh garment = io::read_mesh(out / "frames" / ("garment_" + std::to_string(k) + ".ply"));
    const std::vector<const TriangleMesh*> posed = {&body, &garment};
    double worst = 0;  // in quantisation steps
    for (std::size_t m = 0; m < 2; ++m)
      for (int axis = 0; axis < 3; ++axis)
        for (int v = 0; v < posed[m]->num_vertices(); ++v) {
          unsigned& value = q[m][3 * v + axis];
          value = (value + in.u16()) & 0xffffu;
          worst = std::max(worst, std::abs(lo[axis] + value * step[axis] - posed[m]->V(v, axis)) / step[axis]);
        }
    INFO("frame " << k);
    CHECK(worst <= 0.5 + 0.05);  // the PLY files hold 32-bit floats
  }
  for (int k : kept) {
    const std::uint32_t n = in.u32();
    bool in_range = true;
    for (std::uint32_t i = 0; i < n; ++i) in_range = in_range && static_cast<int>(in.u32()) < rest_garment.num_faces();
    INFO("frame " << k);
    CHECK(in_range);
    const std::string status = report.at("frames")[k].at("garments")[0].at("status");
    CHECK((n > 0) == (status == "penetrating" || status == "too_close"));
  }
  CHECK(in.at_end());
}
