#!/usr/bin/env python3
"""The layout evidence of issue 28: who includes whom between layers, which includes run up,
which reach into another library's private folder, and the size of every layer.

    python3 scripts/layout_report.py [--repo DIR] [--duplicates] [--files]

It reads the tree as text (no build needed), so the same command gives the figures of any
commit: `git worktree add /tmp/old b9731c5 && python3 scripts/layout_report.py --repo /tmp/old`.

A file's layer comes from the first rule of LAYERS its path matches. The table names the old
and the new places of what issue 28 moves, so that one script reports both trees. An include
"runs up" when the included file's layer has a higher rank than the includer's; "sideways"
when it is another layer of the same rank (e.g. one backend including another). A "private
include" is an include of a file under another library's src/ (or a backend's src/).
"""

import argparse
import collections
import os
import re
import subprocess
import sys

# (path prefix, layer, rank). First match wins, so specific prefixes come first. Lower ranks
# are lower layers: a file may include its own rank or below.
LAYERS = [
    ("rhi/", "rhi", 0),
    ("shaders/", "shaders", 0),
    ("rhi_backends/", "rhi_backends", 2),
    # every other rhi_<name>/ is a backend of rank 1 (layer_of)
    # the glTF / CPU scene library: no GPU, so it stands beside the RHI, not above it
    ("renderer/scene/", "scene", 1),
    ("scene/", "scene", 1),
    # renderer: foundations < passes < orchestrator
    ("renderer/passes/", "renderer/passes", 4),
    ("renderer/include/hm/renderer/renderer.h", "renderer/orchestrator", 5),
    ("renderer/include/hm/renderer/test_access.h", "renderer/orchestrator", 5),
    ("renderer/src/renderer.cpp", "renderer/orchestrator", 5),
    ("renderer/orchestrator/", "renderer/orchestrator", 5),
    ("renderer/foundations/", "renderer/foundations", 3),
    ("renderer/", "renderer/foundations", 3),
    # the front end: options, jobs, batch, the warm renderer, image comparison
    ("frontend/", "frontend", 6),
    ("apps/image_compare", "frontend", 6),
    ("apps/options", "frontend", 6),
    ("apps/batch", "frontend", 6),
    ("apps/atomic_output", "frontend", 6),
    ("apps/cli_parse", "frontend", 6),
    ("apps/device_options", "frontend", 6),
    ("apps/", "apps", 7),
    ("bench/", "bench", 7),
    ("python/", "python", 7),
    ("tests/", "tests", 8),
]
SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc", ".c", ".inc", ".def")
SHADER_EXT = (".glsl", ".vert", ".frag", ".comp")
INCLUDE_RE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
# Libraries whose src/ is private to them (a file in <lib>/src/ included from outside <lib>/).
# Every backend folder rhi_<name>/ is one as well (private_root).
PRIVATE_ROOTS = ["rhi", "renderer/scene", "scene", "renderer/foundations", "renderer/orchestrator", "renderer", "frontend"]
BACKEND_RE = re.compile(r"^(rhi_[a-z0-9_]+)/")


# A backend's own test code (rhi_<name>/tests/: its hooks for the shared tests, its library tests)
# belongs to the tests layer: it includes tests/support.
BACKEND_TESTS_RE = re.compile(r"^rhi_[a-z0-9_]+/tests/")


def layer_of(path):
    if BACKEND_TESTS_RE.match(path):
        return "tests", 8
    m = BACKEND_RE.match(path)
    if m and m.group(1) != "rhi_backends":
        return m.group(1), 1
    for prefix, name, rank in LAYERS:
        if path.startswith(prefix):
            return name, rank
    return None, None


def tracked_files(repo):
    try:
        out = subprocess.run(["git", "-C", repo, "ls-files", "--cached", "--others", "--exclude-standard"],
                             check=True, capture_output=True, text=True).stdout
        return sorted(p for p in out.splitlines() if os.path.isfile(os.path.join(repo, p)))
    except (subprocess.CalledProcessError, FileNotFoundError):
        files = []
        for root, dirs, names in os.walk(repo):
            dirs[:] = [d for d in dirs if not d.startswith(".") and d != "build"]
            files += [os.path.relpath(os.path.join(root, n), repo) for n in names]
        return sorted(files)


def resolve(include, includer, files_set, by_suffix):
    """The repository file an include names: relative to the includer, else the unique file
    whose path ends with it (include/hm/..., a library's own folder)."""
    local = os.path.normpath(os.path.join(os.path.dirname(includer), include))
    if local in files_set:
        return local
    hits = by_suffix.get(include.split("/")[-1], [])
    hits = [h for h in hits if h == include or h.endswith("/" + include)]
    if len(hits) == 1:
        return hits[0]
    if len(hits) > 1:
        # prefer one in the includer's own top-level folder
        top = includer.split("/")[0]
        same = [h for h in hits if h.split("/")[0] == top]
        if len(same) == 1:
            return same[0]
    return None


def private_root(path):
    """The library whose private src/ holds `path`, or None."""
    m = BACKEND_RE.match(path)
    if m and path.startswith(m.group(1) + "/src/"):
        return m.group(1)
    for root in sorted(PRIVATE_ROOTS, key=len, reverse=True):
        if path.startswith(root + "/src/") or (root == "renderer" and path.startswith("renderer/passes/")):
            return root
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repo", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--duplicates", action="store_true", help="also run the duplicates tool (20-60 s)")
    ap.add_argument("--files", action="store_true", help="list every upward and private include")
    args = ap.parse_args()
    repo = os.path.abspath(args.repo)

    files = [f for f in tracked_files(repo) if f.endswith(SOURCE_EXT + SHADER_EXT)]
    files_set = set(files)
    by_suffix = collections.defaultdict(list)
    for f in files:
        by_suffix[f.split("/")[-1]].append(f)

    edges = collections.Counter()  # (from layer, to layer) -> includes
    up, side, private, unresolved = [], [], [], 0
    sizes = collections.defaultdict(lambda: [0, 0, 0])  # layer -> files, lines, bytes
    largest = []
    for f in files:
        name, rank = layer_of(f)
        if name is None:
            continue
        with open(os.path.join(repo, f), encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        s = sizes[name]
        s[0] += 1
        s[1] += text.count("\n")
        s[2] += len(text.encode())
        largest.append((len(text.encode()), f))
        if f.endswith(SHADER_EXT):
            continue
        for inc in INCLUDE_RE.findall(text):
            target = resolve(inc, f, files_set, by_suffix)
            if target is None:
                unresolved += 1
                continue
            tname, trank = layer_of(target)
            if tname is None:
                continue
            if tname != name:
                edges[(name, tname)] += 1
                if trank > rank:
                    up.append((f, inc, name, tname))
                elif trank == rank:
                    side.append((f, inc, name, tname))
            root = private_root(target)
            if root and not (f.startswith(root + "/") and (root != "renderer" or not f.startswith("renderer/scene/"))):
                private.append((f, inc, root))

    ranks = {name: rank for _, name, rank in LAYERS}
    ranks.update({name: 1 for name in sizes if BACKEND_RE.match(name + "/") and name != "rhi_backends"})
    print("# Layout report: %s" % repo)
    print()
    print("## Size per layer (files, lines, KiB)")
    total = [sum(v[i] for v in sizes.values()) for i in range(3)]
    for name in sorted(sizes, key=lambda n: (ranks[n], n)):
        fcount, lines, size = sizes[name]
        print("  %-24s rank %d  %4d files  %7d lines  %7.1f KiB  %4.1f %%" %
              (name, ranks[name], fcount, lines, size / 1024, 100.0 * size / total[2]))
    print("  %-24s         %4d files  %7d lines  %7.1f KiB" % ("total", total[0], total[1], total[2] / 1024))
    print()
    print("## Largest files")
    for size, f in sorted(largest, reverse=True)[:10]:
        print("  %7.1f KiB  %s" % (size / 1024, f))
    print()
    print("## Includes between layers (from -> to: count; ^ runs up, = sideways)")
    for (a, b), n in sorted(edges.items(), key=lambda e: (ranks[e[0][0]], e[0][0], ranks[e[0][1]], e[0][1])):
        mark = "^" if ranks[b] > ranks[a] else ("=" if ranks[b] == ranks[a] else " ")
        print("  %s %-24s -> %-24s %4d" % (mark, a, b, n))
    both = sorted({tuple(sorted(k)) for k in edges if (k[1], k[0]) in edges})
    print()
    print("## Summary")
    print("  includes running up:        %d" % len(up))
    print("  includes sideways:          %d" % len(side))
    print("  private includes (src/ of another library): %d, %d of them outside tests/" %
          (len(private), sum(1 for f, _, _ in private if not f.startswith("tests/"))))
    print("  layer pairs including each other: %d %s" % (len(both), " ".join("%s<->%s" % p for p in both)))
    print("  includes not resolved to a repository file (system or generated): %d" % unresolved)
    if args.files:
        for title, rows in (("running up", up), ("sideways", side)):
            print()
            print("## Includes %s" % title)
            for f, inc, a, b in rows:
                print("  %s: \"%s\"  (%s -> %s)" % (f, inc, a, b))
        print()
        print("## Private includes")
        for f, inc, root in private:
            print("  %s: \"%s\"  (private to %s/)" % (f, inc, root))
    if args.duplicates:
        print()
        print("## Repeated blocks (duplicates --most 12 --seconds 120)")
        try:
            out = subprocess.run(["duplicates", "--repo", repo, "--most", "12", "--seconds", "120"], capture_output=True,
                                 text=True, timeout=300).stdout
            print(out.rstrip())
        except (FileNotFoundError, subprocess.TimeoutExpired) as e:
            print("  duplicates tool not run: %s" % e)
    return 0


if __name__ == "__main__":
    sys.exit(main())
