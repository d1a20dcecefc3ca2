#!/bin/sh
# The module graph is one-way (DESIGN.md, issue 18): CMake's own graph of the targets (cmake
# --graphviz, from a configure of its own) has no cycle among the project's libraries, the cell
# job (cellplan_cell) links none of app/'s or console/'s, and the console none of app/'s.
# Prints the project's library edges. Usage: module_graph.sh SOURCE_DIR WORK_DIR
set -eu
source=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cmake -S "$source" -B "$work/build" -DBUILD_TESTING=OFF --graphviz="$work/targets.dot" > "$work/configure.log" 2>&1 ||
  { tail -20 "$work/configure.log"; exit 1; }
python3 - "$work/targets.dot" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
# A label is the target's name, then its aliases on lines of their own.
names = {node: label.split("\\n")[0] for node, label in re.findall(r'"(node\d+)"\s*\[\s*label\s*=\s*"([^"]+)"', text)}
edges = {(names[a], names[b]) for a, b in re.findall(r'"(node\d+)"\s*->\s*"(node\d+)"', text) if a in names and b in names}
ours = {n for n in names.values() if n.startswith("cellplan")}
graph = {n: sorted(b for a, b in edges if a == n and b in ours) for n in sorted(ours)}
for n, deps in graph.items():
    if deps: print(f"{n} -> {', '.join(deps)}")
failures = []
# No cycle: a depth-first search that meets a target on its own path.
state = {}
def visit(n, path):
    state[n] = "open"
    for d in graph[n]:
        if state.get(d) == "open": failures.append("cycle: " + " -> ".join(path + [n, d]))
        elif d not in state: visit(d, path + [n])
    state[n] = "done"
for n in graph:
    if n not in state: visit(n, [])
def reach(n, seen=None):
    seen = set() if seen is None else seen
    for d in graph.get(n, []):
        if d not in seen: seen.add(d); reach(d, seen)
    return seen
app_libs = {"cellplan_cli", "cellplan_settings", "cellplan_report", "cellplan_suite", "cellplan"}
for lib, above in (("cellplan_cell", app_libs | {"cellplan_console"}), ("cellplan_console", app_libs)):
    if lib not in graph: failures.append(f"no target {lib}")
    for bad in sorted(reach(lib) & above): failures.append(f"{lib} links {bad}, a module above it")
for want in (("cellplan_console", "cellplan_cell"), ("cellplan", "cellplan_cell"), ("cellplan", "cellplan_console")):
    if want[1] not in reach(want[0]): failures.append(f"{want[0]} does not link {want[1]}")
print("\n".join(failures) if failures else "one-way: no cycle; cell below console and app, console below app")
sys.exit(1 if failures else 0)
PY
