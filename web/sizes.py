"""Where the browser module's bytes are: code per crate, and the data segments.

    python3 web/sizes.py [MODULE.wasm] [--top N]

MODULE is cargo's output (default: the web-release build under the target folder), which keeps the
`name` section (Cargo.toml's web-release profile strips debug info only; web/build.sh drops the
names from what it ships). Each function body's bytes go to the crate that its name starts with (for
`<A as B>::f`, the crate of A, the type the code is for; generic code counts where it was
instantiated's type lives). Prints a markdown table, largest first.
"""

import argparse
import collections
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wasm_opt import leb, name, sections  # noqa: E402  (one module reader for the web scripts)


def imported_functions(data, at):
    """How many functions the import section brings in (they come first in the index space)."""
    count, at = leb(data, at)
    functions = 0
    for _ in range(count):
        _, at = name(data, at)
        _, at = name(data, at)
        kind = data[at]
        at += 1
        if kind == 0:  # function: a type index
            _, at = leb(data, at)
            functions += 1
        elif kind == 1:  # table: reftype, limits
            at += 1
            flags, at = leb(data, at)
            _, at = leb(data, at)
            if flags & 1:
                _, at = leb(data, at)
        elif kind == 2:  # memory: limits
            flags, at = leb(data, at)
            _, at = leb(data, at)
            if flags & 1:
                _, at = leb(data, at)
        elif kind == 3:  # global: valtype, mutability
            at += 2
        else:
            raise ValueError(f"import kind {kind} is not one this script reads")
    return functions


def function_names(data, at, end):
    names = {}
    while at < end:
        sub = data[at]
        size, body = leb(data, at + 1)
        if sub == 1:
            count, p = leb(data, body)
            for _ in range(count):
                index, p = leb(data, p)
                names[index], p = name(data, p)
        at = body + size
    return names


STD = {"core", "alloc", "std"}


def crates_named(symbol):
    """The crates a mangled symbol names, in order: Rust's legacy mangling (`_ZN4core3ptr..E`, generic
    arguments as `$LT$bevy_ecs..world..World$GT$`) or v0 (`_R...C<len><crate>...`)."""
    if symbol.startswith("_ZN"):
        segments, at = [], 3
        while at < len(symbol) and symbol[at].isdigit():
            m = re.match(r"\d+", symbol[at:])
            n = int(m.group(0))
            at += len(m.group(0))
            segments.append(symbol[at : at + n])
            at += n
        if not segments:
            return []
        first = segments[0]
        crates = [] if first.startswith("_$LT$") else [first]
        # Paths inside generic arguments and impl headers: `<crate>..<module>..`.
        crates += re.findall(r"(?:\$LT\$|\$C\$|\$u20\$|\$RF\$|\$BP\$|\$u5b\$|\$u28\$|_\$LT\$)([A-Za-z_][A-Za-z0-9_]*)\.\.", "::".join(segments))
        return crates
    if symbol.startswith("_R"):
        crates = []
        for m in re.finditer(r"C(?:s[0-9A-Za-z]*_)?(\d+)", symbol):
            n, at = int(m.group(1)), m.end()
            crates.append(symbol[at : at + n])
        return crates
    return []


def crate_of(symbol):
    """Whose code a function is: the first crate its name names that is not the standard library
    (so `core::ptr::drop_in_place<bevy_ecs::World>` counts for bevy_ecs, the type it was made for),
    else the standard library crate, else "(unnamed)"."""
    crates = crates_named(symbol)
    for c in crates:
        if c not in STD:
            return c.replace("_$u7b$$u7b$closure$u7d$$u7d$", "")
    return crates[0] if crates else "(unnamed: wasm-bindgen shims, libc, compiler intrinsics)"


def read(data):
    """The module's function-import count, function names, body sizes, data bytes, other section
    bytes, and code bytes per crate."""
    imports, names, bodies, data_bytes, other = 0, None, [], 0, 0
    for kind, at, end in sections(data):
        if kind == 2:
            imports = imported_functions(data, at)
        elif kind == 10:
            count, p = leb(data, at)
            for _ in range(count):
                size, body = leb(data, p)
                bodies.append(body + size - p)
                p = body + size
        elif kind == 11:
            data_bytes = end - at
        elif kind == 0:
            title, p = name(data, at)
            if title == "name":
                names = function_names(data, p, end)
        else:
            other += end - at
    per_crate = collections.Counter()
    for i, size in enumerate(bodies):
        per_crate[crate_of((names or {}).get(imports + i, ""))] += size
    return imports, names, bodies, data_bytes, other, per_crate


def main():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(os.path.dirname(__file__), "..", "target"))
    default = os.path.join(target, "wasm32-unknown-unknown", "web-release", "empowernav-web.wasm")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("module", nargs="?", default=default)
    parser.add_argument("--top", type=int, default=30, help="rows before the rest is summed (1..=1000, default 30)")
    args = parser.parse_args()
    if not 1 <= args.top <= 1000:
        parser.error(f"--top {args.top} is out of range: allowed 1..=1000")
    try:
        with open(args.module, "rb") as f:
            data = f.read()
        imports, names, bodies, data_bytes, other, per_crate = read(data)
    except (OSError, ValueError, IndexError) as e:
        sys.exit(f"web/sizes.py: {args.module}: {e}")
    if names is None:
        sys.exit(f"web/sizes.py: {args.module} has no name section (build it with web/build.sh --compile-only)")
    code = sum(bodies)
    print(f"{args.module}: {len(data):,} bytes; code {code:,} in {len(bodies):,} functions, data segments {data_bytes:,}, "
          f"other sections {other:,} (custom sections not counted: names and wasm-bindgen's, dropped when shipped)")
    print("| crate | code bytes | share of code |")
    print("|---|---:|---:|")
    ranked = per_crate.most_common()
    for crate, size in ranked[: args.top]:
        print(f"| {crate} | {size:,} | {100 * size / code:.1f} % |")
    rest = ranked[args.top :]
    if rest:
        print(f"| {len(rest)} more crates | {sum(s for _, s in rest):,} | {100 * sum(s for _, s in rest) / code:.1f} % |")
    print(f"| data segments (not code: fonts, weights, tables) | {data_bytes:,} | |")


if __name__ == "__main__":
    main()
