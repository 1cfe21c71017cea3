#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The licence line of every source file: `SPDX-License-Identifier: Apache-2.0` in the file's
comment syntax, as its first line (after a shebang line where there is one).

    python3 tools/spdx.py --check [FILE...]   # exit 1 naming the files without it
    python3 tools/spdx.py --fix [FILE...]     # adds it where it is missing

Without FILE arguments: every file git tracks or would track (untracked, not ignored) whose kind
has a comment syntax below. tools/format.sh --check and --spdx call this (the format step of
tools/ci-extra.sh).
"""
import os
import subprocess
import sys

TAG = "SPDX-License-Identifier: Apache-2.0"
SLASH = (".cpp", ".h", ".hpp", ".cc", ".comp", ".glsl", ".inc")
HASH = (".py", ".sh", ".cmake", ".toml")
HEAD = 3  # the tag must be within the first lines (after a shebang)


def comment(path):
    """The line comment of the file's language, or None for a file that is not source."""
    name = os.path.basename(path)
    if name.endswith(SLASH):
        return "//"
    if name.endswith(HASH) or name == "CMakeLists.txt":
        return "#"
    if "." not in name.lstrip("."):  # an executable script without an extension (tools/vkt)
        try:
            with open(path, "rb") as f:
                if f.read(2) == b"#!":
                    return "#"
        except OSError:
            pass
    return None


def has_tag(lines, mark):
    """Whether a comment line near the top carries the tag (a docstring that names it does not)."""
    return any(line.lstrip().startswith(mark) and TAG in line for line in lines[:HEAD + 1])


def with_tag(text, mark):
    """The text with the tag line added after a shebang, else first."""
    line = f"{mark} {TAG}\n"
    if text.startswith("#!"):
        first, _, rest = text.partition("\n")
        return first + "\n" + line + rest
    return line + text


def source_files():
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         capture_output=True, text=True, check=True).stdout
    return [p for p in out.splitlines() if os.path.isfile(p) and comment(p)]


def main(argv):
    if not argv or argv[0] not in ("--check", "--fix"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    files = [p for p in argv[1:] if comment(p)] if argv[1:] else source_files()
    missing, fixed = [], 0
    for path in files:
        mark = comment(path)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        if has_tag(text.splitlines(), mark):
            continue
        if argv[0] == "--check":
            missing.append(path)
            continue
        with open(path, "w", encoding="utf-8") as f:
            f.write(with_tag(text, mark))
        fixed += 1
    if missing:
        print(f"spdx: no '{TAG}' line (run bash tools/format.sh --spdx): {' '.join(missing)}",
              file=sys.stderr)
        return 1
    if argv[0] == "--fix":
        print(f"spdx: added the licence line to {fixed} files")
    else:
        print(f"spdx: {len(files)} source files carry the licence line")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
