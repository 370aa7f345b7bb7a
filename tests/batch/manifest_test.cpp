#include "batch/batch_test_support.h"

#include "tryon/core/checksum.h"
#include "tryon/batch/feasibility.h"
#include "tryon/batch/manifest.h"

#include <algorithm>
#include <set>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> problems_of(const std::string& text, const fs::path& base) {
  try {
    batch::plan_jobs_from_text(text, "m.json", base);
  } catch (const batch::ManifestError& e) {
    return e.problems();
  }
  return {};
}

bool any_contains(const std::vector<std::string>& v, const std::string& s) {
  return std::any_of(v.begin(), v.end(), [&](const std::string& x) { return x.find(s) != std::string::npos; });
}

}  // namespace

TEST_CASE("sha256 matches the FIPS 180-2 test vectors", "[batch][manifest]") {
  REQUIRE(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  REQUIRE(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_CASE("a manifest expands into bodies x garments x motions jobs in manifest order", "[batch][manifest]") {
  test::ScratchDir dir;
  const batch::Plan plan = batch::plan_jobs(test::write_sphere_batch(dir.path()));
  REQUIRE(plan.jobs.size() == 16);
  REQUIRE(plan.bodies == std::vector<std::string>{"b0", "b1", "b2", "b3"});
  REQUIRE(plan.garments == std::vector<std::string>{"loose", "tight"});
  REQUIRE(plan.motions == std::vector<std::string>{"wave", "turn"});
  // Bodies outermost, motions innermost.
  REQUIRE(plan.jobs[0].body.id == "b0");
  REQUIRE(plan.jobs[0].motion.id == "wave");
  REQUIRE(plan.jobs[1].motion.id == "turn");
  REQUIRE(plan.jobs[2].garments.id == "tight");
  REQUIRE(plan.jobs[15].body.id == "b3");
  std::set<std::string> ids;
  for (const batch::JobSpec& s : plan.jobs) ids.insert(s.id);
  REQUIRE(ids.size() == 16);
  // Frame ranges resolved against the files: wave 0..9 step 3, turn 1..5.
  REQUIRE(plan.jobs[0].motion.frames() == std::vector<int>{0, 3, 6, 9});
  REQUIRE(plan.jobs[1].motion.frames() == std::vector<int>{1, 2, 3, 4, 5});
  REQUIRE(plan.jobs[0].body.file_sha256 == file_sha256(dir / "body_0.obj"));
}

TEST_CASE("job ids depend on input content and parameters, not on where the files are", "[batch][manifest]") {
  test::ScratchDir a, b;
  const batch::Plan pa = batch::plan_jobs(test::write_sphere_batch(a.path()));
  const batch::Plan pb = batch::plan_jobs(test::write_sphere_batch(b.path()));
  for (std::size_t k = 0; k < pa.jobs.size(); ++k) REQUIRE(pa.jobs[k].id == pb.jobs[k].id);
  // Another motion file content: the jobs using it get new ids, the others keep theirs.
  test::write_text(b / "turn.bvh", test::short_clip_bvh(6, 61));
  const batch::Plan pc = batch::plan_jobs(b / "manifest.json");
  for (std::size_t k = 0; k < pa.jobs.size(); ++k)
    REQUIRE((pa.jobs[k].id == pc.jobs[k].id) == (pa.jobs[k].motion.id == "wave"));
}

TEST_CASE("grid and random bodies are expanded deterministically and all feasible", "[batch][manifest]") {
  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(3, 10));
  const std::string text = R"({"bodies": [
      {"id": "g", "grid": {"waist_girth": [0.76, 0.84], "chest_girth": [0.9, 0.96, 1.02]}, "faces": 2000},
      {"id": "p", "random": {"count": 3, "seed": 5}},
      {"id": "u", "random": {"count": 4, "seed": 9, "ranges": {"waist_girth": [0.76, 0.86], "hip_girth": [0.94, 1.02]}}}],
    "garments": [{"id": "s", "type": "shirt"}],
    "motions": [{"id": "w", "file": "w.bvh"}]})";
  const batch::Plan p1 = batch::plan_jobs_from_text(text, "m.json", dir.path());
  const batch::Plan p2 = batch::plan_jobs_from_text(text, "m.json", dir.path());
  REQUIRE(p1.bodies.size() == 6 + 3 + 4);
  REQUIRE(p1.bodies[0] == "g-0");
  REQUIRE(p1.bodies[12] == "u-3");
  // The last grid axis varies fastest.
  REQUIRE(p1.jobs[0].body.parameters.waist_girth == 0.76);
  REQUIRE(p1.jobs[0].body.parameters.chest_girth == 0.9);
  REQUIRE(p1.jobs[1].body.parameters.chest_girth == 0.96);
  REQUIRE(p1.jobs[3].body.parameters.waist_girth == 0.84);
  REQUIRE(p1.jobs[0].body.faces == 2000);
  for (std::size_t k = 0; k < p1.jobs.size(); ++k) {
    REQUIRE(p1.jobs[k].id == p2.jobs[k].id);
    REQUIRE(batch::body_parameters_problem(p1.jobs[k].body.parameters).empty());
  }
  for (std::size_t k = 9; k < 13; ++k) {
    REQUIRE(p1.jobs[k].body.parameters.waist_girth >= 0.76);
    REQUIRE(p1.jobs[k].body.parameters.waist_girth <= 0.86);
    REQUIRE(p1.jobs[k].body.parameters.chest_girth == 0.96);  // not in the ranges: the default
  }
  // A short body with the default (long) limbs is in every range but not a
  // reasonable combination: the feasibility predictor refuses it, naming why.
  const std::string implausible = R"({"bodies": [{"id": "short", "parameters": {"height": 1.6}}],
    "garments": [{"id": "s", "type": "shirt"}], "motions": [{"id": "w", "file": "w.bvh"}]})";
  CHECK_THROWS_WITH(batch::plan_jobs_from_text(implausible, "m.json", dir.path()),
                    Catch::Contains("/bodies/0") && Catch::Contains("not a reasonable body") &&
                        Catch::Contains("height"));
}

TEST_CASE("a bad manifest lists every problem at once with its line and key", "[batch][manifest]") {
  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(5, 10));
  const std::string text = R"({
  "bodies": [
    {"id": "a"},
    {"id": "a", "parameters": {"height": 3.0}},
    {"id": "scan", "file": "missing.obj"},
    {"id": "g", "grid": {"height": [1.7, 2.5]}, "colour": "red"}
  ],
  "garments": [
    {"id": "shirt", "type": "shirt", "eese": 0.01}
  ],
  "motions": [
    {"id": "w", "file": "w.bvh", "last": 99}
  ],
  "pipeline": {"verify": {"allow_contact": 1}}
})";
  const std::vector<std::string> p = problems_of(text, dir.path());
  CAPTURE(p);
  REQUIRE(any_contains(p, "m.json:4: /bodies/1: duplicate body id \"a\""));
  REQUIRE(any_contains(p, "m.json:4: /bodies/1/parameters: refused: height"));
  REQUIRE(any_contains(p, "m.json:5: /bodies/2/file: file"));
  REQUIRE(any_contains(p, "m.json:6: /bodies/3/colour: unknown key \"colour\""));
  REQUIRE(any_contains(p, "/bodies/3/grid: grid point 1"));
  REQUIRE(!any_contains(p, "grid point 0"));  // 1.7 m is feasible
  REQUIRE(any_contains(p, "m.json:9: /garments/0/eese: unknown key"));
  REQUIRE(any_contains(p, "m.json:12: /motions/0/last: frame 99 is past the end"));
  REQUIRE(any_contains(p, "/pipeline/verify/allow_contact: expected true or false"));
  // Generated garments need generated bodies.
  REQUIRE(any_contains(p, "needs a generated body, but body \"scan\""));
  REQUIRE(p.size() == 9);
}

TEST_CASE("structural problems of a manifest are reported, not thrown one by one", "[batch][manifest]") {
  test::ScratchDir dir;
  REQUIRE(problems_of("{\"bodies\": [], \"garments\": 3}", dir.path()).size() == 3);  // empty, not array, missing
  const auto p = problems_of("{\"bodies\": [{\"id\": \"a b\"}], \"garments\": [{\"id\": \"x\", \"type\": \"shirt\", "
                             "\"file\": \"y.obj\"}], \"motions\": [{\"id\": \"m\"}], \"extra\": 1}",
                             dir.path());
  CAPTURE(p);
  REQUIRE(any_contains(p, "/bodies/0/id: \"a b\" is not a valid id"));
  REQUIRE(any_contains(p, "give exactly one of \"file\""));
  REQUIRE(any_contains(p, "missing \"file\""));
  REQUIRE(any_contains(p, "/extra: unknown key"));
  const auto q = problems_of("{\"bodies\": [\n{\"id\": 1,}]}", dir.path());
  REQUIRE(q.size() == 1);
  REQUIRE(any_contains(q, "m.json:2: not valid JSON"));
}

TEST_CASE("write_plan creates the run folder whole, keeps an equal plan and refuses another", "[batch][manifest]") {
  test::ScratchDir dir;
  const batch::Plan plan = batch::plan_jobs(test::write_sphere_batch(dir.path()));
  const fs::path run = dir / "run";
  REQUIRE(batch::write_plan(plan, run));
  REQUIRE(fs::is_regular_file(run / "plan.json"));
  for (const batch::JobSpec& s : plan.jobs) REQUIRE(fs::is_regular_file(run / "jobs" / (s.id + ".json")));
  for (const char* sub : {"results", "timings", "logs", "locks"}) REQUIRE(fs::is_directory(run / sub));
  // Nothing left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += e.path().filename().string().rfind(".run", 0) == 0;
  REQUIRE(entries == 0);
  REQUIRE_FALSE(batch::write_plan(plan, run));  // same plan: left alone
  const batch::Plan back = batch::read_plan(run);
  REQUIRE(back.jobs.size() == plan.jobs.size());
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    REQUIRE(back.jobs[k].id == plan.jobs[k].id);
    REQUIRE(batch::job_spec_to_json(back.jobs[k]) == batch::job_spec_to_json(plan.jobs[k]));
  }
  batch::Plan other = plan;
  other.jobs.pop_back();
  REQUIRE_THROWS_WITH(batch::write_plan(other, run), Catch::Contains("holds another plan"));
}

TEST_CASE("a YAML manifest plans the same jobs as its JSON twin and its problems name YAML lines",
          "[batch][manifest]") {
  const fs::path examples = fs::path(TRYON_SOURCE_DIR) / "data" / "examples";
  const batch::Plan json = batch::plan_jobs(examples / "batch.json");
  const batch::Plan yaml = batch::plan_jobs(examples / "batch.yaml");
  REQUIRE(yaml.jobs.size() == 48);
  REQUIRE(yaml.bodies == json.bodies);
  for (std::size_t k = 0; k < json.jobs.size(); ++k) REQUIRE(yaml.jobs[k].id == json.jobs[k].id);

  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(5, 10));
  auto problems = [&](const std::string& text) {
    try {
      batch::plan_jobs_from_text(text, "m.yaml", dir.path());
    } catch (const batch::ManifestError& e) {
      return e.problems();
    }
    return std::vector<std::string>{};
  };
  const auto p = problems(
      "bodies:\n  - id: a\n    parameters:\n      height: 3.0\n  - id: a\ngarments:\n  - id: s\n    type: shirt\n"
      "    colour: red\nmotions:\n  - id: w\n    file: w.bvh\n    step: \"2\"\n");
  CAPTURE(p);
  REQUIRE(p.size() == 4);
  REQUIRE(any_contains(p, "m.yaml:3: /bodies/0/parameters: refused: height"));
  REQUIRE(any_contains(p, "m.yaml:5: /bodies/1: duplicate body id \"a\""));
  REQUIRE(any_contains(p, "m.yaml:9: /garments/0/colour: unknown key"));
  REQUIRE(any_contains(p, "m.yaml:13: /motions/0/step: expected an integer, found string"));  // quoted: a string
  REQUIRE(any_contains(problems("bodies:\n  - id: a\n   bad: 1\n"), "m.yaml:3: not valid YAML"));
  REQUIRE(any_contains(problems("a: &x 1\nb: *x\n"), "m.yaml:2: YAML aliases are not supported"));
  REQUIRE(any_contains(problems("bodies: 1\nbodies: 2\n"), "m.yaml:2: duplicate key \"bodies\""));
}

TEST_CASE("fuzzer findings in manifests: huge numbers, long scalars, deep nesting, size", "[batch][manifest]") {
  auto first_problem = [&](const std::string& text, const std::string& name) {
    try {
      batch::plan_jobs_from_text(text, name, "/nonexistent");
    } catch (const batch::ManifestError& e) {
      return e.problems().empty() ? std::string("no problem listed") : e.problems().front();
    }
    return std::string("accepted");
  };
  // 1e400: a line and a reason, not out_of_range.406 or std::stod's "stod".
  CHECK_THAT(first_problem("{\n\"version\": 1e400}", "m.json"), Catch::StartsWith("m.json:2: not valid JSON"));
  CHECK_THAT(first_problem("format: tryon-batch-manifest\nversion: 1e400\n", "m.yaml"),
             Catch::Contains("m.yaml:2: the number 1e400 is outside the range of a double"));
  // A plain scalar of 60,000 digits overflowed the stack in std::regex_match.
  const std::string digits(60000, '7');
  CHECK_THAT(first_problem("version: " + digits + "\n", "m.yaml"), Catch::Contains("outside the range of a double"));
  CHECK_THAT(first_problem("version: " + digits + "x\n", "m.yaml"), Catch::Contains("/version"));
  // Nesting: refused at the limit's depth, in time linear in the input.
  CHECK_THAT(first_problem(std::string(200000, '['), "m.json"), Catch::Contains("nesting deeper than 64"));
  CHECK_THAT(first_problem(std::string(200000, '['), "m.yaml"), Catch::Contains("nesting deeper than 64"));
  std::string block;
  for (int d = 0; d < 100; ++d) block += std::string(static_cast<std::size_t>(2 * d), ' ') + "a:\n";
  CHECK_THAT(first_problem(block, "m.yaml"), Catch::Contains("nesting deeper than 64"));
  // Size: a manifest larger than 16 MiB is refused before it is parsed.
  CHECK_THAT(first_problem(std::string(batch::kMaxManifestBytes + 1, ' '), "m.json"),
             Catch::Contains("larger than the limit of 16777216 bytes"));
}

