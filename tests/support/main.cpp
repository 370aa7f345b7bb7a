// The tests' main: Catch's, plus skips reported as skips. A run in which
// no check failed and some case called skip_test exits with kSkipExitCode,
// which ctest shows as "Skipped" (SKIP_RETURN_CODE) instead of "Passed".
#define CATCH_CONFIG_RUNNER
#include "support/test_support.h"

#include <catch2/catch.hpp>

#include <iostream>

int main(int argc, char* argv[]) {
  const int failed = Catch::Session().run(argc, argv);
  // Catch returns the number of failed checks (at most 255): 77 failures
  // must not read as a skip.
  if (failed != 0) return failed == tryon::test::kSkipExitCode ? failed + 1 : failed;
  if (const int skipped = tryon::test::skipped_test_count(); skipped > 0) {
    std::cout << skipped << " skip(s): exit code " << tryon::test::kSkipExitCode << " (ctest shows Skipped)\n";
    return tryon::test::kSkipExitCode;
  }
  return 0;
}
