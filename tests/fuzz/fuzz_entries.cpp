#include "fuzz/fuzz_entries.h"

#include "tryon/batch/manifest.h"
#include "tryon/bind/binding_io.h"
#include "tryon/bind/garment_binding.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/io/mhclo.h"
#include "tryon/io/mtl.h"
#include "tryon/io/obj.h"
#include "tryon/io/off.h"
#include "tryon/io/ply.h"
#include "tryon/io/stl.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/kinematics.h"
#include "tryon/motion/skeleton.h"
#include "tryon/pipeline/pipeline_config.h"
#include "tryon/reshape/measure.h"
#include "tryon/reshape/shape_model.h"
#include "tryon/rig/skin_weights_io.h"

#include <nlohmann/json.hpp>

#include <cstring>

namespace tryon::fuzz {

namespace {

// Runs `read`; a tryon::Error is the reader refusing the input: fine.
template <class Read>
void refuse_or_accept(Read&& read) {
  try {
    read();
  } catch (const Error&) {
  }
}

// A mesh reader's result must satisfy the mesh type's invariants.
template <class Parse>
void mesh_entry(std::string_view data, Parse parse) {
  refuse_or_accept([&] { check_mesh(parse(data), "fuzz"); });
}

void obj(std::string_view d) { mesh_entry(d, [](std::string_view t) { return io::parse_obj(t, "fuzz.obj"); }); }
void ply(std::string_view d) { mesh_entry(d, [](std::string_view t) { return io::parse_ply(t, "fuzz.ply"); }); }
void off(std::string_view d) { mesh_entry(d, [](std::string_view t) { return io::parse_off(t, "fuzz.off"); }); }
void stl(std::string_view d) { mesh_entry(d, [](std::string_view t) { return io::parse_stl(t, "fuzz.stl"); }); }
void mtl(std::string_view d) { refuse_or_accept([&] { io::parse_mtl(d, "fuzz.mtl", "/nonexistent-fuzz-folder"); }); }

void mhclo(std::string_view d) {
  refuse_or_accept([&] {
    const io::MhcloFitting fit = io::parse_mhclo(d, "fuzz.mhclo");
    // Placement on a small base: indices beyond it are refused, not read.
    const MatrixX3dR base = MatrixX3dR::Random(64, 3);
    io::place_mhclo_garment(fit, base);
  });
}

void bvh(std::string_view d) {
  refuse_or_accept([&] {
    const motion::BvhMotion m = motion::parse_bvh(d, "fuzz.bvh");
    motion::forward_kinematics(m);
  });
}

void json(std::string_view d) { refuse_or_accept([&] { parse_json_text(d, "fuzz.json"); }); }

void skeleton(std::string_view d) { refuse_or_accept([&] { motion::parse_skeleton_json(d, "fuzz.json"); }); }

void pipeline_config(std::string_view d) {
  refuse_or_accept([&] { pipeline::parse_pipeline_config(parse_json_text(d, "fuzz.json"), "fuzz.json"); });
}

void bind_config(std::string_view d) {
  refuse_or_accept([&] { bind::parse_bind_config(parse_json_text(d, "fuzz.json"), "fuzz.json"); });
}

void mapping(std::string_view d) {
  static const motion::BvhMotion source = motion::parse_bvh(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
      "Xrotation\n JOINT LeftUpLeg\n {\n  OFFSET 1 -2 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  End Site\n  "
      "{\n   OFFSET 0 -4 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: .01\n0 17 0 0 0 0 10 20 30\n",
      "source.bvh");
  refuse_or_accept([&] {
    motion::JointMapping m = motion::automatic_joint_mapping(source);
    motion::apply_mapping_overrides(m, source, motion::human_skeleton(), d, "fuzz.json");
  });
}

void measure_definition(std::string_view d) { refuse_or_accept([&] { reshape::parse_measure_definition(d, "fuzz.json"); }); }

void manifest(std::string_view d, const char* name) {
  refuse_or_accept([&] { batch::plan_jobs_from_text(std::string(d), name, "/nonexistent-fuzz-folder"); });
}
void manifest_json(std::string_view d) { manifest(d, "fuzz.json"); }
void manifest_yaml(std::string_view d) { manifest(d, "fuzz.yaml"); }

void binding(std::string_view d) { refuse_or_accept([&] { bind::parse_binding(with_checksum(d), "fuzz.binding"); }); }
void skin_weights(std::string_view d) { refuse_or_accept([&] { rig::parse_skin_weights(with_checksum(d), "fuzz.bin"); }); }
void shape_model(std::string_view d) { refuse_or_accept([&] { reshape::parse_shape_model(with_checksum(d), "fuzz.model"); }); }

}  // namespace

std::string with_checksum(std::string_view payload) {
  std::string bytes(payload);
  const std::uint64_t sum = fnv1a64_bytes(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return bytes;
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> list = {
      {"obj", obj},
      {"ply", ply},
      {"off", off},
      {"stl", stl},
      {"mtl", mtl},
      {"mhclo", mhclo},
      {"bvh", bvh},
      {"json", json},
      {"skeleton", skeleton},
      {"pipeline_config", pipeline_config},
      {"bind_config", bind_config},
      {"mapping", mapping},
      {"measure_definition", measure_definition},
      {"manifest_json", manifest_json},
      {"manifest_yaml", manifest_yaml},
      {"binding", binding},
      {"skin_weights", skin_weights},
      {"shape_model", shape_model},
  };
  return list;
}

const Entry& entry(const std::string& name) {
  for (const Entry& e : entries())
    if (name == e.name) return e;
  throw InvalidInput("no fuzz entry '" + name + "'");
}

}  // namespace tryon::fuzz
