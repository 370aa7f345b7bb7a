#include "support/test_support.h"

#include "tryon/io/mesh_io.h"

#include <sys/select.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace tryon::test {
namespace fs = std::filesystem;

fs::path data_dir() {
  if (const char* env = std::getenv("TRYON_DATA_DIR"); env && *env) return fs::path(env);
  return fs::path(TRYON_DEFAULT_DATA_DIR);
}

namespace {
int& skip_count() {
  static int count = 0;
  return count;
}
}  // namespace

void skip_test(const std::string& reason) {
  WARN("skipped: " << reason);
  ++skip_count();
}

int skipped_test_count() { return skip_count(); }

bool is_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::optional<fs::path> find_data(const std::string& relative) {
  const fs::path p = data_dir() / relative;
  std::error_code ec;
  if (fs::exists(p, ec)) return p;
  if (is_ci())
    FAIL("CI=true and the test data " << p
                                      << " is missing: put ../shared/data beside the repository or set "
                                         "TRYON_DATA_DIR");
  skip_test("test data " + p.string() + " not found (set TRYON_DATA_DIR; under CI=true this is a failure)");
  return std::nullopt;
}

std::optional<fs::path> find_system_file(const fs::path& path, const std::string& package) {
  std::error_code ec;
  if (fs::exists(path, ec)) return path;
  if (is_ci()) FAIL("CI=true and " << path << " is missing: apt-get install -y " << package);
  skip_test(path.string() + " not found (apt-get install -y " + package + ")");
  return std::nullopt;
}

const fs::path& quick_demo_output() {
  static ScratchDir own;
  static const fs::path out = [] {
    const fs::path fixture = TRYON_QUICK_DEMO_FIXTURE;
    const char* env = std::getenv("TRYON_CLI");
    const fs::path program = env && *env ? env : TRYON_CLI_PATH;
    // Complete (the marker is written after the demo succeeded) and made by this program.
    std::error_code ec;
    const auto made = fs::last_write_time(fixture / ".complete", ec);
    if (!ec && made >= fs::last_write_time(program, ec) && !ec) return fixture;
    const fs::path o = own / "demo";
    const CommandResult r = run_tryon({"-q", "demo", "--quick", "--out", o.string()});
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return o;
  }();
  return out;
}

CommandResult run_tryon(const std::vector<std::string>& args) {
  const char* env = std::getenv("TRYON_CLI");
  const std::string program = env && *env ? env : TRYON_CLI_PATH;
  int out_pipe[2], all_pipe[2];
  REQUIRE(pipe(out_pipe) == 0);
  REQUIRE(pipe(all_pipe) == 0);
  // The child's stdout and stderr go to separate pipes, read alternately so
  // neither can fill up and block the child.
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(all_pipe[1], STDERR_FILENO);
    close(out_pipe[0]);
    close(all_pipe[0]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(out_pipe[1]);
  close(all_pipe[1]);
  CommandResult result;
  std::string err;
  std::array<char, 65536> buffer;
  bool out_open = true, err_open = true;
  while (out_open || err_open) {
    fd_set set;
    FD_ZERO(&set);
    if (out_open) FD_SET(out_pipe[0], &set);
    if (err_open) FD_SET(all_pipe[0], &set);
    const int nfds = std::max(out_pipe[0], all_pipe[0]) + 1;
    if (select(nfds, &set, nullptr, nullptr, nullptr) < 0) break;
    if (out_open && FD_ISSET(out_pipe[0], &set)) {
      const ssize_t n = read(out_pipe[0], buffer.data(), buffer.size());
      if (n <= 0) out_open = false; else result.out.append(buffer.data(), n);
    }
    if (err_open && FD_ISSET(all_pipe[0], &set)) {
      const ssize_t n = read(all_pipe[0], buffer.data(), buffer.size());
      if (n <= 0) err_open = false; else err.append(buffer.data(), n);
    }
  }
  close(out_pipe[0]);
  close(all_pipe[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.output = result.out + err;
  return result;
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate = fs::temp_directory_path() / ("tryon-test-" + std::to_string(rd()));
    std::error_code ec;
    if (fs::create_directory(candidate, ec)) {
      path_ = candidate;
      return;
    }
  }
  FAIL("cannot create a scratch folder");
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  INFO("reading " << path);
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

void write_text(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
  REQUIRE(out.good());
}

void place_makehuman_garment(const std::string& name, const std::filesystem::path& out, double scale) {
  const std::filesystem::path mh = data_dir() / "makehuman";
  const std::string g = (mh / "clothes" / name / name).string();
  char scale_text[32];
  std::snprintf(scale_text, sizeof scale_text, "%.17g", scale);
  const CommandResult r = run_tryon({"-q", "mhclo-place", "--base", (mh / "base.obj").string(), "--mhclo", g + ".mhclo",
                                     "--garment", g + ".obj", "-o", out.string(), "--scale", scale_text});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
}

void require_same_faces(const TriangleMesh& written, const TriangleMesh& source) {
  REQUIRE(source.has_polygons());
  REQUIRE(written.has_polygons());
  REQUIRE(written.num_vertices() == source.num_vertices());
  REQUIRE(written.F == source.F);
  REQUIRE(written.face_group == source.face_group);
  REQUIRE(written.group_names == source.group_names);
  const PolygonFaces &a = *written.polygons, &b = *source.polygons;
  REQUIRE(a.start == b.start);
  REQUIRE(a.vertex == b.vertex);
  REQUIRE(a.uv == b.uv);
  REQUIRE(a.UV == b.UV);
  REQUIRE(a.normal == b.normal);
  REQUIRE(a.normal_slots == b.normal_slots);
  for (auto label : {&PolygonFaces::material, &PolygonFaces::smoothing, &PolygonFaces::object}) {
    REQUIRE((a.*label).of_polygon == (b.*label).of_polygon);
    REQUIRE((a.*label).names == (b.*label).names);
  }
  REQUIRE(a.material_libraries == b.material_libraries);
}

std::optional<TriangleMesh> makehuman_body() {
  const auto base = find_data("makehuman/base.obj");
  if (!base) return std::nullopt;
  io::MeshReadOptions options;
  options.groups = {"body"};
  options.scale = 0.1;
  return io::read_mesh(*base, options);
}

}  // namespace tryon::test
