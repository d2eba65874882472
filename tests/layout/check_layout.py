#!/usr/bin/env python3
"""posecast's module boundaries, checked from the sources.

For every module folder: the posecast modules its CMakeLists.txt links (posecast::NAME) are
its direct dependencies; a source or public header may include only its own headers and the
public headers of modules it reaches through them; nothing includes another folder's src/;
the dependency graph has no cycle; the README's layout table names the same direct
dependencies; no source file outside tests/ is longer than 600 lines. Exit 1 with one line
per finding."""
import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
MODULES = ["core", "bodies", "renderer", "estimators", "scenarios", "datasets", "viewpoint",
           "experiments", "plugin", "cli", "testing"]
MAX_LINES = 600
problems = []


def direct_deps(module):
    text = (ROOT / module / "CMakeLists.txt").read_text()
    deps = set(re.findall(r"posecast::(\w+)", text))
    deps.discard(module)
    deps.discard("plugin_loader")  # the loader lives in plugin/
    if module != "plugin" and "posecast::plugin_loader" in text:
        deps.add("plugin")
    return deps


deps = {m: direct_deps(m) for m in MODULES}


def reach(m, seen=None):
    seen = set() if seen is None else seen
    for d in deps[m]:
        if d not in seen:
            seen.add(d)
            reach(d, seen)
    return seen


for m in MODULES:
    if m in reach(m):
        problems.append(f"{m}: depends on itself through {sorted(deps[m])} (a cycle)")

for m in MODULES:
    allowed = reach(m) | {m}
    for path in sorted((ROOT / m).rglob("*")):
        if path.suffix not in (".c", ".cpp", ".h") or not path.is_file():
            continue
        rel = path.relative_to(ROOT)
        lines = path.read_text(errors="replace").splitlines()
        if len(lines) > MAX_LINES:
            problems.append(f"{rel}: {len(lines)} lines, more than {MAX_LINES}")
        for n, line in enumerate(lines, 1):
            inc = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
            if not inc:
                continue
            target = inc.group(1)
            if "src/" in target or target.startswith("../"):
                problems.append(f"{rel}:{n}: includes '{target}', another folder's sources")
            used = re.match(r"posecast/(\w+)/", target)
            if used and used.group(1) not in allowed:
                problems.append(f"{rel}:{n}: includes '{target}' but {m}/CMakeLists.txt does not "
                                f"link posecast::{used.group(1)} (links: {sorted(deps[m])})")

# the README's layout table: | `folder/` | what | links |
readme = (ROOT / "README.md").read_text()
for m in MODULES:
    row = re.search(r"^\| `" + m + r"/` \|[^\n]*\| ([^|\n]*) \|$", readme, re.M)
    if not row:
        problems.append(f"README.md: the layout table has no row for {m}/")
        continue
    listed = {w for w in re.findall(r"[a-z]+", row.group(1)) if w in MODULES}
    if "loader" in row.group(1):
        listed.add("plugin")
    if listed != deps[m]:
        problems.append(f"README.md: {m}/ links {sorted(listed)} in the layout table, "
                        f"{m}/CMakeLists.txt links {sorted(deps[m])}")

for p in problems:
    print(p)
print(f"layout: {len(MODULES)} modules, {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
