#!/usr/bin/env python3
"""Check that no non-test function under src/ is longer than MAX_LINES lines (issue 26).

Usage: scripts/fn_lengths.py [MAX_LINES]   (from the repository root; default 150)

A function's length runs from its `fn` line to its closing brace at the same indentation, both
included. Test code is left out: the item that follows a `#[cfg(test)]` (a `mod tests { … }`, a
test-only helper `fn`) up to its end, not the rest of the file. Prints `lines path name` for each
function over the limit and exits 1 when there is one, 0 otherwise.
"""
import os
import re
import sys

MAX_LINES = 150

FN = re.compile(r"^(\s*)(pub(\([a-z]+\))? )?(const )?(async )?fn (\w+)")
CFG_TEST = re.compile(r"^(\s*)#\[cfg\(test\)\]")
ITEM = re.compile(r"^\s*(pub(\([a-z]+\))? )?(mod|fn|use|struct|enum|impl|const|static|type)\b")


def block_end(lines, i, indent):
    """Index of the line closing the block opened on line i: `indent + '}'` (or, for a
    one-line item ending in `;` or `}`, line i itself)."""
    stripped = lines[i].rstrip()
    if stripped.endswith(";") or (stripped.endswith("}") and "{" in stripped):
        return i
    for j in range(i + 1, len(lines)):
        if lines[j] == indent + "}":
            return j
    return len(lines) - 1


def test_lines(lines):
    """Indices of the lines of test-only items (each `#[cfg(test)]` and the item after it)."""
    out = set()
    i = 0
    while i < len(lines):
        m = CFG_TEST.match(lines[i])
        if not m:
            i += 1
            continue
        indent = m.group(1)
        j = i + 1
        # further attributes and doc comments before the item
        while j < len(lines) and not ITEM.match(lines[j]):
            j += 1
        end = block_end(lines, j, indent) if j < len(lines) else len(lines) - 1
        out.update(range(i, end + 1))
        i = end + 1
    return out


def long_functions(root="src", limit=MAX_LINES):
    """(lines, path, name) of every non-test function over `limit` lines under `root`."""
    found = []
    for dirpath, _, files in os.walk(root):
        for f in sorted(files):
            if not f.endswith(".rs"):
                continue
            path = os.path.join(dirpath, f)
            with open(path, encoding="utf-8") as fh:
                lines = fh.read().split("\n")
            tests = test_lines(lines)
            for i, line in enumerate(lines):
                m = FN.match(line)
                if not m or i in tests:
                    continue
                n = block_end(lines, i, m.group(1)) - i + 1
                if n > limit:
                    found.append((n, path, m.group(6)))
    return sorted(found, key=lambda x: (x[1], x[2]))


def main():
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else MAX_LINES
    found = long_functions(limit=limit)
    for n, path, name in found:
        print(n, path, name)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
