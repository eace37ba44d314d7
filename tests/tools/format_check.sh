#!/usr/bin/env bash
# Every C++ file of the project is laid out as .clang-format says (clang-format 14, Debian's; a
# newer clang-format lays some constructs out otherwise, so the version is pinned). Fails naming
# each file that is not, with the command that formats it.
# Usage: format_check.sh SOURCE_DIR
set -euo pipefail
root=${1:?usage: format_check.sh SOURCE_DIR}
tool=$(command -v clang-format-14 || true)
if [ -z "$tool" ]; then
  echo "format_check: clang-format-14 is missing (deploy/install_deps.sh installs it)" >&2
  exit 1
fi
cd "$root"
bad=0
while IFS= read -r -d '' f; do
  if ! "$tool" --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "format_check: ${f#./} is not formatted: clang-format-14 -i ${f#./}"
    bad=$((bad + 1))
  fi
done < <(find ./agent ./common ./coordinator ./deploy ./simulator ./tests -type f \( -name '*.cpp' -o -name '*.hpp' \) -print0 | sort -z)
if [ "$bad" -ne 0 ]; then
  echo "format_check: $bad file(s) not formatted" >&2
  exit 1
fi
echo "format_check: every C++ file is formatted"
