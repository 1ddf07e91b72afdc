#!/usr/bin/python3
"""Checks the layout rules of docs/design.md against the tree itself:
- the module table's "links" column names exactly the d3p libraries each
  module's CMakeLists.txt links (d3p_add_module ... DEPS d3p::x);
- no shipped source (the module folders and apps/) includes a file under tests/,
  and no module's CMakeLists.txt links a tests/ library.
Exits 1 naming each difference."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
errors = []

cmake_deps = {}
for cm in sorted(root.glob("*/CMakeLists.txt")):
    text = cm.read_text()
    for m in re.finditer(r"d3p_add_module\((\w+)(.*?)\)\s*$", text, re.S | re.M):
        name, body = m.group(1), m.group(2)
        deps = set(re.findall(r"d3p::(\w+)", body.split("DEPS", 1)[1] if "DEPS" in body else ""))
        cmake_deps[name] = (cm.parent.name, deps)
        for lib in ("d3p_test_support", "d3p_test_body"):
            if lib in body:
                errors.append(f"{cm}: module {name} links the test library {lib}")

design = (root / "docs/design.md").read_text()
table = {}
for line in design.splitlines():
    m = re.match(r"\|\s*`(\w+)/`\s*\|\s*`d3p::(\w+)`\s*\|[^|]*\|\s*([^|]*)\|", line)
    if m:
        folder, name, links = m.groups()
        names = set() if links.strip() in ("—", "-", "") else {x.strip() for x in links.split(",")}
        table[name] = (folder, names)

for name, (folder, deps) in cmake_deps.items():
    if name not in table:
        errors.append(f"docs/design.md: the module table has no row for d3p::{name} ({folder}/)")
        continue
    if table[name][1] != deps:
        errors.append(f"docs/design.md: d3p::{name} links {sorted(table[name][1])} in the table, "
                      f"{sorted(deps)} in {folder}/CMakeLists.txt")
for name in table:
    if name not in cmake_deps:
        errors.append(f"docs/design.md: the module table lists d3p::{name}, which no CMakeLists.txt defines")

shipped = [folder for folder, _ in cmake_deps.values()] + ["apps", "bench"]
for folder in shipped:
    for src in sorted((root / folder).rglob("*")):
        if src.suffix in (".h", ".cc") and re.search(r'#include\s+"tests/', src.read_text()):
            errors.append(f"{src.relative_to(root)}: shipped code includes a file under tests/")
for folder in ("apps", "bench"):
    text = (root / folder / "CMakeLists.txt").read_text()
    for lib in ("d3p_test_support", "d3p_test_body"):
        if lib in text:
            errors.append(f"{folder}/CMakeLists.txt links the test library {lib}")

for e in errors:
    print(e)
print(f"{len(cmake_deps)} modules checked, {len(errors)} differences")
sys.exit(1 if errors else 0)
