// Uses the installed headers and libraries: a sphere written and read back
// through tryon::io, and two frames proven by tryon::verify. Exits 0 only
// if a garment shell around the body is clean and the same shell shrunk
// into it penetrates.
#include "tryon/core/mesh.h"
#include "tryon/io/mesh_io.h"
#include "tryon/verify/frame_verifier.h"

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer <scratch folder>\n");
    return 2;
  }
  const std::filesystem::path obj = std::filesystem::path(argv[1]) / "body.obj";
  tryon::io::write_mesh(obj, tryon::make_icosphere(3, 0.2));
  const tryon::TriangleMesh body = tryon::io::read_mesh(obj);
  tryon::TriangleMesh outside = tryon::make_icosphere(2, 0.25);
  tryon::TriangleMesh inside = tryon::make_icosphere(2, 0.15);
  const auto clean = tryon::verify::verify_frame(body, outside).status;
  const auto penetrating = tryon::verify::verify_frame(body, inside).status;
  std::printf("outside: %s, inside: %s\n", tryon::verify::to_string(clean), tryon::verify::to_string(penetrating));
  return clean == tryon::verify::FrameStatus::Clean && penetrating == tryon::verify::FrameStatus::Penetrating ? 0 : 1;
}
