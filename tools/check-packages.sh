#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# CI guard: every system file the build used comes from a Debian package that tools/setup.sh
# installs, directly or as a dependency. Essential packages (libc6, dpkg, ...) are exempt.
#
#   bash tools/check-packages.sh [BUILD_DIR] [SETUP_SH]
#
# "Used" means: every header in the compiler's dependency files (*.d, *.o.d, compiler_depend.make,
# build.ninja's deps log is not read: CMake writes .d files for both generators), every library
# on a link line (link.txt, -lNAME resolved the way the compiler's driver resolves it), and every
# program or path CMake found (CMakeCache.txt). Each /usr file is mapped to its package with
# `dpkg -S`; the allowed set is setup.sh's PACKAGES closed over `apt-cache depends`.
# A package used but not allowed fails the check, one line each, naming the file that needs it.
set -euo pipefail
build=${1:-build}
setup=${2:-$(dirname "$0")/setup.sh}
[ -d "$build" ] || { echo "check-packages: no build directory $build" >&2; exit 2; }
[ -f "$setup" ] || { echo "check-packages: no set-up script $setup" >&2; exit 2; }
command -v dpkg >/dev/null || { echo "check-packages: not a Debian system (no dpkg); skipped"; exit 0; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# --- the packages setup.sh installs: the words of its PACKAGES=( ... ) arrays (ROS_PACKAGES too)
sed -n '/^[A-Z_]*PACKAGES=(/,/^)/p' "$setup" | sed 's/#.*//; s/[A-Z_]*PACKAGES=(//; s/)//' | tr -s ' \t' '\n' |
  grep -E '^[a-z0-9][a-z0-9.+-]+$' | sort -u >"$tmp/listed"
[ -s "$tmp/listed" ] || { echo "check-packages: no PACKAGES=( ... ) list in $setup" >&2; exit 2; }

# --- closed over their dependencies (every alternative counts), plus Essential packages -------
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
  --no-replaces --no-enhances $(cat "$tmp/listed") 2>/dev/null |
  sed -E 's/^ *\|?(Pre)?Depends: //' | grep -vE '^ ' | tr -d '<>' | sed 's/:any$//' |
  sort -u >"$tmp/closure"
dpkg-query -W -f='${Package} ${Essential}\n' | awk '$2 == "yes" {print $1}' >>"$tmp/closure"
cat "$tmp/listed" >>"$tmp/closure"
sort -u -o "$tmp/closure" "$tmp/closure"

# --- the system files the build used ------------------------------------------------------
{
  # headers: dependency files (make: compiler_depend.make / *.o.d; ninja: *.o.d)
  find "$build" \( -name '*.o.d' -o -name '*.d' -o -name 'compiler_depend.make' \) -type f \
    -exec cat {} + 2>/dev/null | tr ' \\' '\n\n' | sed 's/:$//'
  # libraries on link lines: absolute paths and -lNAME
  find "$build" \( -name link.txt -o -name build.ninja \) -type f -exec cat {} + 2>/dev/null |
    tr ' ' '\n' | grep -E '^(/usr/|-l)' || true
  # programs and paths CMake found
  grep -E '^[A-Za-z0-9_]+:(FILEPATH|PATH|STRING)=/usr/' "$build/CMakeCache.txt" 2>/dev/null |
    sed 's/^[^=]*=//' | tr ';' '\n' || true
} | grep -E '^(/usr/|/lib|/bin|-l)' | sort -u >"$tmp/used.raw"

# -lNAME -> the file the driver would link (shared first, as ld does)
: >"$tmp/used"
while read -r f; do
  case "$f" in
    -l*)
      n=${f#-l}
      for cand in "lib$n.so" "lib$n.a"; do
        p=$(${CXX:-c++} -print-file-name="$cand" 2>/dev/null || true)
        if [ -n "$p" ] && [ "$p" != "$cand" ] && [ -e "$p" ]; then echo "$p" >>"$tmp/used"; break; fi
      done ;;
    *) if [ -e "$f" ]; then echo "$f" >>"$tmp/used"; fi ;;
  esac
done <"$tmp/used.raw"

# A symbolic link's target counts too (libfftw3f.so -> libfftw3f.so.3: two packages).
while read -r f; do
  [ -d "$f" ] && continue
  f=$(realpath -s "$f")
  echo "$f"
  if [ -L "$f" ]; then readlink -f "$f"; fi
done <"$tmp/used" | sort -u >"$tmp/files"

# --- file -> package: one pass over dpkg's file lists (faster than dpkg -S per file). Merged
# /usr: dpkg may know a file under /lib or /bin, so try it without its /usr prefix too.
for f in /var/lib/dpkg/info/*.list; do
  n=${f##*/}; n=${n%.list}; echo "${n%%:*} $f"
done >"$tmp/lists"
awk 'NR == FNR { owner_of_list[$2] = $1; next }
     FNR == 1 { pkg = owner_of_list[FILENAME] }
     { if (!($0 in owner)) owner[$0] = pkg }
     END {
       while ((getline f < USED) > 0) {
         g = f; sub(/^\/usr/, "", g)
         if (f in owner) print owner[f], f
         else if (g in owner) print owner[g], f
         else print "-", f
       }
     }' USED="$tmp/files" "$tmp/lists" /var/lib/dpkg/info/*.list >"$tmp/mapped"
grep -v '^- ' "$tmp/mapped" >"$tmp/owners" || true
# A file no package owns (hand-installed, /usr/local) fails too; a symbolic link made by a
# maintainer script (/usr/bin/c++ -> /etc/alternatives) counts through its target instead.
grep '^- ' "$tmp/mapped" | cut -c3- | while read -r f; do if [ ! -L "$f" ]; then echo "$f"; fi; done \
  >"$tmp/unowned" || true

fail=0
while read -r pkg; do
  base=${pkg%%:*}
  if ! grep -qxF "$base" "$tmp/closure"; then
    example=$(awk -v p="$pkg" '$1 == p {print $2; exit}' "$tmp/owners")
    echo "check-packages: the build uses $example from Debian package $base, which tools/setup.sh does not install (add it to PACKAGES)" >&2
    fail=1
  fi
done < <(cut -d' ' -f1 "$tmp/owners" | sort -u)

while read -r f; do
  echo "check-packages: the build uses $f, which no Debian package installs" >&2
  fail=1
done <"$tmp/unowned"

used=$(cut -d' ' -f1 "$tmp/owners" | sort -u | wc -l)
files=$(wc -l <"$tmp/files")
if [ "$fail" -ne 0 ]; then exit 1; fi
echo "check-packages: $files system files from $used Debian packages, all installed by tools/setup.sh"
