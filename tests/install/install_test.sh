#!/usr/bin/env bash
# install_test.sh <build folder> <scratch folder>
# Installs the build into a fresh prefix, builds tests/install/ against it
# with find_package(tryon), runs that program, and runs the installed tryon.
set -euo pipefail
build="$1"
scratch="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$scratch"
mkdir -p "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
cmake -S "$here" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/consumer" -j 2 > "$scratch/build.log"
"$scratch/consumer/consumer" "$scratch"
"$scratch/prefix/bin/tryon" --help | head -n 1
# Nothing of the source or build tree may leak into the installed package.
if grep -rl -e "$(cd "$here/../.." && pwd)" -e "$(cd "$build" && pwd)" "$scratch/prefix/lib/cmake/tryon"; then
  echo "the installed package refers to the source or build tree" >&2
  exit 1
fi
echo "installed and used from another project: ok"
