"""wasm-opt -Oz on the browser module, through Binaryen's C API (binaryen >= 110).

    python3 web/wasm_opt.py --features-from RAW.wasm MODULE.wasm

Rewrites MODULE.wasm (wasm-bindgen's output) optimised for size, validated, and keeps the result in a
cache by the input's SHA-256, so an unchanged module is not optimised twice (it takes minutes).

Why a script and not the wasm-opt binary: no registry this project installs from has a native
wasm-opt >= 110 (Debian 12 ships 108, whose table-export bug breaks wasm-bindgen's externref
table at start: binaryen issue 4711, fixed by PR 4736 in 110; the npm package is Binaryen compiled
to JavaScript and takes 15 minutes here). PyPI's icpp-binaryen (pinned by web/setup.sh) bundles
Binaryen's native shared library; this calls it with ctypes, the way wasm-opt's own main does:
read, set the feature set, optimise at optimize level 2 / shrink level 2 (-Oz), validate, write.

Features: exactly those the module was compiled with, read from the `target_features` section of
RAW.wasm (cargo's output; wasm-bindgen drops that section). Enabling all of them (-all) makes
Binaryen emit encodings Chromium refuses ("Invalid import kind 127"); enabling too few makes it
rewrite what it does not understand.
"""

import argparse
import ctypes
import hashlib
import importlib.util
import os
import sys
import tempfile

# target_features names (LLVM's) -> Binaryen's feature functions. LLVM's newer split names map to
# the Binaryen feature that covers them.
FEATURES = {
    "bulk-memory": "BinaryenFeatureBulkMemory",
    "bulk-memory-opt": "BinaryenFeatureBulkMemory",
    "nontrapping-fptoint": "BinaryenFeatureNontrappingFPToInt",
    "sign-ext": "BinaryenFeatureSignExt",
    "mutable-globals": "BinaryenFeatureMutableGlobals",
    "reference-types": "BinaryenFeatureReferenceTypes",
    "call-indirect-overlong": "BinaryenFeatureReferenceTypes",
    "multivalue": "BinaryenFeatureMultivalue",
    "simd128": "BinaryenFeatureSIMD128",
    "extended-const": "BinaryenFeatureExtendedConst",
    "tail-call": "BinaryenFeatureTailCall",
    "exception-handling": "BinaryenFeatureExceptionHandling",
    "atomics": "BinaryenFeatureAtomics",
}


def leb(data, at):
    """An unsigned LEB128 at `at`: (value, next offset)."""
    value, shift = 0, 0
    while True:
        if at >= len(data):
            raise ValueError("a LEB128 number runs past the end of the module")
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        if byte < 0x80:
            return value, at
        shift += 7
        if shift > 63:
            raise ValueError("a LEB128 number is longer than 64 bits")


def sections(data):
    """Each section of a module: (kind, body start, body end)."""
    if data[:8] != b"\0asm\1\0\0\0":
        raise ValueError("not a WebAssembly module (version 1)")
    at = 8
    while at < len(data):
        kind = data[at]
        size, body = leb(data, at + 1)
        if body + size > len(data):
            raise ValueError("a section runs past the end of the module")
        yield kind, body, body + size
        at = body + size


def name(data, at):
    """A length-prefixed name at `at`: (text, next offset)."""
    n, at = leb(data, at)
    return data[at : at + n].decode("utf-8", "replace"), at + n


def target_features(data):
    """The features a module's `target_features` section enables (`+name`), or None without one."""
    for kind, at, _ in sections(data):
        if kind != 0:
            continue
        title, p = name(data, at)
        if title == "target_features":
            count, p = leb(data, p)
            enabled = []
            for _ in range(count):
                prefix = data[p : p + 1]
                feature, p = name(data, p + 1)
                if prefix == b"+":
                    enabled.append(feature)
            return enabled
    return None


def library():
    spec = importlib.util.find_spec("icpp_binaryen")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("web/wasm_opt.py: icpp-binaryen is not installed in this Python: run web/setup.sh")
    folder = os.path.join(spec.submodule_search_locations[0], "lib")
    with open(os.path.join(folder, "version.txt")) as f:
        version = int(f.read().strip())
    if version < 110:
        sys.exit(f"web/wasm_opt.py: Binaryen {version} is too old (its table exports break wasm-bindgen): need >= 110")
    lib = ctypes.CDLL(os.path.join(folder, "libbinaryen.so"))
    # Binaryen 116's C API has no read-with-features (117 added it): read, then set the features
    # before any pass runs, as wasm-opt applies its --enable flags.
    lib.BinaryenModuleRead.restype = ctypes.c_void_p
    lib.BinaryenModuleRead.argtypes = [ctypes.c_char_p, ctypes.c_size_t]
    lib.BinaryenModuleSetFeatures.argtypes = [ctypes.c_void_p, ctypes.c_uint32]
    for f in ["BinaryenModuleOptimize", "BinaryenModuleDispose"]:
        getattr(lib, f).argtypes = [ctypes.c_void_p]
    lib.BinaryenModuleValidate.argtypes = [ctypes.c_void_p]
    lib.BinaryenModuleValidate.restype = ctypes.c_bool

    class Written(ctypes.Structure):
        _fields_ = [("binary", ctypes.c_void_p), ("bytes", ctypes.c_size_t), ("source_map", ctypes.c_char_p)]

    lib.BinaryenModuleAllocateAndWrite.restype = Written
    lib.BinaryenModuleAllocateAndWrite.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    for f in set(FEATURES.values()) | {"BinaryenFeatureMVP"}:
        getattr(lib, f).restype = ctypes.c_uint32
    return lib, version


def optimise(lib, data, features):
    mask = lib.BinaryenFeatureMVP()
    for name in features:
        if name not in FEATURES:
            sys.exit(f"web/wasm_opt.py: the module uses feature {name!r}, which this script does not map to Binaryen's")
        mask |= getattr(lib, FEATURES[name])()
    module = lib.BinaryenModuleRead(data, len(data))
    if not module:
        sys.exit("web/wasm_opt.py: Binaryen could not read the module")
    try:
        lib.BinaryenModuleSetFeatures(module, mask)
        lib.BinaryenSetOptimizeLevel(2)
        lib.BinaryenSetShrinkLevel(2)  # -Oz
        lib.BinaryenSetDebugInfo(False)
        lib.BinaryenModuleOptimize(module)
        if not lib.BinaryenModuleValidate(module):
            sys.exit("web/wasm_opt.py: the optimised module does not validate")
        written = lib.BinaryenModuleAllocateAndWrite(module, None)
        try:
            return ctypes.string_at(written.binary, written.bytes)
        finally:
            ctypes.CDLL(None).free(ctypes.c_void_p(written.binary))
    finally:
        lib.BinaryenModuleDispose(module)


def write_atomic(path, data):
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile(dir=folder, prefix=".wasm-opt-", delete=False) as f:
        f.write(data)
    # A temporary file is private (0600); the module is served to anyone.
    os.chmod(f.name, 0o644)
    os.replace(f.name, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--features-from", required=True, help="cargo's module, with its target_features section")
    parser.add_argument("--cache", default=os.path.join(os.environ.get("EMPOWERNAV_TOOLS", os.path.expanduser("~/.cache/empowernav-tools")), "wasm-opt-cache"))
    parser.add_argument("module", help="wasm-bindgen's module, rewritten in place")
    args = parser.parse_args()
    try:
        with open(args.features_from, "rb") as f:
            features = target_features(f.read())
        with open(args.module, "rb") as f:
            data = f.read()
        target_features(data)  # checks it is a module at all
    except (OSError, ValueError) as e:
        sys.exit(f"web/wasm_opt.py: {e}")
    if features is None:
        sys.exit(f"web/wasm_opt.py: {args.features_from} has no target_features section to take the feature set from")
    lib, version = library()
    key = hashlib.sha256(data + f"\nbinaryen {version} -Oz {','.join(sorted(features))}".encode()).hexdigest()
    # The output beside its own SHA-256: a damaged or edited cache entry is optimised again.
    cached, digest_file = (os.path.join(args.cache, f"{key}.{ext}") for ext in ("wasm", "sha256"))
    for path in (cached, digest_file):
        if os.path.lexists(path) and not os.path.isfile(path) or os.path.islink(path):
            sys.exit(f"web/wasm_opt.py: the cache entry {path} is not a regular file: remove it")
    out = None
    if os.path.isfile(cached) and os.path.isfile(digest_file):
        with open(cached, "rb") as f, open(digest_file) as d:
            out = f.read()
            if hashlib.sha256(out).hexdigest() != d.read().strip():
                out = None
    how = "from the cache"
    if out is None:
        out = optimise(lib, data, features)
        os.makedirs(args.cache, exist_ok=True)
        write_atomic(cached, out)
        write_atomic(digest_file, hashlib.sha256(out).hexdigest().encode())
        how = "optimised"
    write_atomic(args.module, out)
    print(f"wasm-opt -Oz (Binaryen {version}, features {', '.join(features)}): {len(data)} -> {len(out)} bytes, {how}")


if __name__ == "__main__":
    main()
