#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Test of the CI package guard (tools/check-packages.sh): a build that uses FFTW passes with
# the project's setup.sh and fails, naming libfftw3-dev and libfftw3-single3, with a setup.sh
# that does not list libfftw3-dev.  Exit 77 (ctest: skipped) off Debian or without FFTW.
set -uo pipefail
src=${VKT_SOURCE_DIR:?VKT_SOURCE_DIR not set}
command -v dpkg >/dev/null && command -v apt-cache >/dev/null || { echo "SKIP: not a Debian system"; exit 77; }
[ -e /usr/include/fftw3.h ] || { echo "SKIP: FFTW headers absent (libfftw3-dev)"; exit 77; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A fake build tree: one object's dependency file names fftw3.h, one link line -lfftw3f.
mkdir -p "$tmp/build/CMakeFiles/peer.dir"
printf 'peer.o: /work/peer.cpp /usr/include/fftw3.h \\\n /usr/include/stdio.h\n' \
  >"$tmp/build/CMakeFiles/peer.dir/peer.cpp.o.d"
echo "/usr/bin/c++ -O2 CMakeFiles/peer.dir/peer.cpp.o -o peer -lfftw3f" \
  >"$tmp/build/CMakeFiles/peer.dir/link.txt"
grep -v 'libfftw3-dev' "$src/tools/setup.sh" >"$tmp/setup-without-fftw.sh"

fail() { echo "FAIL: $*"; exit 1; }

out=$(bash "$src/tools/check-packages.sh" "$tmp/build" "$src/tools/setup.sh" 2>&1) ||
  fail "guard rejected the project's own setup.sh: $out"
echo "with setup.sh: $out"

out=$(bash "$src/tools/check-packages.sh" "$tmp/build" "$tmp/setup-without-fftw.sh" 2>&1)
rc=$?
echo "without libfftw3-dev: rc=$rc"
echo "$out"
[ "$rc" -eq 1 ] || fail "guard passed a setup.sh without libfftw3-dev (rc $rc)"
grep -q 'fftw3.h from Debian package libfftw3-dev' <<<"$out" || fail "no line names libfftw3-dev"
grep -q 'Debian package libfftw3-single3' <<<"$out" || fail "no line names libfftw3-single3"
[ "$(grep -c 'check-packages:' <<<"$out")" -eq 2 ] || fail "expected exactly two failure lines"

out=$(bash "$src/tools/check-packages.sh" "$tmp/no-such-build" "$src/tools/setup.sh" 2>&1)
[ $? -eq 2 ] || fail "a missing build directory must exit 2: $out"
echo "PASS"
