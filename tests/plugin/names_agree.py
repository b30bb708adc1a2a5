#!/usr/bin/env python3
"""The names of the ABI's enums agree everywhere they are written: the values of pointanim.h,
the one table per enum (include/pointanim/names.hpp), the Blender binding's dictionaries
(hosts/blender/pointanim/abi.py) and the add-on's menu words (props.py), and the binding's
defaults (abi.py DEFAULT_*) with the plugin's. Any disagreement fails.

usage: names_agree.py REPO
"""
import ast
import os
import re
import sys

ENUMS = {  # C prefix -> (names.hpp table, abi.py dicts (together the table), props.py words)
    "PA_TOOL_": ("tools", ("TOOLS",), "_TOOL_TEXT"),
    "PA_FALLOFF_": ("falloffs", ("FALLOFFS",), "_FALLOFF_TEXT"),
    "PA_INTERPOLATION_": ("interpolations", ("INTERPOLATIONS",), "_INTERPOLATION_TEXT"),
    # The mirror's "none" has no name (a tool event without "mirror"); props.py maps its menu to
    # the table's names through MIRROR_PLANES (values: names, or None for off).
    "PA_MIRROR_": ("mirrors", ("MIRRORS",), "MIRROR_PLANES"),
}
UNNAMED = {"PA_MIRROR_NONE"}  # enum values no table names


# The binding's defaults (abi.py) and where the plugin states them: (abi.py name, enum prefix,
# file, pattern whose group is the default as the C++ enum's member or as its table name).
DEFAULTS = (
    ("DEFAULT_INTERPOLATION", "PA_INTERPOLATION_", ("include", "pointanim", "deformer.hpp"),
     r"\binterpolation = spline::Interpolation::(\w+);"),
    ("DEFAULT_FALLOFF", "PA_FALLOFF_", ("src", "io", "session.cpp"),
     r'"falloff", names::falloffs, "([^"]+)"'),
)


def read(repo, *parts):
    with open(os.path.join(repo, *parts), encoding="utf-8") as f:
        return f.read()


def header_values(text, prefix):
    """{PA_TOOL_MOVE: 0, ...} without the MIN/MAX sentinels."""
    found = {}
    for name, value in re.findall(r"\b(%s\w+)\s*=\s*(-?0x[0-9a-fA-F]+|-?\d+)" % prefix, text):
        if not name.endswith(("_MIN_ENUM", "_MAX_ENUM")):
            found[name] = int(value, 0)
    return found


def table_entries(text, table):
    """{"move": "PA_TOOL_MOVE", ...} of one names.hpp table, in order."""
    body = re.search(r"\b%s\{\{(.*?)\}\};" % table, text, flags=re.S)
    if not body:
        raise SystemExit("names.hpp: no table %s" % table)
    return dict((n, c) for c, n in re.findall(r"\{(PA_\w+),\s*\"([^\"]+)\"\}", body.group(1)))


def python_dict(text, name, path):
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise SystemExit("%s: no %s" % (path, name))


def main():
    repo = sys.argv[1]
    header = read(repo, "include", "pointanim", "pointanim.h")
    names = read(repo, "include", "pointanim", "names.hpp")
    abi = read(repo, "hosts", "blender", "pointanim", "abi.py")
    props = read(repo, "hosts", "blender", "pointanim", "props.py")
    problems = []
    for prefix, (table, binding, words) in ENUMS.items():
        values = {n: v for n, v in header_values(header, prefix).items() if n not in UNNAMED}
        entries = table_entries(names, table)
        if sorted(entries.values()) != sorted(values):
            problems.append("names.hpp %s names %s, pointanim.h declares %s"
                            % (table, sorted(entries.values()), sorted(values)))
        expected = {name: values.get(constant) for name, constant in entries.items()}
        bound = {}
        for name in binding:
            bound.update(python_dict(abi, name, "abi.py"))
        if bound != expected:
            problems.append("abi.py %s = %s, but names.hpp and pointanim.h give %s"
                            % (" + ".join(binding), bound, expected))
        menu = python_dict(props, words, "props.py")
        if words == "MIRROR_PLANES":
            menu = {v for v in menu.values() if v is not None}
        if set(menu) != set(expected):
            problems.append("props.py %s words %s, the table names %s"
                            % (words, sorted(menu), sorted(expected)))
        print("%s: %s" % (table, expected))
        for default, default_prefix, where, pattern in DEFAULTS:
            if default_prefix != prefix:
                continue
            found = re.search(pattern, read(repo, *where))
            if not found:
                problems.append("%s: no default matching %s" % (os.path.join(*where), pattern))
                continue
            stated = found.group(1)
            by_member = {c[len(prefix):].lower(): n for n, c in entries.items()}
            plugin = stated if stated in entries else by_member.get(stated)
            bound = python_dict(abi, default, "abi.py")
            if bound != plugin:
                problems.append("abi.py %s = %r, the plugin's default (%s) is %r"
                                % (default, bound, os.path.join(*where), plugin))
            print("%s: %r" % (default, bound))
    # The fields of each event type: names.hpp event_fields and session.py EVENT_FIELDS.
    body = re.search(r"\bevent_fields\{\{(.*?)\}\};", names, flags=re.S)
    if not body:
        problems.append("names.hpp: no table event_fields")
    else:
        plugin_fields = {
            kind: tuple(fields.split())
            for kind, fields in re.findall(r"\{EventType::(\w+),\s*\"([^\"]*)\"\}", body.group(1))
        }
        session = read(repo, "hosts", "blender", "pointanim", "session.py")
        addon_fields = python_dict(session, "EVENT_FIELDS", "session.py")
        if plugin_fields != addon_fields:
            problems.append("session.py EVENT_FIELDS = %s, names.hpp event_fields = %s"
                            % (addon_fields, plugin_fields))
        print("event_fields: %d event types" % len(plugin_fields))
    for p in problems:
        print("MISMATCH: " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
