#!/usr/bin/env python3
"""Fails when a source file includes a header of a part its own part does not declare.

    check_parts.py PARTS_TXT SOURCE_ROOT

PARTS_TXT (written by cmake/parts.cmake) has one line per part: FOLDER:NAME:DEP,DEP,... with
FOLDER relative to SOURCE_ROOT (core/rgbe, server/http). A file in FOLDER may include
"X/..." where X names a folder of one of its part's dependencies, direct or transitive, or its
own. Prints each file, line and include that breaks it, and exits 1.
"""
import os
import re
import sys


def main():
    parts_txt, root = sys.argv[1], sys.argv[2]
    folder_of, deps_of = {}, {}
    for line in open(parts_txt):
        line = line.strip()
        if not line:
            continue
        folder, name, deps = line.split(":")
        folder_of[name] = folder
        deps_of[name] = [d for d in deps.split(",") if d]

    def reach(name, seen):
        for d in deps_of[name]:
            if d not in seen:
                seen.add(d)
                reach(d, seen)
        return seen

    # "rgbe/x.h" means the folder rgbe under core/ or server/ (the include roots).
    short = {os.path.basename(f): n for n, f in folder_of.items()}
    include = re.compile(r'^\s*#\s*include\s+"([a-z0-9_]+)/')
    broken = []
    for name, folder in sorted(folder_of.items()):
        allowed = reach(name, {name})
        path = os.path.join(root, folder)
        for base, _, files in os.walk(path):
            for f in sorted(files):
                if not f.endswith((".h", ".cpp")):
                    continue
                file = os.path.join(base, f)
                for number, text in enumerate(open(file, encoding="utf-8"), 1):
                    m = include.match(text)
                    if not m or m.group(1) not in short:
                        continue
                    used = short[m.group(1)]
                    if used not in allowed:
                        broken.append(f"{os.path.relpath(file, root)}:{number}: includes "
                                      f"{m.group(1)}/, but part {name} does not depend on {used}")
    for b in broken:
        print(b, file=sys.stderr)
    if broken:
        print(f"{len(broken)} include(s) outside the declared parts (cmake/parts.cmake, "
              "core/CMakeLists.txt, server/CMakeLists.txt)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
