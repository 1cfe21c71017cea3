#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Test of the licence-line fixer and check (tools/spdx.py, run by tools/format.sh --spdx and
# --check): every kind of source file gets the line in its comment syntax, after a shebang, once;
# files that are not source are left alone; the check fails naming a file without it.
set -uo pipefail
src=${VKT_SOURCE_DIR:?VKT_SOURCE_DIR not set}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
tag='SPDX-License-Identifier: Apache-2.0'

printf '#include <a.h>\n' >"$tmp/a.cpp"
printf '#version 450\nvoid main() {}\n' >"$tmp/k.comp"
printf '#!/usr/bin/env bash\necho hi\n' >"$tmp/s.sh"
printf '"""Docstring naming SPDX-License-Identifier: Apache-2.0."""\nimport os\n' >"$tmp/m.py"
printf 'project(x)\n' >"$tmp/CMakeLists.txt"
printf '#!/usr/bin/env bash\ntrue\n' >"$tmp/run"
printf '# Title\n' >"$tmp/notes.md"
files=("$tmp/a.cpp" "$tmp/k.comp" "$tmp/s.sh" "$tmp/m.py" "$tmp/CMakeLists.txt" "$tmp/run"
  "$tmp/notes.md")

out=$(python3 "$src/tools/spdx.py" --check "${files[@]}" 2>&1) &&
  fail "check passed files without the line"
for f in a.cpp k.comp s.sh m.py CMakeLists.txt run; do
  [[ $out == *"$tmp/$f"* ]] || fail "check did not name $f: $out"
done
[[ $out == *notes.md* ]] && fail "check named a Markdown file: $out"

python3 "$src/tools/spdx.py" --fix "${files[@]}" || fail "fix failed"
python3 "$src/tools/spdx.py" --check "${files[@]}" || fail "check failed after the fix"
[ "$(head -1 "$tmp/a.cpp")" = "// $tag" ] || fail "a.cpp: $(head -1 "$tmp/a.cpp")"
[ "$(sed -n 2p "$tmp/k.comp")" = "#version 450" ] || fail "k.comp: #version moved off line 2"
[ "$(head -1 "$tmp/s.sh")" = "#!/usr/bin/env bash" ] || fail "s.sh: the shebang is not first"
[ "$(sed -n 2p "$tmp/s.sh")" = "# $tag" ] || fail "s.sh: $(sed -n 2p "$tmp/s.sh")"
[ "$(sed -n 2p "$tmp/run")" = "# $tag" ] || fail "run: $(sed -n 2p "$tmp/run")"
[ "$(head -1 "$tmp/m.py")" = "# $tag" ] || fail "m.py: $(head -1 "$tmp/m.py")"
[ "$(head -1 "$tmp/CMakeLists.txt")" = "# $tag" ] || fail "CMakeLists.txt: no line 1 tag"
[ "$(cat "$tmp/notes.md")" = "# Title" ] || fail "notes.md was changed"
before=$(cat "${files[@]}" | md5sum)
python3 "$src/tools/spdx.py" --fix "${files[@]}" >/dev/null || fail "second fix failed"
[ "$(cat "${files[@]}" | md5sum)" = "$before" ] || fail "a second fix changed the files"
echo "spdx: fixer and check ok"
