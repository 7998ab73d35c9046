#!/usr/bin/env python3
"""Walks docs/PLUGINS.md's walkthrough as a reader does: every ```sh block
from "## Walkthrough" to the end, in order, run as written from the source
tree with the installed bin/ first on PATH. Two things are mapped, and only
these: the doc's install prefix /opt/sg is the test's prefix, and its build
directory /tmp/inside is a directory of the test's own (so that runs side by
side do not meet). A line "$ COMMAND" is a command whose output the doc
shows: the lines after it, up to the block's end or the next "$ ", must be
what it prints. Any command that fails, or prints otherwise, fails the walk
with the doc's line.

usage: walk_plugins_doc.py DOC SOURCE_DIR PREFIX WORK_DIR
"""
import os
import subprocess
import sys


def blocks(doc_lines):
    """(line number, [lines]) of each ```sh block after '## Walkthrough'."""
    inside, start, body, walking = False, 0, [], False
    for n, line in enumerate(doc_lines, 1):
        if line.startswith("## "):
            walking = line.startswith("## Walkthrough")
        if not walking:
            continue
        if not inside and line.strip() == "```sh":
            inside, start, body = True, n, []
        elif inside and line.strip() == "```":
            inside = False
            yield start, body
        elif inside:
            body.append((n, line.rstrip("\n")))


def steps(body):
    """(line, command, expected output or None) of one block."""
    out, i = [], 0
    while i < len(body):
        n, line = body[i]
        i += 1
        if not line.strip():
            continue
        if line.startswith("$ "):
            expected = []
            while i < len(body) and not body[i][1].startswith("$ "):
                expected.append(body[i][1])
                i += 1
            out.append((n, line[2:], "\n".join(expected).strip("\n")))
        else:
            out.append((n, line, None))
    return out


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    doc, src, prefix, work = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    with open(doc, encoding="utf-8") as f:
        lines = f.readlines()
    env = dict(os.environ, PATH=os.path.join(prefix, "bin") + os.pathsep + os.environ.get("PATH", ""))
    build = os.path.join(work, "inside")
    ran = 0
    for start, body in blocks(lines):
        for n, command, expected in steps(body):
            run = command.replace("/opt/sg", prefix).replace("/tmp/inside", build)
            print(f"walk: {os.path.basename(doc)}:{n}: {command}", flush=True)
            p = subprocess.run(["bash", "-euo", "pipefail", "-c", run], cwd=src, env=env,
                               capture_output=True, text=True)
            if p.returncode != 0:
                print(f"FAIL {doc}:{n}: '{command}' exited {p.returncode}\n{p.stdout}{p.stderr}", file=sys.stderr)
                return 1
            if expected is not None and p.stdout.strip("\n") != expected:
                print(f"FAIL {doc}:{n}: '{command}' printed\n{p.stdout}\nthe doc shows\n{expected}", file=sys.stderr)
                return 1
            ran += 1
    if ran == 0:
        print(f"FAIL {doc}: no ```sh block in its walkthrough", file=sys.stderr)
        return 1
    print(f"walk: {ran} commands of {os.path.basename(doc)}'s walkthrough ran as written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
