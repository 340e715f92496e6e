#!/usr/bin/env python3
"""Every #include of one module's header by another module's source is an edge
CMake declares: the including target links the header's target, directly or
through a PUBLIC/INTERFACE link. Reads the graph CMake wrote
(build/module_graph.tsv: target, sources, links, interface links).

A header belongs to the target whose sources hold the .cpp of the same name,
or that lists the header itself (header-only ones); a header no target holds
is an error too, so a new header-only file has to be given a home."""
import re
import sys
from pathlib import Path

source_root, graph_file = Path(sys.argv[1]), Path(sys.argv[2])
src = source_root / "src"

sources, links, interface = {}, {}, {}
for line in graph_file.read_text().splitlines():
    target, srcs, direct, iface = (line.split("\t") + ["", "", ""])[:4]
    sources[target] = [Path(s) if Path(s).is_absolute() else source_root / s for s in srcs.split(";") if s]
    links[target] = [x for x in direct.split(";") if x]
    interface[target] = [x for x in iface.split(";") if x]

owner = {}  # path relative to src -> target
for target, files in sources.items():
    for f in files:
        try:
            rel = f.resolve().relative_to(src.resolve())
        except ValueError:
            continue  # generated headers, tests
        owner[rel.with_suffix(".h") if rel.suffix == ".cpp" else rel] = target
        if rel.suffix == ".cpp":
            owner[rel] = target


def reach(target):
    """The targets whose headers target's sources may include."""
    seen, todo = {target}, list(links.get(target, []))
    while todo:
        t = todo.pop()
        if t in seen:
            continue
        seen.add(t)
        todo.extend(interface.get(t, []))
    return seen


include = re.compile(r'^\s*#\s*include\s+"([a-z_]+/[A-Za-z0-9_/]+\.h)"', re.M)
problems, edges = [], 0
for path in sorted(src.rglob("*")):
    if path.suffix not in (".h", ".cpp"):
        continue
    rel = path.relative_to(src)
    if rel not in owner:
        problems.append(f"src/{rel} belongs to no CMake target: list it in its module's add_library")
        continue
    me = owner[rel]
    allowed = reach(me)
    for header in include.findall(path.read_text()):
        h = Path(header)
        if not (src / h).exists():
            continue  # a generated header (presets.h, configs.h)
        if h not in owner:
            problems.append(f"src/{h} belongs to no CMake target: list it in its module's add_library")
            continue
        edges += 1
        if owner[h] not in allowed:
            problems.append(f"src/{rel} ({me}) includes {header} ({owner[h]}) but {me} does not link {owner[h]}")

if problems:
    print("\n".join(sorted(set(problems))))
    sys.exit(1)
print(f"{edges} includes between files of {len(owner)} sources and headers, each a declared edge")
