"""A property-based corruption test of data files (issue 16): every mutant of a tiny set written
by ``save`` either loads as a valid ExperienceSet or raises DiscreteActionsError in one line,
never another exception, and never allocates much (tracemalloc; RLIMIT_AS in a child)."""

import io
import subprocess
import sys
import tracemalloc
import zipfile

import numpy as np
import pytest
from hostile import ROOT, npy_bytes, tiny
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from discrete_actions import experiences as ex
from discrete_actions.checks import DiscreteActionsError

BASE = ex.save(tiny(), __import__("tempfile").mkdtemp() + "/tiny.npz").read_bytes()
MEMBERS = {n[:-4]: zipfile.ZipFile(io.BytesIO(BASE)).read(n) for n in zipfile.ZipFile(io.BytesIO(BASE)).namelist()}
KEYS = sorted(MEMBERS)
PEAK = 8 * 2**20  # bytes: the tiny set needs a few kB; a mutant may not make load allocate more


def structure_spans(data: bytes) -> list[tuple[int, int]]:
    """Where the zip's own structure is: each local header with its name, the central directory."""
    zf = zipfile.ZipFile(io.BytesIO(data))
    spans = [(i.header_offset, i.header_offset + 30 + len(i.filename)) for i in zf.infolist()]
    cd = data.rfind(b"PK\x05\x06")
    first = data.find(b"PK\x01\x02")
    spans.append((first, len(data)))
    assert cd > first > 0
    return spans


SPANS = structure_spans(BASE)


def rezip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for k, b in members.items():
            zf.writestr(f"{k}.npy", b)
    return buf.getvalue()


def array(key: str) -> np.ndarray:
    return np.lib.format.read_array(io.BytesIO(MEMBERS[key]), allow_pickle=False)


DTYPES = ["?", "i1", "u8", "<i8", ">i4", "f2", "f4", ">f8", "c8", "U3", "S3", "O", "M8[s]", "V8"]


@st.composite
def mutants(draw) -> bytes:
    kind = draw(st.sampled_from(["truncate", "flip_structure", "flip_any", "flip_header", "dtype", "shape",
                                 "lie_shape", "add", "drop", "value"]))  # fmt: skip
    data = bytearray(BASE)
    if kind == "truncate":
        return bytes(data[: draw(st.integers(0, len(data) - 1))])
    if kind in ("flip_structure", "flip_any"):
        for _ in range(draw(st.integers(1, 4))):
            if kind == "flip_structure":
                lo, hi = draw(st.sampled_from(SPANS))
                pos = draw(st.integers(lo, hi - 1))
            else:
                pos = draw(st.integers(0, len(data) - 1))
            data[pos] ^= draw(st.integers(1, 255))
        return bytes(data)
    members = dict(MEMBERS)
    key = draw(st.sampled_from(KEYS))
    if kind == "flip_header":
        raw = bytearray(members[key])
        hlen = 10 + int.from_bytes(raw[8:10], "little")
        for _ in range(draw(st.integers(1, 3))):
            raw[draw(st.integers(0, min(hlen, len(raw)) - 1))] ^= draw(st.integers(1, 255))
        members[key] = bytes(raw)
    elif kind == "dtype":
        a = array(key)
        dt = np.dtype(draw(st.sampled_from(DTYPES)))
        try:
            with np.errstate(invalid="ignore", over="ignore"):
                b = a.astype(dt)
        except (ValueError, TypeError):
            b = np.zeros(a.shape, dtype=dt)
        members[key] = npy_bytes(b)
    elif kind == "shape":
        a = array(key)
        how = draw(st.sampled_from(["ravel", "newaxis", "first", "scalar", "empty", "transpose", "tile"]))
        b = {
            "ravel": lambda: a.ravel(),
            "newaxis": lambda: a[None],
            "first": lambda: a[: max(0, len(a) - 1)] if a.ndim else a,
            "scalar": lambda: a.ravel()[0] if a.size else a,
            "empty": lambda: a[:0] if a.ndim else np.array([], dtype=a.dtype),
            "transpose": lambda: a.T,
            "tile": lambda: np.concatenate([a, a]) if a.ndim else a,
        }[how]()
        members[key] = npy_bytes(np.asarray(b))
    elif kind == "lie_shape":
        a = array(key)
        shape = tuple(draw(st.lists(st.integers(0, 2**40), max_size=3)))
        buf = io.BytesIO()
        np.lib.format.write_array_header_1_0(buf, {"descr": a.dtype.str, "fortran_order": False, "shape": shape})
        members[key] = buf.getvalue() + a.tobytes()
    elif kind == "add":
        name = draw(st.text("abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=12))
        members[name] = npy_bytes(np.arange(draw(st.integers(0, 50))))
    elif kind == "drop":
        members.pop(key)
    elif kind == "value":
        a = array(key)
        if a.size and a.dtype.kind in "fiub":
            b = a.copy()
            flat = b.reshape(-1)
            v = draw(st.sampled_from([np.nan, np.inf, -1.0, 1e6, 0.5, 2**62, -(2**62)]))
            with np.errstate(invalid="ignore", over="ignore"):
                flat[draw(st.integers(0, flat.size - 1))] = np.array(v).astype(b.dtype) if b.dtype.kind != "b" else True
            members[key] = npy_bytes(b)
        elif a.dtype.kind == "U":
            members[key] = npy_bytes(np.array(draw(st.text(max_size=40))) if a.ndim == 0 else a[::-1])
    return rezip(members)


@settings(derandomize=True, max_examples=600, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
@given(mutants())
def test_every_mutant_loads_or_is_one_clear_error(tmp_path_factory, data):
    path = tmp_path_factory.getbasetemp() / "mutant.npz"
    path.write_bytes(data)
    tracemalloc.start()
    try:
        try:
            es = ex.load(path)
        except DiscreteActionsError as e:
            msg = str(e)
            assert "\n" not in msg and "mutant.npz" in msg and "allow_pickle" not in msg, msg
        else:
            assert isinstance(es, ex.ExperienceSet) and es.n >= 1
            assert np.all(np.isfinite(es.samples)) and es.offsets[-1] == len(es.samples)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < PEAK, peak


CHILD = """
import resource, sys, zipfile, io
import numpy as np
from discrete_actions import experiences as ex
from discrete_actions.checks import DiscreteActionsError
vm = int([l for l in open('/proc/self/status') if l.startswith('VmSize')][0].split()[1]) * 1024
resource.setrlimit(resource.RLIMIT_AS, (vm + 48 * 2**20, resource.RLIM_INFINITY))
for path in sys.argv[1:]:
    try:
        ex.load(path)
        print('loaded', path)
    except DiscreteActionsError as e:
        print('refused', e)
"""


def test_memory_stays_bounded_under_rlimit_as(tmp_path):
    """In a child whose address space may grow by 48 MiB only: a declared shape of 40 TB and an
    80 MiB zip bomb are refused (a MemoryError would be a traceback)."""
    members = dict(MEMBERS)
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 5)})
    members["samples"] = buf.getvalue() + array("samples").tobytes()
    (tmp_path / "huge.npz").write_bytes(rezip(members))
    with zipfile.ZipFile(tmp_path / "bomb.npz", "w", zipfile.ZIP_DEFLATED) as zf:
        for k, b in MEMBERS.items():
            if k != "samples":
                zf.writestr(f"{k}.npy", b)
        with zf.open("samples.npy", "w", force_zip64=True) as f:
            rows = 2 * 2**20  # 80 MiB of float64
            np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False, "shape": (rows, 5)})
            for _ in range(80):
                f.write(bytes(2**20))
    (tmp_path / "ok.npz").write_bytes(BASE)
    paths = [str(tmp_path / n) for n in ("huge.npz", "bomb.npz", "ok.npz")]
    run = subprocess.run([sys.executable, "-c", CHILD, *paths], capture_output=True, text=True, timeout=120,
                         cwd=ROOT)  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.splitlines()
    assert lines[0].startswith("refused") and "declares shape (1000000000000, 5)" in lines[0]
    assert lines[1].startswith("refused") and "declares 80 MiB of arrays" in lines[1]
    assert lines[2].startswith("loaded")


@pytest.mark.parametrize("n", [0, 22, 100, len(BASE) // 2, len(BASE) - 22, len(BASE) - 1])
def test_truncations_at_the_zip_boundaries(tmp_path, n):
    (tmp_path / "cut.npz").write_bytes(BASE[:n])
    with pytest.raises(DiscreteActionsError, match="cut.npz"):
        ex.load(tmp_path / "cut.npz")


def _resaved(tmp_path, key: str, change) -> str:
    """tiny's file with one array changed (written by numpy, not ``save``, which would refuse it)."""
    with np.load(io.BytesIO(BASE), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays[key] = change(arrays[key].copy())
    path = tmp_path / f"{key}.npz"
    np.savez(path, **arrays)
    return str(path)


def _set(a, idx, v):
    a[idx] = v
    return a


@pytest.mark.parametrize(
    ("key", "change", "message"),
    [
        ("sonar", lambda a: _set(a.astype(np.float64), (0, 0), 1e39), "sonar must be in [0, 1000] m, got 1e+39"),
        ("sonar", lambda a: _set(a, (0, 0), -4.3), "sonar must be in [0, 1000] m"),
        ("pose", lambda a: _set(a, (0, 2), 1e6), "pose theta must be in [-100000, 100000] rad"),
        ("pose", lambda a: _set(a, (0, 0), -5e3), "pose x, y must be in [-1000, 1000] m"),
        ("samples", lambda a: _set(a, (0, 1), 1e300), "samples must be in [-1e+06, 1e+06]"),
        ("start_sonar", lambda a: _set(a, (0, 0), -1.0), "start_sonar must be in [0, 1000] m"),
        ("start_pose", lambda a: _set(a, (0, 0), 1e30), "start_pose x, y must be in [-1000, 1000] m"),
        (
            "meta",
            lambda a: np.array(str(a).replace('"interventions": []', '"interventions": [], "x": NaN')),
            "not JSON (NaN is not a JSON number)",
        ),
    ],  # fmt: skip
)
def test_values_outside_the_physical_bounds_are_refused_at_load(tmp_path, key, change, message):
    """Findings 11 and 12 (hostile reader): a sonar of 1e39 (inf once saved as float32), a negative
    range, a theta of 1e6, samples of 1e300 or a NaN in meta loaded; now each is one line."""
    with pytest.raises(DiscreteActionsError) as info:
        ex.load(_resaved(tmp_path, key, change))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_set_save_would_turn_into_infinity_cannot_be_made():
    """Finding 11: ``save`` wrote sonar above float32's max as inf, which load then refused."""
    t = tiny()
    sonar = t.sonar.copy()
    sonar[0, 0] = 1e39
    with pytest.raises(DiscreteActionsError, match="sonar must be in"):
        ex.ExperienceSet(**{**{f: getattr(t, f) for f in t.__dataclass_fields__}, "sonar": sonar})
