#!/usr/bin/env python3
"""Tests of tools/ctm/import_pybdm.py on small datasets written here in
PyBDM's structure (docs/published-tables.md), loaded back with kplan-ctm.

Usage: test_import_pybdm.py IMPORTER KPLAN_CTM [unittest args]

The numpy-written variants are produced without numpy: stand-in modules
named numpy, numpy.core.multiarray, ... are put in sys.modules while
pickling, so the pickles name the same globals (numpy.dtype,
numpy.core.multiarray.scalar, ...) with the same arguments as numpy's."""

import collections
import contextlib
import gzip
import os
import pathlib
import pickle
import struct
import subprocess
import sys
import tempfile
import types
import unittest

IMPORTER = pathlib.Path(sys.argv.pop(1)).resolve()
KPLAN_CTM = pathlib.Path(sys.argv.pop(1)).resolve()


def write_pkl_gz(path, obj, protocol=4):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(gzip.compress(pickle.dumps(obj, protocol=protocol)))
    return path


def published(rows, factory=collections.OrderedDict):
    """PyBDM 0.1.0's layout: defaultdict(factory) keyed by (length,)."""
    table = collections.defaultdict(factory)
    for key, value in rows.items():
        table[(len(key),)][key] = value
    return table


def read_tsv(path):
    comments, rows = [], []
    for line in pathlib.Path(path).read_text().splitlines():
        if line.startswith("#"):
            comments.append(line)
        else:
            key, value = line.split("\t")
            rows.append((key, value))
    return comments, rows


def ctm_info(path):
    """kplan-ctm info FILE as {field: value} plus the per-length lines."""
    r = subprocess.run([str(KPLAN_CTM), "info", str(path)], capture_output=True,
                       text=True, timeout=120)
    if r.returncode != 0:
        raise AssertionError(f"kplan-ctm info {path} failed: {r.stderr}")
    fields, lengths = {}, {}
    for line in r.stdout.splitlines():
        parts = line.split()
        if parts and parts[0].isdigit():
            lengths[int(parts[0])] = (int(parts[1]), int(parts[2]))  # classes, present
        elif parts and parts[0] != "length":
            fields[parts[0]] = line[len(parts[0]):].strip()
    return fields, lengths


# --- stand-ins for numpy's pickled globals ------------------------------------


@contextlib.contextmanager
def fake_numpy(core="numpy.core"):
    """Yields (float_scalar, array, frombuffer_array) constructors whose
    instances pickle as numpy's do."""
    names = ["numpy", core, f"{core}.multiarray", f"{core}.numeric"]
    saved = {n: sys.modules.get(n) for n in names}
    mods = {n: types.ModuleType(n) for n in names}

    class dtype:
        def __init__(self, spec, byteorder="<"):
            self.spec, self.byteorder = spec, byteorder

        def __reduce__(self):
            return (dtype, (self.spec, False, True),
                    (3, self.byteorder, None, None, None, -1, -1, 0))

    class ndarray:
        def __init__(self, raw, spec="f8", byteorder="<", shape=(1,)):
            self.raw, self.spec, self.byteorder, self.shape = raw, spec, byteorder, shape

        def __reduce__(self):
            return (_reconstruct, (ndarray, (0,), b"b"),
                    (1, self.shape, dtype(self.spec, self.byteorder), False, self.raw))

    def scalar(dt, raw):
        raise AssertionError("not called when pickling")

    def _reconstruct(cls, shape, typecode):
        raise AssertionError("not called when pickling")

    def _frombuffer(buf, dt, shape, order):
        raise AssertionError("not called when pickling")

    for obj, mod in ((dtype, "numpy"), (ndarray, "numpy"),
                     (scalar, f"{core}.multiarray"),
                     (_reconstruct, f"{core}.multiarray"),
                     (_frombuffer, f"{core}.numeric")):
        obj.__module__ = mod
        obj.__qualname__ = obj.__name__
        setattr(mods[mod], obj.__name__, obj)

    class Scalar:
        def __init__(self, raw, spec, byteorder="<"):
            self.raw, self.spec, self.byteorder = raw, spec, byteorder

        def __reduce__(self):
            return (scalar, (dtype(self.spec, self.byteorder), self.raw))

    class FromBuffer:
        def __init__(self, raw, spec="f8"):
            self.raw, self.spec = raw, spec

        def __reduce__(self):
            return (_frombuffer, (self.raw, dtype(self.spec), (1,), "C"))

    def float_scalar(value, spec="f8", byteorder="<"):
        code = {"f8": "d", "f4": "f", "f2": "e", "i8": "q", "i4": "i"}[spec]
        return Scalar(struct.pack(("<" if byteorder == "<" else ">") + code, value),
                      spec, byteorder)

    def array(values, spec="f8", byteorder="<"):
        raw = struct.pack(("<" if byteorder == "<" else ">") + f"{len(values)}d", *values)
        return ndarray(raw, spec, byteorder, (len(values),))

    def frombuffer(value):
        return FromBuffer(struct.pack("<d", value))

    sys.modules.update(mods)
    try:
        yield float_scalar, array, frombuffer
    finally:
        for n, m in saved.items():
            if m is None:
                sys.modules.pop(n, None)
            else:
                sys.modules[n] = m


# Length 1..3, two symbols: the 7 normalized strings, values as PyBDM has
# them (binary CTM from the published table) and one needing all 17 digits.
B2_ROWS = {
    "0": 2.5142767361233522,
    "00": 3.3274392037713696, "01": 3.3274392037713696,
    "000": 5.396192979238844, "001": 5.445775723159447,
    "010": 5.505382835204287, "011": 0.1 + 0.2,
}


class ImporterTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = pathlib.Path(self._tmp.name)
        self.out = self.tmp / "out"

    def tearDown(self):
        self._tmp.cleanup()

    def run_importer(self, *args, python=(sys.executable,), env=None):
        return subprocess.run([*python, str(IMPORTER), *map(str, args)],
                              capture_output=True, text=True, timeout=300,
                              env=env, cwd=self.tmp)

    def import_ok(self, *args):
        r = self.run_importer(*args)
        self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def assert_fails(self, path, *messages):
        r = self.run_importer(path, "--out", self.out)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        for m in messages:
            self.assertIn(m, r.stderr)
        return r

    def assert_rows(self, tsv, expected):
        _, rows = read_tsv(tsv)
        self.assertEqual([k for k, _ in rows],
                         sorted(expected, key=lambda k: (len(k), k)))
        for key, text in rows:
            self.assertEqual(text, repr(expected[key]), key)
            self.assertEqual(float(text), expected[key], key)

    # --- the published structure -------------------------------------------

    def test_published_structure_converts_exactly(self):
        src = write_pkl_gz(self.tmp / "ctm-b2-d3.pkl.gz", published(B2_ROWS))
        r = self.import_ok(src, "--out", self.out)
        tsv = self.out / "ctm-b2-d3.tsv"
        self.assert_rows(tsv, B2_ROWS)
        comments, _ = read_tsv(tsv)
        self.assertTrue(comments[0].startswith(
            "# PyBDM published CTM dataset ctm-b2-d3 (file ctm-b2-d3.pkl.gz, sha256 "))
        self.assertIn("ctm-b2-d3: 7 rows, alphabet 2, lengths 1..3", r.stdout)
        self.assertIn("1:1/1 2:2/2 3:4/4", r.stdout)
        self.assertEqual(len(r.stdout.splitlines()), 1)

        fields, lengths = ctm_info(tsv)
        self.assertEqual(fields["table"], "ctm-b2-d3")
        self.assertEqual(fields["alphabet"], "2")
        self.assertEqual(fields["lengths"], "1..3")
        self.assertEqual(fields["rows"], "7")
        self.assertEqual(fields["method"], "published")
        self.assertTrue(fields["source"].startswith("PyBDM published CTM dataset ctm-b2-d3"))
        self.assertEqual(lengths, {1: (1, 1), 2: (2, 2), 3: (4, 4)})

        # kplan's own TSV writer (%.17g) reads back the same doubles.
        again = self.tmp / "again.tsv"
        c = subprocess.run([str(KPLAN_CTM), "convert", str(tsv), str(again)],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(c.returncode, 0, c.stderr)
        _, rows = read_tsv(again)
        self.assertEqual({k: float(v) for k, v in rows}, B2_ROWS)

    def test_dict_inner_tables_with_absent_strings(self):
        # As ctm-b4-d12: defaultdict(dict), some normalized strings absent.
        rows = {"0": 3.5473880692782096, "00": 5.41410123452471,
                "01": 5.414104019730151, "000": 8.32451347493809,
                "001": 8.40956010960373, "012": 9.25}
        src = write_pkl_gz(self.tmp / "ctm-b4-d3.pkl.gz", published(rows, dict))
        r = self.import_ok(src, "--out", self.out)
        self.assertIn("3:3/5", r.stdout)
        tsv = self.out / "ctm-b4-d3.tsv"
        self.assert_rows(tsv, rows)
        fields, lengths = ctm_info(tsv)
        self.assertEqual(fields["alphabet"], "4")
        self.assertEqual(fields["rows"], "6")
        self.assertEqual(lengths[3], (5, 3))

    def test_numpy_scalars_and_arrays_decode_without_numpy(self):
        for core in ("numpy.core", "numpy._core"):
            for protocol in (2, 4, 5):
                with self.subTest(core=core, protocol=protocol):
                    with fake_numpy(core) as (scalar, array, frombuffer):
                        table = collections.defaultdict(collections.OrderedDict)
                        table[(1,)]["0"] = scalar(B2_ROWS["0"])
                        table[(2,)]["00"] = scalar(B2_ROWS["00"], byteorder=">")
                        table[(2,)]["01"] = array([B2_ROWS["01"]])
                        table[(3,)]["000"] = frombuffer(B2_ROWS["000"])
                        table[(3,)]["001"] = scalar(2.5, "f4")
                        table[(3,)]["010"] = scalar(7, "i8")
                        table[(3,)]["011"] = B2_ROWS["011"]
                        data = pickle.dumps(table, protocol=protocol)
                    self.assertIn(f"{core}.multiarray".encode(), data)
                    self.assertIn(b"scalar", data)
                    name = f"ctm-b2-d3-{core.replace('.', '')}-p{protocol}"
                    src = self.tmp / f"{name}.pkl.gz"
                    src.write_bytes(gzip.compress(data))
                    self.import_ok(src, "--out", self.out)
                    expected = dict(B2_ROWS, **{"001": 2.5, "010": 7.0})
                    self.assert_rows(self.out / f"{name}.tsv", expected)
        fields, _ = ctm_info(self.out / "ctm-b2-d3-numpycore-p2.tsv")
        self.assertEqual((fields["alphabet"], fields["rows"]), ("2", "7"))

    def test_older_flat_tables_are_normalized_and_merged(self):
        # Older PyBDM pickles: one flat dict, keys written with either first
        # symbol (complements such as "1"/"0" twice), values as strings.
        flat = {}
        for key, value in B2_ROWS.items():
            flipped = key.translate(str.maketrans("01", "10"))
            flat[flipped] = repr(value)
            flat[key] = value
        src = self.tmp / "flat" / "ctm-b2-d3.pkl"
        src.parent.mkdir()
        src.write_bytes(pickle.dumps(flat, protocol=2))
        r = self.import_ok(src, "--out", self.out)
        self.assertIn("7 keys re-normalized, 7 merged", r.stdout)
        self.assert_rows(self.out / "ctm-b2-d3.tsv", B2_ROWS)

        # Keys over 1, 2 (stored 1-based) normalize too.
        src = write_pkl_gz(self.tmp / "one" / "ctm-b2-d2.pkl.gz",
                           {(1,): {"1": 1.5}, (2,): {"11": 2.5, "12": 3.5}})
        self.import_ok(src, "--out", self.out)
        self.assert_rows(self.out / "ctm-b2-d2.tsv", {"0": 1.5, "00": 2.5, "01": 3.5})

    def test_two_dimensional_tables_are_skipped(self):
        two_d = collections.defaultdict(collections.OrderedDict)
        two_d[(1, 1)]["0"] = 2.4
        two_d[(2, 2)]["0110"] = 6.9
        src_2d = write_pkl_gz(self.tmp / "ctm-b2-d2x2.pkl.gz", two_d)
        src_1d = write_pkl_gz(self.tmp / "ctm-b2-d3.pkl.gz", published(B2_ROWS))
        r = self.import_ok(src_2d, src_1d, "--out", self.out)
        lines = r.stdout.splitlines()
        self.assertEqual(len(lines), 2)
        self.assertIn("ctm-b2-d2x2: skipped, a 2-D dataset (shapes 1x1, 2x2)", lines[0])
        self.assertFalse((self.out / "ctm-b2-d2x2.tsv").exists())
        self.assertTrue((self.out / "ctm-b2-d3.tsv").exists())

    # --- what is refused ----------------------------------------------------

    def test_forbidden_globals_are_refused_unexecuted(self):
        marker = self.tmp / "executed"
        # Protocol 0, by hand: os.system("touch MARKER").
        evil = f"cos\nsystem\n(S'touch {marker}'\ntR.".encode()
        src = self.tmp / "evil" / "ctm-b2-d12.pkl.gz"
        src.parent.mkdir()
        src.write_bytes(gzip.compress(evil))
        self.assert_fails(src, "refused pickle global os.system")
        self.assertFalse(marker.exists())

        class Call:
            def __init__(self, fn, *args):
                self.fn, self.args = fn, args

            def __reduce__(self):
                return (self.fn, self.args)

        # Inside a well-formed table, as a value and as the default factory.
        for fn, args, named in ((eval, (f"open({str(marker)!r}, 'w')",), "builtins.eval"),
                                (getattr, ("text", "upper"), "builtins.getattr"),
                                (subprocess.call, (["touch", str(marker)],),
                                 "subprocess.call")):
            with self.subTest(named=named):
                table = published(B2_ROWS)
                table[(3,)]["011"] = Call(fn, *args)
                src = write_pkl_gz(self.tmp / named / "ctm-b2-d3.pkl.gz", table)
                self.assert_fails(src, f"refused pickle global {named}")
                self.assertFalse(marker.exists())
        with fake_numpy() as _:
            np_load = types.FunctionType((lambda: None).__code__, {}, "load")
            np_load.__module__, np_load.__qualname__ = "numpy", "load"
            sys.modules["numpy"].load = np_load
            table = published(B2_ROWS)
            table[(1,)]["0"] = Call(np_load, str(marker))
            data = pickle.dumps(table, protocol=4)
        src = self.tmp / "npload" / "ctm-b2-d3.pkl.gz"
        src.parent.mkdir()
        src.write_bytes(gzip.compress(data))
        self.assert_fails(src, "refused pickle global numpy.load")
        self.assertFalse((self.out / "ctm-b2-d3.tsv").exists())

    def test_bad_inputs_fail_with_a_message(self):
        bad = self.tmp / "bad"
        bad.mkdir()
        (bad / "ctm-b2-d3.pkl.gz").write_bytes(b"\x1f\x8b\x08garbage")
        self.assert_fails(bad / "ctm-b2-d3.pkl.gz", "not a valid gzip file")
        (bad / "ctm-b2-d4.pkl.gz").write_bytes(gzip.compress(b"plain text\n"))
        self.assert_fails(bad / "ctm-b2-d4.pkl.gz", "malformed pickle")
        (bad / "ctm-b5-d12.pkl.gz").write_text(
            "version https://git-lfs.github.com/spec/v1\noid sha256:00\nsize 1\n")
        self.assert_fails(bad / "ctm-b5-d12.pkl.gz", "Git LFS pointer")
        self.assert_fails(bad / "ctm-b2-d9.pkl.gz", "cannot read")

        cases = [
            ("ctm-b2-d5", {(1,): {"0": 1.0}, (3,): {"000": 2.0}},
             "no string of length 2"),
            ("ctm-b2-d6", {(1,): {"0": 1.0}, (2,): {"0a": 2.0}},
             "key '0a' is not a digit string"),
            ("ctm-b2-d7", {(1,): {"0": 1.0}, (2,): {"000": 2.0}},
             "key '000' has length 3, not 2"),
            ("ctm-b2-d8", {(1,): {"0": 1.0}, (2,): {"00": 1.0}, (3,): {"012": 2.0}},
             "key '012' has 3 distinct symbols; ctm-b2-d8 has 2"),
            ("ctm-b3-d2", {(1,): {"0": 1.0, "1": 1.5}, (2,): {"00": 2.0}},
             "normalize to '0' with different values"),
            ("ctm-b3-d3", {(1,): {"0": float("nan")}}, "not a finite"),
            ("ctm-b3-d4", {(1,): {"0": [1.0]}}, "is a list, not a number"),
            ("ctm-b3-d5", [1, 2, 3], "a list, not a dict"),
            ("pybdm-table", {(1,): {"0": 1.0}}, "has no -bN- part"),
        ]
        for name, obj, message in cases:
            with self.subTest(name=name):
                self.assert_fails(write_pkl_gz(bad / f"{name}.pkl.gz", obj), message)
                self.assertFalse((self.out / f"{name}.tsv").exists())

        # A bad input does not stop the good ones.
        good = write_pkl_gz(self.tmp / "ctm-b2-d3.pkl.gz", published(B2_ROWS))
        r = self.run_importer(bad / "ctm-b2-d9.pkl.gz", good, "--out", self.out)
        self.assertEqual(r.returncode, 1)
        self.assert_rows(self.out / "ctm-b2-d3.tsv", B2_ROWS)

    def test_usage_errors_exit_2(self):
        for args in ((), ("--out", self.out), ("x.pkl.gz",), ("--bogus", "--out", self.out)):
            with self.subTest(args=args):
                r = self.run_importer(*args)
                self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                self.assertIn("usage:", r.stderr)

    # --- --from-pybdm ---------------------------------------------------------

    def make_pybdm(self):
        site = self.tmp / "site"
        pkg = site / "pybdm"
        (pkg / "ctmdata").mkdir(parents=True)
        marker = self.tmp / "pybdm-imported"
        (pkg / "__init__.py").write_text(
            f"open({str(marker)!r}, 'w').close()\nraise SystemExit('imported')\n")
        write_pkl_gz(pkg / "ctmdata" / "ctm-b2-d3.pkl.gz", published(B2_ROWS))
        four = {k: v + 1 for k, v in B2_ROWS.items()}
        write_pkl_gz(pkg / "ctmdata" / "ctm-b4-d3.pkl.gz", published(four, dict))
        two_d = collections.defaultdict(collections.OrderedDict)
        two_d[(1, 1)]["0"] = 2.4
        write_pkl_gz(pkg / "ctmdata" / "ctm-b2-d4x4.pkl.gz", two_d)
        return site, marker, four

    def test_from_pybdm_imports_every_1d_table_without_importing_pybdm(self):
        site, marker, four = self.make_pybdm()
        env = dict(os.environ, PYTHONPATH=str(site))
        r = self.run_importer("--from-pybdm", "--out", self.out,
                              "--print-server-flags", env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(marker.exists(), "pybdm/__init__.py was run")
        b2, b4 = (self.out / "ctm-b2-d3.tsv").resolve(), (self.out / "ctm-b4-d3.tsv").resolve()
        self.assertEqual(r.stdout, f"--ctm_tables={b2},{b4}\n")
        self.assertIn("ctm-b2-d4x4: skipped, a 2-D dataset", r.stderr)
        self.assertIn("ctm-b4-d3: 7 rows", r.stderr)
        self.assert_rows(b2, B2_ROWS)
        self.assert_rows(b4, four)
        self.assertEqual(ctm_info(b4)[0]["alphabet"], "4")

        r = self.run_importer("--from-pybdm", "--out", self.out, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(r.stdout.splitlines()), 3)

    def test_from_pybdm_without_pybdm_fails(self):
        # -I -S: no PYTHONPATH, user or site packages, so no pybdm.
        r = self.run_importer("--from-pybdm", "--out", self.out,
                              python=(sys.executable, "-I", "-S"))
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("PyBDM is not installed", r.stderr)

    def test_from_pybdm_without_datasets_fails(self):
        site = self.tmp / "site"
        (site / "pybdm").mkdir(parents=True)
        (site / "pybdm" / "__init__.py").write_text("")
        r = self.run_importer("--from-pybdm", "--out", self.out,
                              env=dict(os.environ, PYTHONPATH=str(site)))
        self.assertEqual(r.returncode, 1)
        self.assertIn("has no ctm-*.pkl.gz datasets", r.stderr)


if __name__ == "__main__":
    unittest.main()
