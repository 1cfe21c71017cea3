#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# clang-format on the project's C++ files (.clang-format at the root), and the licence line of
# every source file (tools/spdx.py).
#   bash tools/format.sh                 # format the files changed since main's merge base
#   bash tools/format.sh --all           # format every tracked C++ file
#   bash tools/format.sh --spdx          # add the SPDX licence line where a source file lacks it
#   bash tools/format.sh --check [BASE]  # CI: fail, naming them, if files changed since BASE
#                                        # (default: the last commit) are not formatted, or if
#                                        # any source file lacks the licence line
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format: clang-format missing (Debian package clang-format)" >&2; exit 1; }
cxx='\.(cpp|h|hpp|cc)$'
mode=${1:-changed}
case "$mode" in
  --all) files=$(git ls-files | grep -E "$cxx" || true) ;;
  --spdx) exec python3 tools/spdx.py --fix ;;
  --check)
    spdx=0
    python3 tools/spdx.py --check || spdx=1
    base=${2:-HEAD~1}
    git rev-parse -q --verify "$base^{commit}" >/dev/null || base=$(git rev-list --max-parents=0 HEAD | tail -n 1)
    files=$( (git diff --name-only --diff-filter=ACMR "$base"; git diff --name-only --diff-filter=ACMR) | sort -u | grep -E "$cxx" || true)
    bad=()
    for f in $files; do
      [ -f "$f" ] || continue
      clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
    done
    if [ "${#bad[@]}" -gt 0 ]; then
      echo "format: not clang-formatted (run bash tools/format.sh): ${bad[*]}" >&2
      exit 1
    fi
    [ $spdx -eq 0 ] || exit 1
    echo "format: $(echo "$files" | grep -c . || true) changed C++ files checked since $(git rev-parse --short "$base")"
    exit 0 ;;
  *) base=$(git merge-base HEAD main 2>/dev/null || echo HEAD)
     files=$( (git diff --name-only --diff-filter=ACMR "$base"; git ls-files --others --exclude-standard) | sort -u | grep -E "$cxx" || true) ;;
esac
for f in $files; do [ -f "$f" ] && clang-format -i "$f"; done
echo "format: $(echo "$files" | grep -c . || true) files"
