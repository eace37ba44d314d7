#!/usr/bin/env bash
# cmake --install into a fresh prefix, then a user's project (consumer/) configured, built and
# run against it with find_package(vantage): the exported package is complete and usable.
#   install_test.sh BUILD_DIR DOMAIN
set -euo pipefail
build=${1:?BUILD_DIR} domain=${2:?DOMAIN}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_install_XXXXXX")
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in bin/vantage-launch bin/vantage-agent lib/cmake/vantage/vantageConfig.cmake \
         include/vantage/common/core/geometry.hpp include/vantage/vantagePubSubTypes.h \
         share/vantage/scenarios/angle_aware_paper.yaml; do
  [ -e "$work/prefix/$f" ] || { echo "install_test: $f is not installed" >&2; exit 1; }
done
# The installed package must not point back into the source or build tree.
if grep -rl -e "$(cd "$here/../.." && pwd)" -e "$(cd "$build" && pwd)" "$work/prefix/lib/cmake" "$work/prefix/include"; then
  echo "install_test: the installed package refers to the source or build tree (files above)" >&2
  exit 1
fi
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
cmake -S "$here/consumer" -B "$work/build" "${generator[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/consumer" "$work/prefix/share/vantage/scenarios/angle_aware_paper.yaml" "$domain"
