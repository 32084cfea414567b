"""experiences.load against hostile files: every bad file is one line naming it and what is
wrong, never a traceback, never code run, never a huge allocation (issue 16)."""

import pickle
import tracemalloc
import zipfile

import hostile
import numpy as np
import pytest
from hostile import arrays, as_nobody, needs_nobody, tiny, write_members

from discrete_actions import experiences as ex
from discrete_actions.checks import DiscreteActionsError

shared = hostile.shared  # the fixture


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    return ex.save(tiny(), tmp_path_factory.mktemp("data") / "tiny.npz")


def mutant(good, tmp_path, **changes):
    """The good file with some arrays changed (None drops a key), written by numpy."""
    d = arrays(good)
    for k, v in changes.items():
        if v is None:
            d.pop(k)
        else:
            d[k] = v
    path = tmp_path / "mutant.npz"
    np.savez(path, **d)
    return path


def refused(path, *fragments):
    with pytest.raises(DiscreteActionsError) as info:
        ex.load(path)
    msg = str(info.value)
    assert "\n" not in msg and "allow_pickle" not in msg and "unsafe" not in msg, msg
    for f in fragments:
        assert f in msg, msg
    return msg


def test_the_tiny_set_round_trips(good):
    es = ex.load(good)
    assert es.n == 3 and es.schema == ex.SCHEMA and np.array_equal(es.samples, tiny().samples)


S = tiny()
NAN2 = [np.nan, np.nan]
CASES = {
    "string samples": ({"samples": S.samples.astype(str)}, "samples must be real numbers"),
    "string pose": ({"pose": S.pose.astype(str)}, "pose must be real numbers"),
    "string dt": ({"dt": np.array("0.01")}, "dt must be real numbers"),
    "seed as an array": ({"seed": np.array([1, 2])}, "seed must be a 0-d array, got shape (2,)"),
    "0-d channels": ({"channels": np.array("heading")}, "channels must be a 1-d array"),
    "complex samples": ({"samples": S.samples.astype(complex)}, "samples must be real numbers, got dtype <c16"),
    "object samples": ({"samples": S.samples.astype(object)}, "samples holds Python objects"),
    "bytes schema": ({"schema": np.array(b"discrete-actions/experiences/2")}, "schema must be text"),
    "structured samples": ({"samples": np.zeros(12, dtype=[("a", "f8")])}, "samples must be real numbers"),
    "3-d samples": ({"samples": S.samples[None]}, "samples must be a 2-d array"),
    "wheels parameter 1e6": ({"params": np.array([[1e6, 0], NAN2, NAN2])}, "[-400, 400] mm/s, got 1000000.0"),
    "parameters on a null run": ({"params": np.array([[1, 0], [3, 4], NAN2])}, "params of a null run must be NaN"),
    "NaN in pose": ({"pose": np.where(np.eye(12, 3) > 0, np.nan, S.pose)}, "pose holds NaN or infinity"),
    "inf in sonar": ({"sonar": np.where(np.eye(12, 7) > 0, np.inf, S.sonar)}, "sonar holds NaN or infinity"),
    "inf after a cast": ({"samples": S.samples.astype(np.longdouble) * np.longdouble(1e4000)}, "samples holds NaN"),
    "fractional offsets": ({"offsets": S.offsets + 0.5}, "offsets must be integers, got dtype <f8"),
    "offsets that wrap": ({"offsets": np.array([0, 5, 3, 12], dtype=np.uint64)}, "offsets must be 4 increasing"),
    "seed above int64": ({"seed": np.array(2**63, dtype=np.uint64)}, "seed must be an integer in [0, 2**63 - 1]"),
    "contact as uint8": ({"contact": S.contact.astype(np.uint8)}, "contact must be bool"),
    "1-d command": ({"command": S.command[:, 0]}, "command must be a 2-d array"),
    "short command": ({"command": S.command[:-1]}, "command must have shape (12, 2)"),
    "command of 500": ({"command": S.command * 0 + 500}, "command must be finite wheel speeds"),
    "start_pose wrong shape": ({"start_pose": S.start_pose[:, :2]}, "start_pose must be (3, 3)"),
    "NaN start_sonar": ({"start_sonar": S.start_sonar * np.nan}, "start_sonar must be (3, 7) finite"),
    "float pen_seed": ({"pen_seed": S.pen_seed.astype(float)}, "pen_seed must be integers"),
    "negative pen_seed": ({"pen_seed": -S.pen_seed}, "pen_seed must be 3 integers"),
    "integer controller": ({"controller": np.array([1, 2, 3])}, "controller must be text"),
    "dropped key": ({"samples": None}, "lacks the keys samples"),
    "meta a list": ({"meta": np.array("[1, 2]")}, "meta must be a dict (a JSON object), got list"),
    "meta not JSON": ({"meta": np.array("{oops")}, "meta entry that is not JSON"),
    "meta nested too deeply": ({"meta": np.array("[" * 100_000 + "]" * 100_000)}, "nested too deeply"),
    "meta param_range of strings": ({"meta": np.array('{"param_range": ["a", 1]}')}, "meta param_range must be"),
    "meta param_range of 3": ({"meta": np.array('{"param_range": [0, 1, 2]}')}, "meta param_range must be"),
    "meta param_range beyond 400": ({"meta": np.array('{"param_range": [0, 1000]}')}, "<= 400"),
    "meta param_range the data contradict": (
        {"meta": np.array('{"param_range": [0, 10]}')}, "param_range [0.0, 10.0] contradicts the data",
    ),
    "meta duration_range the data contradict": (
        {"meta": np.array('{"duration_range": [10, 20]}')}, "duration_range [10.0, 20.0] contradicts the data",
    ),
    "meta interventions out of range": ({"meta": np.array('{"interventions": [99]}')}, "meta interventions"),
    "meta interventions of bools": ({"meta": np.array('{"interventions": [true]}')}, "meta interventions"),
    "meta sonar headings": ({"meta": np.array('{"sonar_headings_deg": [1, 2]}')}, "7 numbers"),
    "meta pen size a string": ({"meta": np.array('{"pen": {"size": "5"}}')}, "meta pen must be"),
    "meta units a list": ({"meta": np.array('{"units": []}')}, "meta units must be an object"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_array_is_one_line_naming_the_file_and_the_fault(good, tmp_path, case):
    changes, fragment = CASES[case]
    refused(mutant(good, tmp_path, **changes), "mutant.npz", fragment)


def test_an_extra_key_is_ignored_and_a_long_double_is_read(good, tmp_path):
    es = ex.load(mutant(good, tmp_path, extra=np.zeros(3), samples=S.samples.astype(np.longdouble)))
    assert np.array_equal(es.samples, S.samples) and es.samples.dtype == np.float64


def test_what_the_file_is_when_it_is_not_an_archive(tmp_path):
    cases = {
        "notes.npz": (b"hello, these are my notes\n", "is a text file, not an .npz archive"),
        "pickle.npz": (pickle.dumps({"samples": [1, 2]}), "is a Python pickle, not an .npz archive; it was not opened"),
        "empty.npz": (b"", "is empty"),
        "noise.npz": (bytes(range(256)), "does not start like a zip archive"),
    }
    for name, (content, fragment) in cases.items():
        (tmp_path / name).write_bytes(content)
        msg = refused(tmp_path / name, name, fragment)
        if name != "empty.npz":
            assert "never contain code" in msg
    refused("/proc/self/status", "'/proc/self/status' is a text file", "never contain code")
    np.save(tmp_path / "one.npy", np.zeros(3))
    refused(tmp_path / "one.npy", "is a single .npy array, not an .npz archive")


def test_bad_paths(tmp_path, good):
    refused("", "data file path is empty")
    refused(tmp_path, "is a folder, not a file")
    refused(tmp_path / "missing.npz", "does not exist")
    refused(good / "inside.npz", "does not exist")  # a parent that is a file
    msg = refused(tmp_path / ("x" * 300 + ".npz"), "the name is too long")
    assert len(msg) < 250


@needs_nobody
def test_permission_denied_says_so(shared, good):
    locked = shared / "locked.npz"
    locked.write_bytes(good.read_bytes())
    locked.chmod(0o000)
    code = (
        "from discrete_actions import experiences as ex\n"
        "from discrete_actions.checks import DiscreteActionsError\n"
        f"try:\n    ex.load({str(locked)!r})\nexcept DiscreteActionsError as e:\n    print(e)\n"
    )
    run = as_nobody(code)
    assert run.returncode == 0, run.stderr
    assert "cannot be read: permission denied" in run.stdout and "corrupt" not in run.stdout


# -- the archive itself: corrupt members, lying headers, bombs --------------------------------
def members(good) -> dict[str, bytes]:
    with zipfile.ZipFile(good) as zf:
        return {n[:-4]: zf.read(n) for n in zf.namelist()}


def test_a_corrupt_compressed_member_is_one_line(good, tmp_path):
    """Bytes flipped in the deflate stream of samples: zlib.error or a CRC error, never a traceback."""
    data = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as zf:
        info = zf.getinfo("samples.npy")
    start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    for offset in range(0, info.compress_size, max(1, info.compress_size // 25)):
        bad = bytearray(data)
        bad[start + offset] ^= 0xFF
        (tmp_path / "flip.npz").write_bytes(bytes(bad))
        try:
            ex.load(tmp_path / "flip.npz")
        except DiscreteActionsError as e:
            assert "flip.npz" in str(e) and "\n" not in str(e)


def test_a_declared_huge_shape_is_refused_without_allocating(good, tmp_path):
    import io

    m = members(good)
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 5)})
    m["samples"] = buf.getvalue() + np.zeros((12, 5)).tobytes()
    path = write_members(tmp_path / "huge.npz", m)
    tracemalloc.start()
    try:
        refused(path, "huge.npz' is corrupt: samples declares shape (1000000000000, 5)")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5e6, peak


def test_a_zip_bomb_is_refused_before_it_is_read(good, tmp_path):
    """80 MiB of zeros in a file of 80 kB: its headers tell the truth, the ratio does not."""
    m = members(good)
    big = (80 * 2**20) // 40  # rows of 5 float64
    path = tmp_path / "bomb.npz"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for k, b in m.items():
            if k != "samples":
                zf.writestr(f"{k}.npy", b)
        with zf.open("samples.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False, "shape": (big, 5)})
            chunk = bytes(2**20)
            for _ in range(big * 40 // 2**20):
                f.write(chunk)
    assert path.stat().st_size < 1e6
    tracemalloc.start()
    try:
        refused(path, "declares 80 MiB of arrays in a 0.1 MiB file", "at most 20 times")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5e6, peak


def test_unsupported_zip_features_are_one_line(good, tmp_path):
    m = members(good)
    path = write_members(tmp_path / "stored.npz", m, compress=False)
    assert ex.load(path).n == 3  # uncompressed members are fine (np.savez writes them)
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as zf:
        infos = zf.infolist()
    cd = data.rfind(b"PK\x01\x02" + bytes(data[data.find(b"PK\x01\x02") + 4 : data.find(b"PK\x01\x02") + 6]))
    assert cd > 0
    first_cd = data.find(b"PK\x01\x02")
    enc = bytearray(data)
    enc[first_cd + 8] |= 0x01  # the first member (schema) says it is encrypted
    (tmp_path / "enc.npz").write_bytes(bytes(enc))
    refused(tmp_path / "enc.npz", "enc.npz", "encrypted")
    lzma = bytearray(data)
    lzma[first_cd + 10] = 99  # compression method 99 (AES)
    (tmp_path / "aes.npz").write_bytes(bytes(lzma))
    refused(tmp_path / "aes.npz", "aes.npz", "compression method 99")
    assert infos[0].filename == "schema.npy"


def test_an_npy_of_version_3_or_a_bad_header_is_one_line(good, tmp_path):
    m = members(good)
    m["offsets"] = b"\x93NUMPY\x03\x00" + m["offsets"][8:]
    refused(write_members(tmp_path / "v3.npz", m), "offsets is a .npy array of version (3, 0)")
    m = members(good)
    m["pose"] = m["pose"][:10] + b"{'descr': '<f8', 'fortran_order': False, 'shape': (((((" + m["pose"][60:]
    refused(write_members(tmp_path / "hdr.npz", m), "hdr.npz' is corrupt: the .npy header of pose is not valid")


def test_the_shipped_set_still_loads():
    es = ex.load_shipped()
    assert es.n == 120 and es.schema == ex.SCHEMA


def test_devices_pipes_and_archives_of_many_entries(tmp_path):
    import os

    os.mkfifo(tmp_path / "pipe.npz")
    refused(tmp_path / "pipe.npz", "is not a regular file")  # at once: opening it would wait for a writer
    refused("/dev/zero", "is not a regular file")
    for n in (300, 66_000):  # 66 000 needs zip64's end record
        with zipfile.ZipFile(tmp_path / "many.npz", "w") as zf:
            for i in range(n):
                zf.writestr(f"{i}", b"")
        tracemalloc.start()
        try:
            refused(tmp_path / "many.npz", f"its zip directory declares {n} entries")
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak < 1e6
