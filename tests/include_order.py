#!/usr/bin/env python3
"""Checks that each part of src/ includes only itself and the parts below it (src/README.md).

    tests/include_order.py [SRC_DIR]   prints every include that points up, across, or nowhere;
                                       exits 1 if there is one
    tests/include_order.py --self-test runs the check on small trees with one wrong include each,
                                       and exits 1 unless it finds exactly that include

An include is resolved as the compiler resolves it (the including file's folder first, then src/
and include/), so "../query/filters.hpp" counts as the query part wherever it is written.
"""
import os
import re
import sys
import tempfile

# From the top. A part may include itself and any part of a greater rank: query and gltf share
# one, so neither includes the other.
RANKS = {"api": 0, "query": 1, "gltf": 1, "scene": 2, "shapes": 3, "core": 4}
# Programs built on the public API, with what else each may include: raypick-render reads glTF
# cameras with the tinygltf the library is built with; the engine adapters (adapters/) use raypick.h alone.
TOOLS = {"render": {"gltf/tinygltf_config.hpp"}, "adapters": set()}
# Folders of src/ that hold no C++.
OTHER = {"python", "cmake"}
SOURCE = (".cpp", ".hpp", ".h", ".c")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.MULTILINE)


def part_of(relative):
    """The folder of src/ a path relative to src/ lies in, or None for a file directly in src/."""
    head = relative.split(os.sep)
    return head[0] if len(head) > 1 else None


def resolve(src, public, including_dir, name, quoted):
    """What an include names: ('src', path relative to src/), ('public', path), or None for a
    system header (angle brackets, found in neither) and ('missing', name) for a quoted one."""
    candidates = ([including_dir] if quoted else []) + [src]
    for base in candidates:
        path = os.path.normpath(os.path.join(base, name))
        if os.path.isfile(path):
            relative = os.path.relpath(path, src)
            if not relative.startswith(".."):
                return ("src", relative)
            return ("public", os.path.relpath(path, public))
    if os.path.isfile(os.path.join(public, name)):
        return ("public", name)
    return ("missing", name) if quoted else None


def check(src):
    """Every wrong include under src/, as 'file: message' lines."""
    src = os.path.abspath(src)
    public = os.path.join(os.path.dirname(src), "include")
    problems = []
    for root, dirs, files in os.walk(src):
        dirs.sort()
        for file in sorted(files):
            if not file.endswith(SOURCE):
                continue
            path = os.path.join(root, file)
            relative = os.path.relpath(path, src)
            part = part_of(relative)
            if part is None:
                problems.append(f"{relative}: lies directly in src/; it belongs in a part's folder")
                continue
            if part in OTHER or (part not in RANKS and part not in TOOLS):
                problems.append(f"{relative}: {part}/ is not one of the parts ({', '.join(RANKS)}) or tools")
                continue
            with open(path, encoding="utf-8") as f:
                text = f.read()
            for match in INCLUDE.finditer(text):
                quoted, name = match.group(1) == '"', match.group(2)
                line = text.count("\n", 0, match.start()) + 1
                where = f"{relative}:{line}: #include {match.group(0).split('include', 1)[1].strip()}"
                found = resolve(src, public, root, name, quoted)
                if found is None or found[0] == "public":
                    continue
                if found[0] == "missing":
                    problems.append(f"{where} names no file")
                    continue
                target = part_of(found[1])
                if part in TOOLS:
                    if found[1] not in TOOLS[part]:
                        problems.append(f"{where}: {part}/ is a program on the public API and may include "
                                        f"only raypick.h and {', '.join(sorted(TOOLS[part]))}")
                    continue
                if target == part:
                    continue
                if target not in RANKS:
                    problems.append(f"{where}: {found[1]} is not in a part")
                elif RANKS[target] < RANKS[part]:
                    problems.append(f"{where}: {part} lies below {target} and may not include it")
                elif RANKS[target] == RANKS[part]:
                    problems.append(f"{where}: {part} and {target} are side by side; neither includes the other")
    return problems


def self_test():
    """Each case adds one wrong include (or file) to a tree that passes; the check must name it."""
    good = {
        "include/raypick/raypick.h": "",
        "src/core/error.hpp": "#include <cstdint>\n",
        "src/core/context.hpp": '#include "core/error.hpp"\n#include <raypick/raypick.h>\n',
        "src/shapes/traversal.hpp": '#include "core/context.hpp"\n',
        "src/scene/scene.hpp": '#include "shapes/traversal.hpp"\n#include "core/error.hpp"\n',
        "src/gltf/loader.hpp": '#include "scene/scene.hpp"\n#include "loader_local.hpp"\n',
        "src/gltf/loader_local.hpp": "",
        "src/query/batch.hpp": '#include "../scene/scene.hpp"\n',
        "src/api/objects.cpp": '#include "gltf/loader.hpp"\n#include "query/batch.hpp"\n',
        "src/render/render.cpp": '#include "gltf/tinygltf_config.hpp"\n#include <raypick/raypick.h>\n',
        "src/gltf/tinygltf_config.hpp": "",
        "src/python/raypick/__init__.py": "",
    }
    wrong = [
        ("src/core/context.hpp", '#include "scene/scene.hpp"\n', "core lies below scene"),
        ("src/shapes/user_geometry.hpp", '#include "../query/filters.hpp"\n', "names no file"),
        ("src/shapes/user_geometry.hpp", '#include "../query/batch.hpp"\n', "shapes lies below query"),
        ("src/scene/commit.cpp", "#include <gltf/loader.hpp>\n", "scene lies below gltf"),
        ("src/gltf/loader.cpp", '#include "query/batch.hpp"\n', "side by side"),
        ("src/query/ray.hpp", '#include "api/objects.cpp"\n', "query lies below api"),
        ("src/core/grid.hpp", '#include "core/missing.hpp"\n', "names no file"),
        ("src/render/render.cpp", '#include "scene/scene.hpp"\n', "may include only raypick.h"),
        ("src/loose.cpp", "", "lies directly in src/"),
        ("src/misc/helper.hpp", "", "misc/ is not one of the parts"),
    ]
    failures = 0
    with tempfile.TemporaryDirectory() as base:
        def write(tree, files):
            for name, text in files.items():
                path = os.path.join(tree, name)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "a", encoding="utf-8") as f:
                    f.write(text)
        tree = os.path.join(base, "good")
        write(tree, good)
        problems = check(os.path.join(tree, "src"))
        if problems:
            failures += 1
            print("FAIL the tree that follows the rule was refused:", *problems, sep="\n  ")
        for index, (name, text, expected) in enumerate(wrong):
            tree = os.path.join(base, f"wrong{index}")
            write(tree, good)
            write(tree, {name: text})
            problems = check(os.path.join(tree, "src"))
            if len(problems) == 1 and expected in problems[0] and name[len("src/"):] in problems[0]:
                print(f"ok   {problems[0]}")
            else:
                failures += 1
                print(f"FAIL {name} += {text.strip()!r}: expected one problem saying {expected!r}, got {problems}")
    return failures


def main():
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(1 if self_test() else 0)
    src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    problems = check(src)
    for problem in problems:
        print(problem)
    print(f"{len(problems)} wrong includes under {os.path.normpath(src)}")
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
