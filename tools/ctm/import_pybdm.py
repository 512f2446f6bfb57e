#!/usr/bin/env python3
"""Converts PyBDM's published CTM datasets (ctm-bN-dM.pkl.gz) to kplan TSV tables.

    import_pybdm.py FILE.pkl.gz... --out DIR
    import_pybdm.py --from-pybdm --out DIR [--print-server-flags]

Each 1-D dataset NAME.pkl.gz becomes DIR/NAME.tsv, which kplan-server and
kplan-ctm read as they are (core/complexity/ctm_table_io.h): '#' comment
lines (the first one is the table's provenance source), then one
"string<TAB>bits" row per normalized string, ordered by length, then
lexicographically, values printed exactly (repr of the double). 2-D datasets
(ctm-b2-d4x4) are skipped with a note: kplan's tables are 1-D.

The dataset format (PyBDM 0.1.0, pybdm/ctmdata/): a gzip-compressed pickle
of a collections.defaultdict keyed by block shape, a 1-tuple (n,) for a 1-D
table, (k, k) for a 2-D one; each value is an OrderedDict or dict mapping the
block's digit string (normalized: symbols first appear in order 0, 1, 2, ...)
to its CTM value in bits, a Python float. Older PyBDM pickles were one flat
dict of string -> value (values sometimes as decimal strings, keys sometimes
written with the first symbol as 1); both are read, every key is
re-normalized by first appearance (so "1", "10" become "0", "01"), and keys
that normalize alike must carry the same value. See docs/published-tables.md.

Pickle runs code named by the file, so the datasets are read with a
restricted unpickler: only collections.OrderedDict, collections.defaultdict
and dict are allowed, and the numpy globals a numpy-written pickle uses for
scalars and arrays (numpy.core.multiarray.scalar, numpy.dtype, ...) are
decoded from their raw bytes with the standard library, so numpy is not
needed. Any other global is refused, naming it, before anything is called.

--from-pybdm finds the installed pybdm package with importlib.util.find_spec
(which does not import or run it) and imports every dataset in its data
folder. --print-server-flags prints only the kplan-server flag that loads
the written tables (summaries then go to stderr), so

    kplan-server $(tools/ctm/import_pybdm.py --from-pybdm --out DIR --print-server-flags)

imports and serves them in one command.

Exit status: 0 every input converted or skipped as 2-D, 1 an input could not
be read or converted (the others are still written), 2 usage error.
"""

import argparse
import collections
import gzip
import hashlib
import importlib.metadata
import importlib.util
import io
import math
import os
import pathlib
import pickle
import re
import struct
import sys

# kplan's limits on a table (core/complexity/normalized_index.h).
MAX_LENGTH = 16
MIN_ALPHABET, MAX_ALPHABET = 2, 9

# Folders of the installed pybdm package that hold the datasets: "ctmdata"
# in the released 0.1.0; "resources" accepted for a layout that renames it.
PYBDM_DATA_DIRS = ("ctmdata", "resources")


class ImportFailure(Exception):
    """An input that cannot be converted; the message says why."""


class RefusedGlobal(ImportFailure):
    pass


# --- numpy objects decoded without numpy --------------------------------------

# dtype kind + item size -> struct format character.
_STRUCT_CODES = {
    ("f", 2): "e", ("f", 4): "f", ("f", 8): "d",
    ("i", 1): "b", ("i", 2): "h", ("i", 4): "i", ("i", 8): "q",
    ("u", 1): "B", ("u", 2): "H", ("u", 4): "I", ("u", 8): "Q",
    ("b", 1): "?",
}
_BYTE_ORDERS = {"<": "<", ">": ">", "=": "=", "|": "<"}


class NumpyDtype:
    """Stands for numpy.dtype: built from its pickled (spec, align, copy)
    arguments and (version, byteorder, subarray, names, fields, elsize, ...)
    state; decodes raw item bytes to Python values."""

    def __init__(self, spec=None, align=False, copy=False, *rest):
        if isinstance(spec, bytes):
            spec = spec.decode("latin-1")
        m = re.fullmatch(r"([<>|=]?)([a-zA-Z])(\d*)", spec if isinstance(spec, str) else "")
        if not m:
            raise ImportFailure(f"unsupported numpy dtype {spec!r}")
        self.byteorder = m.group(1) or "="
        self.kind = m.group(2)
        self.itemsize = int(m.group(3)) if m.group(3) else 0
        if self.kind not in "fiubOUS":
            raise ImportFailure(f"unsupported numpy dtype {spec!r}")
        self.spec = spec

    def __setstate__(self, state):
        if not isinstance(state, tuple) or len(state) < 2:
            raise ImportFailure(f"unexpected numpy dtype state {state!r:.80}")
        if state[1] in _BYTE_ORDERS:
            self.byteorder = state[1]
        if len(state) >= 5 and (state[3] is not None or state[4] is not None):
            raise ImportFailure(
                f"structured numpy dtype ({self.spec!r} with fields) is not a "
                "CTM value")
        if len(state) >= 6 and isinstance(state[5], int) and state[5] > 0:
            self.itemsize = state[5]

    def decode(self, raw):
        """Raw bytes of n items -> list of Python values."""
        if isinstance(raw, str):  # a Python 2 pickle's byte string
            raw = raw.encode("latin-1")
        raw = bytes(raw)
        if self.kind in "US":
            size = self.itemsize
            if size <= 0 or len(raw) % size:
                raise ImportFailure(f"numpy {self.spec!r} data of {len(raw)} bytes")
            items = [raw[i:i + size] for i in range(0, len(raw), size)]
            if self.kind == "S":
                return [it.rstrip(b"\0").decode("ascii") for it in items]
            codec = "utf-32-be" if self.byteorder == ">" else "utf-32-le"
            return [it.decode(codec).rstrip("\0") for it in items]
        code = _STRUCT_CODES.get((self.kind, self.itemsize))
        if code is None:
            raise ImportFailure(f"unsupported numpy dtype {self.spec!r}")
        if len(raw) % self.itemsize:
            raise ImportFailure(
                f"numpy {self.spec!r} data of {len(raw)} bytes is not whole items")
        n = len(raw) // self.itemsize
        return list(struct.unpack(f"{_BYTE_ORDERS[self.byteorder]}{n}{code}", raw))


class NumpyNdarrayType:
    """Stands for the numpy.ndarray class (only passed to _reconstruct)."""


class NumpyArray:
    """An array decoded from its pickled state: shape and flat values."""

    def __init__(self, shape=(0,), values=()):
        self.shape = tuple(shape)
        self.values = list(values)

    def __setstate__(self, state):
        if isinstance(state, tuple) and len(state) == 5:
            _, shape, dtype, _fortran, raw = state
        elif isinstance(state, tuple) and len(state) == 4:
            shape, dtype, _fortran, raw = state
        else:
            raise ImportFailure(f"unexpected numpy array state {state!r:.80}")
        if not isinstance(dtype, NumpyDtype):
            raise ImportFailure("numpy array state without a dtype")
        values = list(raw) if dtype.kind == "O" else dtype.decode(raw)
        _set_array(self, shape, values)


def _set_array(array, shape, values):
    shape = tuple(int(x) for x in shape)
    if math.prod(shape) != len(values):
        raise ImportFailure(
            f"numpy array of shape {shape} has {len(values)} values")
    array.shape, array.values = shape, values


def _numpy_scalar(dtype, raw=None):
    if not isinstance(dtype, NumpyDtype):
        raise ImportFailure("numpy scalar without a dtype")
    if dtype.kind == "O":
        return raw
    values = dtype.decode(raw)
    if len(values) != 1:
        raise ImportFailure(f"numpy scalar of {len(values)} items")
    return values[0]


def _numpy_reconstruct(cls, shape=(0,), typecode=b"b"):
    if cls is not NumpyNdarrayType:
        raise ImportFailure("numpy _reconstruct of something other than ndarray")
    return NumpyArray()


def _numpy_frombuffer(buf, dtype, shape, order="C"):
    if not isinstance(dtype, NumpyDtype) or dtype.kind == "O":
        raise ImportFailure("numpy _frombuffer without a numeric dtype")
    array = NumpyArray()
    _set_array(array, shape, dtype.decode(buf))
    return array


def _codecs_encode(text, encoding="utf-8", errors="strict"):
    # Protocol-2 pickles write bytes as _codecs.encode(str, "latin1").
    if not isinstance(text, str) or encoding not in ("latin1", "latin-1"):
        raise ImportFailure(f"_codecs.encode with {encoding!r} is not allowed")
    return text.encode("latin-1")


_ALLOWED = {
    ("collections", "OrderedDict"): collections.OrderedDict,
    ("collections", "defaultdict"): collections.defaultdict,
    ("builtins", "dict"): dict,
    ("__builtin__", "dict"): dict,
    ("_codecs", "encode"): _codecs_encode,
    ("numpy", "dtype"): NumpyDtype,
    ("numpy", "ndarray"): NumpyNdarrayType,
}
for _core in ("numpy.core", "numpy._core"):
    _ALLOWED[(f"{_core}.multiarray", "scalar")] = _numpy_scalar
    _ALLOWED[(f"{_core}.multiarray", "_reconstruct")] = _numpy_reconstruct
    _ALLOWED[(f"{_core}.numeric", "_frombuffer")] = _numpy_frombuffer


class RestrictedUnpickler(pickle.Unpickler):
    """Resolves only the globals in _ALLOWED; refuses every other one before
    it is imported or called."""

    def find_class(self, module, name):
        found = _ALLOWED.get((module, name))
        if found is None:
            raise RefusedGlobal(
                f"refused pickle global {module}.{name}: a CTM dataset needs only "
                "dict, OrderedDict, defaultdict and numpy scalars/arrays")
        return found

    def persistent_load(self, pid):
        raise ImportFailure("refused pickle persistent id")


# --- reading a dataset ---------------------------------------------------------


def read_pickle(path):
    """The unpickled object of a .pkl.gz (or plain .pkl) file."""
    try:
        data = pathlib.Path(path).read_bytes()
    except OSError as e:
        raise ImportFailure(f"cannot read: {e.strerror or e}") from None
    if data.startswith(b"version https://git-lfs"):
        raise ImportFailure(
            "is a Git LFS pointer, not the dataset (fetch the LFS object or "
            "use the file from the installed pybdm package)")
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, ValueError) as e:
            raise ImportFailure(f"not a valid gzip file: {e}") from None
    try:
        return RestrictedUnpickler(io.BytesIO(data)).load()
    except ImportFailure:
        raise
    except RecursionError:
        raise ImportFailure("pickle nested too deeply") from None
    except Exception as e:  # malformed pickle: UnpicklingError, EOFError, ...
        raise ImportFailure(f"malformed pickle: {type(e).__name__}: {e}") from None


def dataset_name(path):
    base = pathlib.Path(path).name
    for suffix in (".pkl.gz", ".pickle.gz", ".pkl", ".pickle"):
        if base.endswith(suffix):
            return base[: -len(suffix)]
    return base.split(".", 1)[0]


def alphabet_from_name(name):
    """The N of a "-bN-" part, as kplan reads it (AlphabetFromName)."""
    for part in re.split(r"[-_.]", name):
        if re.fullmatch(r"b[2-9]", part):
            return int(part[1])
    return 0


def normalize(s):
    """Maps symbols to 0, 1, 2, ... in order of first appearance."""
    seen = {}
    return "".join(seen.setdefault(c, str(len(seen))) for c in s)


def normalized_count(length, alphabet):
    """Normalized strings of `length` over at most `alphabet` symbols
    (sum of Stirling numbers of the second kind)."""
    row = [1]  # S(0, k)
    for n in range(1, length + 1):
        new = [0] * (n + 1)
        for k in range(1, n + 1):
            new[k] = (row[k - 1] if k - 1 < len(row) else 0) + \
                k * (row[k] if k < len(row) else 0)
        row = new
    return sum(row[1:alphabet + 1])


def as_key(key, where):
    if isinstance(key, bytes):
        key = key.decode("ascii", "replace")
    if isinstance(key, NumpyArray) and len(key.values) == 1:
        key = key.values[0]
    if not isinstance(key, str):
        raise ImportFailure(f"{where}: key {key!r:.40} is not a string")
    if not key or not key.isascii() or not key.isdigit():
        raise ImportFailure(f"{where}: key {key!r:.40} is not a digit string")
    return key


def as_bits(value, key, where):
    if isinstance(value, NumpyArray):
        if len(value.values) != 1:
            raise ImportFailure(
                f"{where}: value of {key!r} is an array of {len(value.values)} items")
        value = value.values[0]
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ImportFailure(
                f"{where}: value {value!r:.40} of {key!r} is not a number") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ImportFailure(
            f"{where}: value of {key!r} is a {type(value).__name__}, not a number")
    value = float(value)
    if not math.isfinite(value) or value < 0:
        raise ImportFailure(
            f"{where}: value {value!r} of {key!r} is not a finite, non-negative "
            "bit count")
    return value


def shape_of(key):
    """A shape key -> tuple of ints, or None if it is not one."""
    if isinstance(key, int) and not isinstance(key, bool):
        return (key,)
    if isinstance(key, tuple) and key and all(
            isinstance(x, int) and not isinstance(x, bool) for x in key):
        return key
    return None


def blocks(obj):
    """[(shape or None, {key: value})] of a dataset object: the shape-keyed
    form (PyBDM 0.1.0) or one flat string-keyed dict (older releases)."""
    if not isinstance(obj, dict):
        raise ImportFailure(
            f"unexpected dataset structure: a {type(obj).__name__}, not a dict")
    if not obj:
        raise ImportFailure("the dataset is empty")
    shapes = [shape_of(k) for k in obj]
    if all(s is not None for s in shapes):
        out = []
        for shape, (key, inner) in zip(shapes, obj.items()):
            if not isinstance(inner, dict):
                raise ImportFailure(
                    f"shape {key!r}: a {type(inner).__name__}, not a dict of strings")
            out.append((shape, inner))
        return out
    if all(isinstance(k, (str, bytes)) for k in obj):
        return [(None, obj)]
    raise ImportFailure(
        "unexpected dataset structure: keys are neither shape tuples nor strings "
        f"(e.g. {next(k for k, s in zip(obj, shapes) if s is None)!r:.40})")


def two_d_note(parts):
    """A reason the dataset is 2-D, or None for a 1-D one."""
    shapes = sorted({s for s, _ in parts if s is not None and len(s) > 1})
    if shapes:
        return "shapes " + ", ".join("x".join(map(str, s)) for s in shapes)
    for shape, inner in parts:
        if shape is None and any("-" in as_str(k) for k in inner):
            return "row-separated keys such as '00-01'"
    return None


def as_str(k):
    return k.decode("ascii", "replace") if isinstance(k, bytes) else str(k)


def convert(parts, name, alphabet):
    """{normalized string: bits} and statistics of a 1-D dataset."""
    rows = {}
    origin = {}
    renormalized = merged = 0
    for shape, inner in parts:
        where = f"shape {shape}" if shape is not None else "flat table"
        for raw_key, raw_value in inner.items():
            key = as_key(raw_key, where)
            if shape is not None and len(key) != shape[0]:
                raise ImportFailure(
                    f"{where}: key {key!r} has length {len(key)}, not {shape[0]}")
            if len(key) > MAX_LENGTH:
                raise ImportFailure(
                    f"{where}: key {key[:20]!r}... is longer than kplan's "
                    f"{MAX_LENGTH} symbols")
            bits = as_bits(raw_value, key, where)
            norm = normalize(key)
            if int(max(norm)) >= alphabet:
                raise ImportFailure(
                    f"{where}: key {key!r} has {int(max(norm)) + 1} distinct "
                    f"symbols; {name} has {alphabet}")
            if norm != key:
                renormalized += 1
            if norm in rows:
                if rows[norm] != bits:
                    raise ImportFailure(
                        f"keys {origin[norm]!r} ({rows[norm]!r}) and {key!r} "
                        f"({bits!r}) normalize to {norm!r} with different values")
                merged += 1
                continue
            rows[norm] = bits
            origin[norm] = key
    if not rows:
        raise ImportFailure("the dataset has no strings")
    per_length = collections.Counter(len(k) for k in rows)
    longest = max(per_length)
    missing = [n for n in range(1, longest + 1) if n not in per_length]
    if missing:
        raise ImportFailure(
            f"no string of length {missing[0]}; kplan needs values for every "
            f"length 1..{longest}")
    return rows, per_length, renormalized, merged


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def render(name, alphabet, rows, per_length, renormalized, merged, source_file,
           pybdm_version):
    longest = max(per_length)
    version = f"pybdm {pybdm_version}, " if pybdm_version else ""
    lines = [
        f"# PyBDM published CTM dataset {name} ({version}file "
        f"{pathlib.Path(source_file).name}, sha256 {sha256(source_file)}), "
        "converted by tools/ctm/import_pybdm.py",
        f"# {name}: CTM values (bits) of normalized strings, alphabet "
        f"{alphabet}, lengths 1..{longest}, {len(rows)} rows",
        f"# keys re-normalized by first appearance: {renormalized}; keys "
        f"merged with an equal-valued twin: {merged}",
        "# strings absent here get the largest value of their length plus "
        "one bit (the published convention)",
    ]
    body = [f"{k}\t{rows[k]!r}" for k in sorted(rows, key=lambda k: (len(k), k))]
    return "\n".join(lines + body) + "\n"


def write_atomically(path, text):
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w", encoding="ascii", newline="\n") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        try:
            tmp.unlink()
        except OSError:
            pass
        raise ImportFailure(f"cannot write {path}: {e.strerror or e}") from None


def import_one(path, out_dir, pybdm_version, log):
    """Converts one dataset; returns the written path, or None if skipped."""
    name = dataset_name(path)
    alphabet = alphabet_from_name(name)
    if not alphabet:
        raise ImportFailure(
            f"cannot tell the alphabet: the name {name!r} has no -bN- part "
            f"(N in {MIN_ALPHABET}..{MAX_ALPHABET}), e.g. ctm-b5-d12")
    parts = blocks(read_pickle(path))
    note = two_d_note(parts)
    if note:
        log(f"{name}: skipped, a 2-D dataset ({note}); kplan's tables are 1-D")
        return None
    rows, per_length, renormalized, merged = convert(parts, name, alphabet)
    text = render(name, alphabet, rows, per_length, renormalized, merged, path,
                  pybdm_version)
    out = out_dir / f"{name}.tsv"
    write_atomically(out, text)
    counts = " ".join(
        f"{n}:{per_length[n]}/{normalized_count(n, alphabet)}"
        for n in sorted(per_length))
    extra = ""
    if renormalized or merged:
        extra = f"; {renormalized} keys re-normalized, {merged} merged"
    log(f"{name}: {len(rows)} rows, alphabet {alphabet}, lengths "
        f"1..{max(per_length)} (present/classes per length {counts}){extra} -> {out}")
    return out


def pybdm_datasets():
    """(dataset paths, version) of the installed pybdm, without importing it."""
    try:
        spec = importlib.util.find_spec("pybdm")
    except (ImportError, ValueError):
        spec = None
    if spec is None or not spec.submodule_search_locations:
        raise ImportFailure(
            f"PyBDM is not installed for {sys.executable} (pip install pybdm), "
            "or pass the dataset files: import_pybdm.py FILE.pkl.gz... --out DIR")
    version = ""
    try:
        version = importlib.metadata.version("pybdm")
    except Exception:  # no distribution metadata (e.g. a source checkout)
        pass
    found = []
    for root in spec.submodule_search_locations:
        for sub in PYBDM_DATA_DIRS:
            folder = pathlib.Path(root) / sub
            if folder.is_dir():
                found += sorted(p for p in folder.iterdir()
                                if p.name.startswith("ctm-") and p.name.endswith(".pkl.gz"))
    if not found:
        where = ", ".join(str(pathlib.Path(r) / s) for r in spec.submodule_search_locations
                          for s in PYBDM_DATA_DIRS)
        raise ImportFailure(
            f"the installed pybdm has no ctm-*.pkl.gz datasets (looked in {where})")
    return found, version


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="import_pybdm.py",
        description="Converts PyBDM's published CTM datasets (ctm-bN-dM.pkl.gz) "
                    "to kplan TSV tables OUT/ctm-bN-dM.tsv; 2-D datasets are skipped.",
        epilog="Exit status: 0 done, 1 an input could not be converted, 2 usage error.")
    parser.add_argument("inputs", nargs="*", metavar="FILE.pkl.gz",
                        help="PyBDM dataset files")
    parser.add_argument("--from-pybdm", action="store_true",
                        help="import every dataset of the installed pybdm package "
                             "(found without importing it)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for the .tsv tables (created if missing)")
    parser.add_argument("--print-server-flags", action="store_true",
                        help="print only the kplan-server flag loading the written "
                             "tables (--ctm_tables=...); summaries go to stderr")
    args = parser.parse_args(argv)
    if not args.inputs and not args.from_pybdm:
        parser.error("give dataset files or --from-pybdm")

    log_stream = sys.stderr if args.print_server_flags else sys.stdout

    def log(message):
        print(message, file=log_stream, flush=True)

    def fail(message):
        print(f"import_pybdm.py: {message}", file=sys.stderr, flush=True)

    out_dir = pathlib.Path(args.out)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        fail(f"cannot create {out_dir}: {e.strerror or e}")
        return 1
    if args.print_server_flags and re.search(r"[,\s]", str(out_dir.resolve())):
        fail(f"--print-server-flags: {out_dir.resolve()} holds a comma or space, "
             "which the flag list cannot carry")
        return 1

    status = 0
    inputs = [(p, "") for p in args.inputs]
    if args.from_pybdm:
        try:
            found, version = pybdm_datasets()
        except ImportFailure as e:
            fail(str(e))
            return 1
        inputs += [(str(p), version) for p in found]

    written = []
    for path, version in inputs:
        try:
            out = import_one(path, out_dir, version, log)
        except ImportFailure as e:
            fail(f"{path}: {e}")
            status = 1
            continue
        if out is not None:
            written.append(out)
    if args.print_server_flags and written:
        print("--ctm_tables=" + ",".join(str(p.resolve()) for p in written), flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
