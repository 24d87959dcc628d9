#!/usr/bin/env python3
"""bench/stack_usage.py — the deepest stack each public entry point of LandingController can need.

Reads the call graph GCC writes with -fcallgraph-info=su (a .ci file: every function's own frame
in bytes, and its calls) and prints, for each entry point, the largest sum of frames along any
call path below it, with that path. It is an upper bound on the code GCC compiled: it counts every
branch as taken (the deck acceleration predictor's solve, off by default, included unless
--exclude names it), and a call GCC cannot see (libm, through a pointer) adds nothing. Run by
bench/stack_usage.sh.

  stack_usage.py FILE.ci [--exclude SUBSTRING]...
"""
import re
import sys


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    path, excludes = argv[1], []
    i = 2
    while i < len(argv):
        if argv[i] == "--exclude" and i + 1 < len(argv):
            excludes.append(argv[i + 1])
            i += 2
        else:
            print("stack_usage.py: unknown argument " + argv[i], file=sys.stderr)
            return 2
    text = open(path).read()
    nodes = {}
    for m in re.finditer(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
        frame = re.search(r"\\n(\d+) bytes \(([^)]*)\)", m.group(2))
        name = m.group(2).split("\\n")[0]
        nodes[m.group(1)] = (int(frame.group(1)) if frame else 0, name, frame.group(2) if frame else "")
    calls = {}
    for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
        calls.setdefault(m.group(1), set()).add(m.group(2))
    if not nodes:
        print("stack_usage.py: no functions in " + path, file=sys.stderr)
        return 1

    def info(n):
        return nodes.get(n, (0, n, "external"))

    memo = {}

    def deepest(n, on_path):
        if n in memo:
            return memo[n]
        best = (0, [])
        for c in calls.get(n, ()):
            if c in on_path or any(x in info(c)[1] for x in excludes):
                continue
            d = deepest(c, on_path | {n})
            if d[0] > best[0]:
                best = d
        memo[n] = (info(n)[0] + best[0], [n] + best[1])
        return memo[n]

    sys.setrecursionlimit(100000)
    entries = ("push_vehicle_state", "push_range", "push_tags", "push_vessel_fix", "push_land_detector", "step")
    found = 0
    for entry in entries:
        for n, (_, name, _) in sorted(nodes.items()):
            head = name.split("(")[0]
            if "LandingController<" in head and head.endswith("::" + entry):
                total, chain = deepest(n, frozenset())
                found += 1
                print("%-20s %6d bytes" % (entry, total))
                for c in chain:
                    size, cname, kind = info(c)
                    print("    %6d  %-16s %s" % (size, kind, cname[:110]))
    return 0 if found else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
