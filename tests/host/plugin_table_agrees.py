#!/usr/bin/env python3
"""The host's function table (the PA_HOST_PLUGIN_FUNCTIONS X-macro of src/host/plugin_loader.hpp)
names every function of include/pointanim/pointanim.h, in header order, and nothing else.

usage: plugin_table_agrees.py REPO
"""
import os
import re
import sys


def main():
    repo = sys.argv[1]
    with open(os.path.join(repo, "include", "pointanim", "pointanim.h"), encoding="utf-8") as f:
        header = re.sub(r"/\*.*?\*/", " ", f.read(), flags=re.S)
    with open(os.path.join(repo, "src", "host", "plugin_loader.hpp"), encoding="utf-8") as f:
        loader = f.read()
    declared = re.findall(r"PA_API\s+[^;{]*?\b(pa_\w+)\s*\(", header)
    macro = re.search(r"#define PA_HOST_PLUGIN_FUNCTIONS\(X\)((?:[^\n]*\\\n)*[^\n]*)", loader)
    if not macro:
        print("plugin_loader.hpp: no PA_HOST_PLUGIN_FUNCTIONS")
        return 1
    listed = re.findall(r"X\((pa_\w+)\)", macro.group(1))
    if listed == declared:
        print("%d functions, in header order" % len(listed))
        return 0
    print("missing from the table: %s" % [n for n in declared if n not in listed])
    print("not in pointanim.h: %s" % [n for n in listed if n not in declared])
    if sorted(listed) == sorted(declared):
        print("same functions, other order")
    return 1


if __name__ == "__main__":
    sys.exit(main())
