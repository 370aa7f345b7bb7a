#pragma once
// Every reader of the project on arbitrary bytes, one entry each: what the
// libFuzzer targets run (tests/fuzz/fuzz_target.cpp, built by
// tests/fuzz/run_fuzzers.sh with clang and the address and
// undefined-behaviour sanitizers) and what the regression test runs on the
// inputs the fuzzers found (tests/fuzz/regressions/<entry>/, in the default
// test run).
//
// The contract of an entry: the reader returns, or throws tryon::Error (a
// refusal with a message). Any other exception, a sanitizer report, a crash
// or a hang is a finding.
#include <string>
#include <string_view>
#include <vector>

namespace tryon::fuzz {

struct Entry {
  const char* name;  ///< also the folder of its seeds and regressions
  void (*run)(std::string_view data);
};

/// obj, ply, off, stl, mtl, mhclo, bvh, json, skeleton, pipeline_config,
/// bind_config, mapping, measure_definition, manifest_json, manifest_yaml,
/// binding, skin_weights, shape_model.
const std::vector<Entry>& entries();

/// The entry of that name; InvalidInput for an unknown one.
const Entry& entry(const std::string& name);

/// Binary formats carry an FNV-1a checksum of their bytes: the entries of
/// binding, skin_weights and shape_model append it to the input, so that the
/// fuzzer reaches the payload's parser instead of the checksum test. A seed
/// is therefore a real file without its last 8 bytes.
std::string with_checksum(std::string_view payload);

}  // namespace tryon::fuzz
