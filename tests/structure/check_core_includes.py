#!/usr/bin/env python3
"""Checks core/'s folder DAG against the #include lines of its files.

The DAG comes from core/CMakeLists.txt (KPLAN_CORE_DAG), passed as
FOLDER:DEP,DEP arguments. Fails (exit 1, one line per finding) when:
  * a file in core/<folder>/ includes core/<other>/ and <other> is not one
    of <folder>'s dependencies (the target would link without it only by
    accident of what its dependencies link);
  * a core file includes gRPC, protobuf or the layers above core (server/,
    client/, proto/, tools/, generated kplan/ stubs);
  * the DAG has a cycle, names an unknown folder, or a folder of core/
    holding sources is missing from it.
--self-test checks on a small tree made on the spot that each of these
findings is reported, and that a clean tree passes.
"""

import argparse
import pathlib
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCE_SUFFIXES = {".h", ".hpp", ".cc", ".cpp", ".inc"}
# Includes that would pull a layer above core, or gRPC / protobuf, into it.
FORBIDDEN_PREFIXES = ("server/", "client/", "proto/", "tools/", "tests/",
                      "bench/", "kplan/", "grpc", "google/protobuf")


def parse_dag(entries):
    dag = {}
    for entry in entries:
        folder, _, deps = entry.partition(":")
        dag[folder] = [d for d in deps.split(",") if d]
    return dag


def dag_problems(dag):
    problems = []
    for folder, deps in dag.items():
        for dep in deps:
            if dep not in dag:
                problems.append(f"DAG: {folder} depends on unknown folder {dep}")
    # Depth-first search for a cycle.
    state = {}

    def visit(folder, path):
        if state.get(folder) == "done":
            return
        if state.get(folder) == "open":
            cycle = path[path.index(folder):] + [folder]
            problems.append("DAG: cycle " + " -> ".join(cycle))
            return
        state[folder] = "open"
        for dep in dag.get(folder, []):
            visit(dep, path + [folder])
        state[folder] = "done"

    for folder in dag:
        visit(folder, [])
    return problems


def check(core, dag):
    problems = dag_problems(dag)
    for sub in sorted(p for p in core.iterdir() if p.is_dir()):
        files = sorted(f for f in sub.rglob("*") if f.suffix in SOURCE_SUFFIXES)
        if files and sub.name not in dag:
            problems.append(f"core/{sub.name}/ holds sources but is not in "
                            "KPLAN_CORE_DAG (core/CMakeLists.txt)")
            continue
        allowed = {sub.name, *dag.get(sub.name, [])}
        for f in files:
            rel = f.relative_to(core.parent)
            for number, line in enumerate(f.read_text().splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                path = m.group(2)
                if path.startswith("core/"):
                    target = path.split("/")[1]
                    if target not in allowed:
                        problems.append(
                            f"{rel}:{number}: includes {path}, but core/"
                            f"{sub.name} does not depend on core/{target} "
                            f"(it depends on: "
                            f"{', '.join(dag.get(sub.name, [])) or 'nothing'})")
                elif path.startswith(FORBIDDEN_PREFIXES):
                    problems.append(f"{rel}:{number}: includes {path}; core/ "
                                    "knows no gRPC, protobuf or layer above it")
    return problems


def self_test():
    with tempfile.TemporaryDirectory() as tmp:
        core = pathlib.Path(tmp) / "core"
        for folder, text in {
                "util": '#include "core/util/a.h"\n',
                "low": '#include "core/util/a.h"\n',
                "high": '#include "core/low/b.h"\n#include "core/util/a.h"\n',
        }.items():
            (core / folder).mkdir(parents=True)
            (core / folder / "x.cc").write_text(text)
        good = {"util": [], "low": ["util"], "high": ["low", "util"]}
        assert check(core, good) == [], check(core, good)
        # An include of a folder not depended on.
        missing = dict(good, high=["low"])
        found = check(core, missing)
        assert len(found) == 1 and "does not depend on core/util" in found[0], found
        # A cycle.
        found = check(core, dict(good, util=["high"]))
        assert any("cycle" in p for p in found), found
        # An unknown dependency, an undeclared folder.
        found = check(core, dict(good, low=["util", "nowhere"]))
        assert any("unknown folder nowhere" in p for p in found), found
        found = check(core, {k: v for k, v in good.items() if k != "high"})
        assert any("core/high/ holds sources" in p for p in found), found
        # A layer above core.
        (core / "util" / "y.h").write_text('#include "server/state.h"\n')
        found = check(core, good)
        assert len(found) == 1 and "server/state.h" in found[0], found
        (core / "util" / "y.h").write_text("#include <grpcpp/grpcpp.h>\n")
        assert len(check(core, good)) == 1
    print("self-test: every kind of finding is reported")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--core", type=pathlib.Path)
    parser.add_argument("--self-test", action="store_true")
    parser.add_argument("dag", nargs="*", help="FOLDER:DEP,DEP,...")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    if args.core is None or not args.dag:
        parser.error("give --core DIR and the DAG")
    dag = parse_dag(args.dag)
    problems = check(args.core, dag)
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"{len(dag)} core folders: every include follows the DAG")
    return 0


if __name__ == "__main__":
    sys.exit(main())
