#!/usr/bin/env python3
"""Include cycles between the project's modules (docs/ARCHITECTURE.md "Dependencies").

A module is a header and its .cpp (uq/study/study.hpp + uq/study/study.cpp): study.cpp including sweep.hpp,
which includes runner.hpp, which includes study.hpp, is a cycle of three modules even though no
header includes itself. Prints each strongly connected component of more than one module and
the folder-level graph, and the graph of uq/'s role folders (uq/core, uq/run, ...; its root files
are "uq"); exits 1 if there is a cycle in any of them. Usage: scripts/include_cycles.py [ROOT]
"""
import os
import re
import sys

FOLDERS = ("apps", "uq", "ode", "samplers", "fields", "analytic", "bar", "dem")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def modules(root):
    graph = {}
    for folder in FOLDERS:
        for base, _, files in os.walk(os.path.join(root, folder)):
            for name in files:
                if not name.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.relpath(os.path.join(base, name), root)
                module = os.path.splitext(path)[0]
                with open(os.path.join(root, path), encoding="utf-8") as f:
                    text = f.read()
                deps = graph.setdefault(module, set())
                for inc in INCLUDE.findall(text):
                    target = os.path.splitext(inc)[0]
                    if target != module and os.path.exists(os.path.join(root, inc)):
                        deps.add(target)
    return graph


def strongly_connected(graph):
    """Tarjan's algorithm, iterative (the graph has hundreds of modules)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = [0]
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            advanced = False
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter[0]
                    counter[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                    advanced = True
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
    return out


def uq_folder(module):
    parts = module.split("/")
    return "/".join(parts[:2]) if len(parts) > 2 else parts[0]


def folder_graph(graph, folder_of):
    folders = {}
    for module, deps in graph.items():
        for dep in deps:
            a, b = folder_of(module), folder_of(dep)
            if a != b:
                folders.setdefault(a, set()).add(b)
    return folders


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    graph = modules(root)
    cycles = strongly_connected(graph)
    folders = folder_graph(graph, lambda m: m.split("/")[0])
    print(f"{len(graph)} modules; folder dependencies:")
    for folder in sorted(folders):
        print(f"  {folder} -> {', '.join(sorted(folders[folder]))}")
    uq = folder_graph({m: d for m, d in graph.items() if m.startswith("uq/")}, uq_folder)
    print("uq/'s folders:")
    for folder in sorted(uq):
        print(f"  {folder} -> {', '.join(sorted(d for d in uq[folder] if d.startswith('uq')))}")
    folder_cycles = strongly_connected(folders) + strongly_connected(uq)
    for component in folder_cycles:
        print("folder cycle: " + " <-> ".join(component))
    for component in cycles:
        print(f"module cycle ({len(component)}): " + ", ".join(component))
    if not cycles and not folder_cycles:
        print("no include cycle")
    return 1 if cycles or folder_cycles else 0


if __name__ == "__main__":
    sys.exit(main())
