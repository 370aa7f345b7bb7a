#include "viewer_track.h"

#include "tryon/core/errors.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace tryon::pipeline::internal {

namespace {

void put_u16(std::string& out, unsigned v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>((v >> 8) & 0xff));
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}

// zlib's deflate, fed piece by piece; stops taking input once the output
// passes a limit (the caller then keeps fewer frames).
class Deflater {
 public:
  explicit Deflater(long long limit) : limit_(limit) {
    if (deflateInit(&z_, 6) != Z_OK) throw IoError("viewer.bin: zlib's deflateInit failed");
  }
  ~Deflater() { deflateEnd(&z_); }
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;

  bool over_limit() const { return static_cast<long long>(out_.size()) > limit_; }

  void add(const std::string& bytes, bool last = false) {
    // zlib counts input in uInt: at most 1 GiB per call.
    constexpr std::size_t kPiece = std::size_t{1} << 30;
    std::size_t at = 0;
    do {
      const std::size_t n = std::min(kPiece, bytes.size() - at);
      z_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + at));
      z_.avail_in = static_cast<uInt>(n);
      at += n;
      const bool finish = last && at == bytes.size();
      int rc = Z_OK;
      do {
        unsigned char chunk[1 << 16];
        z_.next_out = chunk;
        z_.avail_out = sizeof chunk;
        rc = deflate(&z_, finish ? Z_FINISH : Z_NO_FLUSH);
        if (rc == Z_STREAM_ERROR) throw IoError("viewer.bin: zlib's deflate failed");
        out_.append(reinterpret_cast<const char*>(chunk), sizeof chunk - z_.avail_out);
      } while (z_.avail_out == 0 || (finish && rc != Z_STREAM_END));
    } while (at < bytes.size());
  }

  std::string take() { return std::move(out_); }

 private:
  z_stream z_{};
  long long limit_;
  std::string out_;
};

struct Box {
  Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Array3d hi = -lo;
  Eigen::Array3d step() const { return ((hi - lo) / 65535.0).max(1e-9); }
};

Box box_of_frames(std::size_t num_meshes, const std::vector<ViewerFrame>& frames, const PoseFrame& pose) {
  Box box;
  std::vector<const MatrixX3dR*> P(num_meshes, nullptr);
  for (const ViewerFrame& f : frames) {
    pose(f.frame, P);
    for (const MatrixX3dR* V : P) {
      box.lo = box.lo.min(V->colwise().minCoeff().transpose().array());
      box.hi = box.hi.max(V->colwise().maxCoeff().transpose().array());
    }
  }
  return box;
}

// Indices into frames: every n-th, the last, and those of must_keep.
std::vector<std::size_t> kept_indices(const std::vector<ViewerFrame>& frames, std::size_t n,
                                      const std::vector<int>& must_keep) {
  std::set<std::size_t> kept;
  for (std::size_t i = 0; i < frames.size(); i += n) kept.insert(i);
  kept.insert(frames.size() - 1);
  const std::set<int> wanted(must_keep.begin(), must_keep.end());
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (wanted.count(frames[i].frame)) kept.insert(i);
  return {kept.begin(), kept.end()};
}

struct Encoded {
  std::string bytes;
  std::size_t frames_done = 0;  ///< kept frames encoded before the limit was passed (all when it was not)
  bool fits = false;
};

Encoded encode(const std::vector<ViewerMesh>& meshes, const std::vector<ViewerFrame>& frames,
               const std::vector<std::size_t>& kept, const Box& box, const PoseFrame& pose, long long max_bytes) {
  Deflater z(max_bytes);
  std::string piece;
  for (const ViewerMesh& m : meshes)
    for (int f = 0; f < m.F->rows(); ++f)
      for (int c = 0; c < 3; ++c) put_u32(piece, static_cast<std::uint32_t>((*m.F)(f, c)));
  z.add(piece);
  const Eigen::Array3d step = box.step();
  std::vector<std::vector<unsigned>> previous;
  for (const ViewerMesh& m : meshes) previous.emplace_back(static_cast<std::size_t>(3 * m.num_vertices), 0u);
  std::vector<const MatrixX3dR*> P(meshes.size(), nullptr);
  Encoded e;
  for (std::size_t i : kept) {
    pose(frames[i].frame, P);
    piece.clear();
    for (std::size_t m = 0; m < meshes.size(); ++m)
      for (int axis = 0; axis < 3; ++axis)
        for (int v = 0; v < meshes[m].num_vertices; ++v) {
          const double q = std::round(((*P[m])(v, axis) - box.lo[axis]) / step[axis]);
          const unsigned u = static_cast<unsigned>(std::clamp(q, 0.0, 65535.0));
          unsigned& prev = previous[m][static_cast<std::size_t>(3 * v + axis)];
          put_u16(piece, (u - prev) & 0xffffu);
          prev = u;
        }
    z.add(piece);
    ++e.frames_done;
    if (z.over_limit()) return e;
  }
  static const std::vector<int> none;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const ViewerFrame& f = frames[kept[k]];
    piece.clear();
    for (std::size_t g = 0; g + 1 < meshes.size(); ++g) {
      const std::vector<int>& red = g < f.red_faces.size() ? f.red_faces[g] : none;
      put_u32(piece, static_cast<std::uint32_t>(red.size()));
      for (int face : red) put_u32(piece, static_cast<std::uint32_t>(face));
    }
    z.add(piece, k + 1 == kept.size());
  }
  e.fits = !z.over_limit();
  e.bytes = z.take();
  return e;
}

std::string ordinal(std::size_t n) {
  const std::size_t tens = n % 100, ones = n % 10;
  const char* suffix = tens >= 11 && tens <= 13 ? "th" : ones == 1 ? "st" : ones == 2 ? "nd" : ones == 3 ? "rd" : "th";
  return std::to_string(n) + suffix;
}

std::string subset_text(std::size_t n, std::size_t kept, std::size_t verified) {
  if (kept == verified) return "every verified frame";
  return "every " + ordinal(n) + " verified frame, the last, and each violation event's worst frame (" +
         std::to_string(kept) + " of " + std::to_string(verified) + ")";
}

}  // namespace

ViewerTrack build_viewer_track(const std::vector<ViewerMesh>& meshes, const std::vector<ViewerFrame>& frames,
                               const std::vector<int>& must_keep, const PoseFrame& pose, long long max_bytes) {
  TRYON_ASSERT(!meshes.empty() && !frames.empty(), "build_viewer_track: no mesh or no frame");
  const Box box = box_of_frames(meshes.size(), frames, pose);
  std::size_t n = 1;
  std::vector<std::size_t> kept;
  Encoded e;
  for (int attempt = 0; attempt < 8; ++attempt) {
    kept = kept_indices(frames, n, must_keep);
    e = encode(meshes, frames, kept, box, pose, max_bytes);
    if (e.fits || n >= frames.size()) break;
    // The bytes per kept frame so far, times the frames kept, over the limit:
    // the factor of frames to drop, with a margin (deltas grow with n).
    const double factor = static_cast<double>(kept.size()) / std::max<std::size_t>(1, e.frames_done);
    n = std::min(frames.size(), std::max(n + 1, static_cast<std::size_t>(std::ceil(n * factor * 1.15))));
  }
  ViewerTrack t;
  t.meta = {{"file", "viewer.bin"}, {"format", "tryon-viewer-1"}};
  if (!e.fits) {
    t.meta["omitted"] = "even " + std::to_string(kept.size()) + " frames exceed output.viewer_max_bytes = " +
                        std::to_string(max_bytes) + " bytes";
    return t;
  }
  nlohmann::json kept_frames = nlohmann::json::array(), times = nlohmann::json::array(),
                 statuses = nlohmann::json::array(), violations = nlohmann::json::array(),
                 mesh_json = nlohmann::json::array();
  for (std::size_t i : kept) {
    kept_frames.push_back(frames[i].frame);
    times.push_back(frames[i].time_s);
    statuses.push_back(frames[i].status);
    const auto& p = frames[i].violation;
    violations.push_back(p ? nlohmann::json{p->x(), p->y(), p->z()} : nlohmann::json(nullptr));
  }
  for (const ViewerMesh& m : meshes)
    mesh_json.push_back({{"name", m.name}, {"role", m.role}, {"vertices", m.num_vertices}, {"faces", m.F->rows()}});
  const Eigen::Array3d step = box.step();
  t.meta.update({{"bytes", e.bytes.size()},
                 {"max_bytes", max_bytes},
                 {"frames_verified", frames.size()},
                 {"frames_kept", kept.size()},
                 {"every_nth", n},
                 {"subset", subset_text(n, kept.size(), frames.size())},
                 {"frames", kept_frames},
                 {"times_s", times},
                 {"statuses", statuses},
                 {"violations", violations},
                 {"meshes", mesh_json},
                 {"box_min_m", {box.lo[0], box.lo[1], box.lo[2]}},
                 {"step_m", {step[0], step[1], step[2]}}});
  t.bytes = std::move(e.bytes);
  return t;
}

}  // namespace tryon::pipeline::internal
