#!/usr/bin/env bash
# cmake --install into a fresh prefix, then a user's project (consumer/) configured, built and
# run against it with find_package(vantage): the exported package is complete and usable.
#   install_test.sh BUILD_DIR DOMAIN|auto
set -euo pipefail
build=${1:?BUILD_DIR} domain=${2:?DOMAIN or auto}
if [ "$domain" = auto ]; then  # a domain of a block no other test holds (vantage_python.reserved_domains)
  for k in $(seq 0 23); do
    exec 9>"${TMPDIR:-/tmp}/vantage-test-domains-4-4-$k.lock"
    if flock -n 9; then domain=$((4 + 4 * k)); break; fi
    exec 9>&-
  done
  [ "$domain" != auto ] || domain=4
fi
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_install_XXXXXX")
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in bin/vantage-launch bin/vantage-agent lib/cmake/vantage/vantageConfig.cmake \
         include/vantage/common/core/geometry.hpp include/vantage/vantagePubSubTypes.h \
         share/vantage/scenarios/angle_aware_paper.yaml share/vantage/tools/plot_run.py \
         share/vantage/tools/vantage_run.py bin/vantage-reconstruct; do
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
# COMPONENTS core needs Eigen alone: every other dependency is hidden from find_package.
hide=()
for p in fastcdr fastrtps spdlog yaml-cpp nlohmann_json GDAL ZLIB; do hide+=("-DCMAKE_DISABLE_FIND_PACKAGE_$p=ON"); done
cmake -S "$here/core_consumer" -B "$work/core_build" "${generator[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release "${hide[@]}" > "$work/core_configure.log" || { cat "$work/core_configure.log"; exit 1; }
cmake --build "$work/core_build" -j2 > "$work/core_build.log" || { cat "$work/core_build.log"; exit 1; }
"$work/core_build/core_consumer"
# An unknown component is refused by name.
if cmake -S "$here/core_consumer" -B "$work/bad_build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DVANTAGE_COMPONENTS=ros > "$work/bad.log" 2>&1; then
  echo "install_test: find_package(vantage COMPONENTS ros) was found" >&2; exit 1
fi
grep -q "vantage has no component 'ros'" "$work/bad.log" || { cat "$work/bad.log"; exit 1; }
# The installed launcher runs the installed plot tools, not the source tree's.
"$work/prefix/bin/vantage-launch" "$work/prefix/share/vantage/scenarios/angle_aware_paper.yaml" --in-process \
  --out "$work/run" --set time.duration_s=2 > "$work/launch.log" 2>&1 || { cat "$work/launch.log"; exit 1; }
[ -s "$work/run/fig3a_J.png" ] || { echo "install_test: the installed launcher made no plots" >&2; cat "$work/run/logs/plots.log" >&2; exit 1; }
head -n 1 "$work/run/logs/plots.log" | grep -qF "$work/prefix/share/vantage/tools/plot_run.py" ||
  { echo "install_test: the installed launcher ran another plot tool:" >&2; head -n 1 "$work/run/logs/plots.log" >&2; exit 1; }
echo "install_test: the installed vantage-launch plotted with $work/prefix/share/vantage/tools/plot_run.py"
