#!/usr/bin/env python3
"""Checks the module structure (docs/architecture.md) from the sources themselves:
- every program in stages/ includes only common/ headers (never another stage's files);
- each common/<module>'s CMake dependencies on other modules equal the modules it includes;
- the module graph has no cycles; only modules declared TORCH include libtorch, and no
  stage main does;
- each dnf.* format name appears as a string literal in exactly one file under common/ (its owner).
Prints one line per problem; exit 1 when there is any."""
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
problems = []


def sources(folder):
    for dirpath, _, files in os.walk(os.path.join(root, folder)):
        for f in files:
            if f.endswith((".cpp", ".hpp")):
                yield os.path.join(dirpath, f)


def includes(path):
    with open(path, encoding="utf-8") as f:
        return re.findall(r'^#include [<"]([^>"]+)[>"]', f.read(), re.M)


modules = sorted(d for d in os.listdir(os.path.join(root, "common")) if os.path.isdir(os.path.join(root, "common", d)))
uses, torch_modules = {}, set()
for m in modules:
    cml = open(os.path.join(root, "common", m, "CMakeLists.txt")).read()
    call = re.search(r"dnf_library\(([^)]*)\)", cml)
    args = call.group(1) if call else ""
    declared = set(re.findall(r"\bdnf_(\w+)", args.split("DEPS", 1)[1] if "DEPS" in args else ""))
    if re.search(r"dnf_library\(\s*\w+\s+TORCH\b", cml):
        torch_modules.add(m)
    used = set()
    for src in sources(os.path.join("common", m)):
        for inc in includes(src):
            if inc.startswith("common/"):
                other = inc.split("/")[1]
                if other != m:
                    used.add(other)
            if inc.startswith("stages/"):
                problems.append(f"{os.path.relpath(src, root)} includes a stage's file {inc}")
            if inc.startswith("torch/") and m not in torch_modules:
                problems.append(f"{os.path.relpath(src, root)} includes libtorch but module {m} is not TORCH")
    uses[m] = used
    if declared != used:
        problems.append(f"common/{m}/CMakeLists.txt links {sorted(declared)}, its sources include {sorted(used)}")

# Cycles (depth-first search over the include graph).
state = {}


def visit(m, path):
    state[m] = "open"
    for n in sorted(uses.get(m, ())):
        if state.get(n) == "open":
            problems.append("module cycle: " + " -> ".join(path + [m, n]))
        elif n not in state:
            visit(n, path + [m])
    state[m] = "done"


for m in modules:
    if m not in state:
        visit(m, [])

for src in sources("stages"):
    for inc in includes(src):
        rel = os.path.relpath(src, root)
        if inc.startswith("stages/"):
            problems.append(f"{rel} includes another stage's file {inc}")
        if inc.startswith("torch/"):
            problems.append(f"{rel} includes libtorch (stage mains stay torch-free)")

# One owner per format name.
owners = {}
for src in sources("common"):
    text = open(src, encoding="utf-8").read()
    for name in set(re.findall(r'"(dnf\.[a-z][a-z0-9-]*)"', text)):
        owners.setdefault(name, []).append(os.path.relpath(src, root))
for name, files in sorted(owners.items()):
    cpp = sorted(set(f[:-4] for f in files))  # a header and its source count as one owner
    if len(cpp) > 1:
        problems.append(f'format "{name}" is spelled in {len(files)} files under common/: {", ".join(sorted(files))}')

for p in problems:
    print(p)
sys.exit(1 if problems else 0)
