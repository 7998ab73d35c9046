#!/usr/bin/env python3
"""Writes the full ROS 2 message definitions of sg_msgs's messages as a C++
header, for the schemas of sg's MCAP recordings (docs/MCAP.md).

Each definition is in the "ros2msg" form that rosbag2 stores (its
LocalMessageDefinitionSource): the type's .msg text as it is, then each
type it uses, depth first and each once, as "\\n", a line of 80 '=', a line
"MSG: pkg/Name" and that type's .msg text (with the types it uses in turn).
A field type is the first word of a line that is not a comment, without its
array suffix; a bare name is of the same package.

  msg_definitions.py --out FILE.hpp PKG_DIR...
  (PKG_DIR: a package folder with msg/*.msg, e.g. idl/sg_msgs, idl/ros/std_msgs)
"""
import argparse
import os
import re
import sys

# rosbag2's MSG_FIELD_TYPE_REGEX and PRIMITIVE_TYPES.
FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string"}
SEPARATOR = "=" * 80


def dependencies(text, package):
    found = set()
    for m in FIELD_TYPE.finditer(text):
        t = m.group(1)
        if t in PRIMITIVES:
            continue
        found.add(t if "/" in t else package + "/" + t)
    return sorted(found)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("packages", nargs="+")
    args = ap.parse_args()
    texts = {}  # "pkg/Name" -> .msg text
    for pkg_dir in args.packages:
        pkg = os.path.basename(os.path.normpath(pkg_dir))
        msg_dir = os.path.join(pkg_dir, "msg")
        for name in sorted(os.listdir(msg_dir)):
            if name.endswith(".msg"):
                with open(os.path.join(msg_dir, name), encoding="utf-8") as f:
                    texts[pkg + "/" + name[:-4]] = f.read()

    def full_text(root):
        seen = set()

        def append(name, depth):
            if depth == 0:
                sys.exit(f"msg_definitions.py: {root}: the types nest too deep")
            if name not in texts:
                sys.exit(f"msg_definitions.py: {root} uses {name}, which no package given defines")
            result = texts[name]
            for dep in dependencies(texts[name], name.split("/")[0]):
                if dep not in seen:
                    seen.add(dep)
                    result += "\n" + SEPARATOR + "\nMSG: " + dep + "\n" + append(dep, depth - 1)
            return result

        return append(root, 50)

    lines = [
        "// Written by idl/msg_definitions.py from the .msg files: do not edit.",
        "// The full ROS 2 message definition (\"ros2msg\", as rosbag2 stores it) of",
        "// every sg_msgs message, for the schemas of MCAP recordings.",
        "#pragma once",
        "",
        "namespace sg::msgs {",
        "",
        "struct MessageDefinition {",
        "  const char* type;  // \"sg_msgs/msg/PoseArray\"",
        "  const char* text;",
        "};",
        "",
        "inline constexpr MessageDefinition kMessageDefinitions[] = {",
    ]
    for name in sorted(texts):
        pkg, short = name.split("/")
        if pkg != "sg_msgs":
            continue
        text = full_text(name)
        if ")sgmsg\"" in text:
            sys.exit(f"msg_definitions.py: {name}: the text holds the raw string's delimiter")
        lines.append(f"    {{\"{pkg}/msg/{short}\", R\"sgmsg({text})sgmsg\"}},")
    lines += ["};", "", "}  // namespace sg::msgs", ""]
    out = "\n".join(lines)
    if not os.path.exists(args.out) or open(args.out, encoding="utf-8").read() != out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(out)


if __name__ == "__main__":
    main()
