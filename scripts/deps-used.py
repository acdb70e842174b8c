#!/usr/bin/env python3
"""Every package scripts/install-deps.sh installs is used (the deps_used test).

A library package (-dev) is used when the sources (src/, tests/, bench/, fuzz/) include one of
the headers it installs. A package listed for what another package's headers include is named in
INDIRECT with that package, and the check confirms the other package's headers do include it. A
tool is used when the tree calls it (TOOLS: the word to look for). Reads the package files with
dpkg -L, so it runs on Debian only; elsewhere it says SKIPPED.

Usage: deps-used.py SOURCE_DIR     exit 0 all used, 1 a package nothing uses, 77 skipped
"""
import os
import re
import subprocess
import sys

# Tools: the word that shows the tree uses them.
TOOLS = {
    "build-essential": "CMAKE_CXX", "cmake": "cmake_minimum_required", "pkg-config": "pkg_check_modules",
    "parallel": "parallel --will-cite", "xz-utils": "xz", "universal-ctags": "ctags",
    "python3-rosbag": "import rosbag", "chromium": "chromium", "slurm-wlm": "sbatch", "munge": "munged",
}
# Packages whose headers another package's headers include: package -> the including package.
INDIRECT = {
    "libconsole-bridge-dev": "librosbag-storage-dev",
    "pluginlib-dev": "librosbag-storage-dev",
    "libboost-system-dev": "librosbag-storage-dev",
    "libament-index-cpp-dev": "pluginlib-dev",
    "librcutils-dev": "pluginlib-dev",
    "libroscpp-core-dev": "librosbag-storage-dev",
}
# The names the INDIRECT packages are included by (their include roots, or the Boost library).
INDIRECT_NAMES = {"libboost-system-dev": ["boost/"]}


def packages(script):
    text = "\n".join(line.split("#")[0] for line in open(script, encoding="utf-8"))
    out = []
    for block in re.findall(r"(?:PACKAGES|SLURM_PACKAGES)=\((.*?)\)", text, re.S):
        out += [p for p in block.split() if not p.startswith('"')]
    return out


def include_roots(pkg):
    """What `#include <...>` names a package's headers start with."""
    files = subprocess.run(["dpkg", "-L", pkg], capture_output=True, text=True).stdout.split()
    roots = set()
    for f in files:
        m = re.match(r"/usr/include/(?:x86_64-linux-gnu/|aarch64-linux-gnu/)?([^/]+)(/([^/]+))?", f)
        if not m or m.group(1) in ("x86_64-linux-gnu", "aarch64-linux-gnu"):
            continue
        roots.add(m.group(1) + ("/" if m.group(2) or os.path.isdir(f) else ""))
        if m.group(3) and os.path.isdir(f):  # include dirs such as eigen3/ and pcl-1.13/: <Eigen/Core>, <pcl/...>
            roots.add(m.group(3) + "/")
    return sorted(roots)


def includes(tree_files):
    found = set()
    for f in tree_files:
        try:
            for m in re.finditer(r'#\s*include\s*[<"]([^>"]+)[>"]', open(f, encoding="utf-8", errors="replace").read()):
                found.add(m.group(1))
        except OSError:
            pass
    return found


def uses_root(names, roots):
    return any(n == r or (r.endswith("/") and n.startswith(r)) for n in names for r in roots)


def header_text(pkg):
    files = subprocess.run(["dpkg", "-L", pkg], capture_output=True, text=True).stdout.split()
    return "".join(open(f, encoding="utf-8", errors="replace").read() for f in files
                   if f.startswith("/usr/include/") and os.path.isfile(f))


def main():
    source = sys.argv[1]
    if subprocess.run(["sh", "-c", "command -v dpkg"], capture_output=True).returncode != 0:
        print("SKIPPED: no dpkg (not Debian): the package lists cannot be read")
        return 77
    tree = [os.path.join(d, f) for top in ("src", "tests", "bench", "fuzz") for d, _, fs in os.walk(os.path.join(source, top))
            for f in fs]
    text = "".join(open(f, encoding="utf-8", errors="replace").read() for f in tree + [
        os.path.join(d, f) for top in ("scripts", "docs", "cmake") for d, _, fs in os.walk(os.path.join(source, top)) for f in fs
    ] + [os.path.join(source, n) for n in ("CMakeLists.txt", "Makefile", "README.md")] if not f.endswith(".png"))
    used_includes = includes([f for f in tree if f.endswith((".h", ".cc", ".hpp", ".cpp"))])
    unused = []
    for pkg in packages(os.path.join(source, "scripts", "install-deps.sh")):
        if pkg in TOOLS:
            ok, why = TOOLS[pkg] in text, f"the tree uses {TOOLS[pkg]!r}"
        elif pkg in INDIRECT:
            names = INDIRECT_NAMES.get(pkg) or include_roots(pkg)
            by = header_text(INDIRECT[pkg])
            ok = any(re.search(r'#\s*include\s*[<"]' + re.escape(n), by) for n in names)
            why = f"{INDIRECT[pkg]}'s headers include {names}"
        else:
            roots = include_roots(pkg)
            ok, why = uses_root(used_includes, roots), f"the sources include one of {roots}"
        print(f"{'used' if ok else 'UNUSED'}  {pkg}: {why}")
        if not ok:
            unused.append(pkg)
    if unused:
        print(f"install-deps.sh installs what nothing uses: {' '.join(unused)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
