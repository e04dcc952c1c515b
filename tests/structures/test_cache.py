"""The finite-element cache (structures.cache): keys follow the inputs and the code, atomic entries,
and a test session that never touches the user's cache."""

import ast
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import types
from pathlib import Path

import numpy as np
import pytest

from mbs_io import file_mode
from structures import cache


def _offsets(data: bytes) -> list[int]:
    """Byte offset of the start of each line (ast positions are 1-based lines, byte columns)."""
    starts = [0]
    for line in data.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    return starts


def _replace_nodes(data: bytes, nodes, text_of) -> bytes:
    """``data`` with the source of each node replaced by ``text_of(node)`` (from the end backwards)."""
    starts = _offsets(data)
    spans = sorted(((starts[n.lineno - 1] + n.col_offset, starts[n.end_lineno - 1] + n.end_col_offset, n)
                    for n in nodes), key=lambda t: t[0], reverse=True)
    for a, b, n in spans:
        data = data[:a] + text_of(n).encode() + data[b:]
    return data


def _docstring_nodes(tree):
    """The string constants that are docstrings of the module, its classes and its functions."""
    owners = [tree] + [n for n in ast.walk(tree) if isinstance(n, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))]
    return [o.body[0].value for o in owners if ast.get_docstring(o, clean=False) is not None]


@pytest.fixture
def beam_copy(tmp_path):
    """A temporary copy of structures/beam.py (the real file is never written)."""
    copy = tmp_path / "beam.py"
    shutil.copyfile(Path(cache.__file__).parent / "beam.py", copy)
    return copy


def test_docstring_and_comment_edits_keep_the_key(beam_copy):
    before = cache.code_fingerprint([beam_copy])
    assert cache.code_fingerprint([beam_copy]) == before  # deterministic
    data = beam_copy.read_bytes()
    docs = _docstring_nodes(ast.parse(data))
    assert len(docs) >= 10  # module, classes and functions of beam.py
    edited = _replace_nodes(data, docs, lambda n: '"""Another docstring.\n\n    Parameters\n    ----------\n"""')
    edited = b"# a comment line\n\n\n" + edited.replace(b"import numpy as np\n", b"import numpy as np  # numpy\n\n")
    assert edited != data and edited.count(b"Another docstring") == len(docs)
    beam_copy.write_bytes(edited)
    assert cache.code_fingerprint([beam_copy]) == before


def test_a_changed_constant_or_an_added_statement_changes_the_key(beam_copy, tmp_path):
    data = beam_copy.read_bytes()
    before = cache.code_fingerprint([beam_copy])
    tree = ast.parse(data)
    docs = {id(n) for n in _docstring_nodes(tree)}
    number = next(n for n in ast.walk(tree) if isinstance(n, ast.Constant) and id(n) not in docs
                  and type(n.value) in (int, float))
    beam_copy.write_bytes(_replace_nodes(data, [number], lambda n: repr(n.value + 1)))
    changed = cache.code_fingerprint([beam_copy])
    assert changed != before
    beam_copy.write_bytes(data + b"\n_EXTRA = None\n")
    added = cache.code_fingerprint([beam_copy])
    assert added not in (before, changed)
    inputs = {"maxh": 0.05}
    assert cache.cache_key("solid", inputs, code=before) != cache.cache_key("solid", inputs, code=added)
    # a string that is a value, not a statement, is code
    f = tmp_path / "m.py"
    f.write_text('NAME = "a"\n', encoding="utf-8")
    a = cache.code_fingerprint([f])
    f.write_text('NAME = "b"\n', encoding="utf-8")
    assert cache.code_fingerprint([f]) != a


def test_the_key_is_the_syntax_tree_without_docstrings_and_the_python_version(tmp_path, monkeypatch):
    # the hash written out by hand from the definition (cache.code_fingerprint's docstring)
    f = tmp_path / "m.py"
    f.write_text('"""Module."""\nX = 1  # one\n\n\ndef g():\n    """G."""\n    return X\n', encoding="utf-8")
    dump = ast.dump(ast.parse("X = 1\ndef g():\n    return X\n"))
    h = hashlib.sha256()
    h.update(b"m.py\0" + len(dump).to_bytes(8, "little") + dump.encode())
    h.update(f"python=={sys.version_info.major}.{sys.version_info.minor}\n".encode())
    assert cache.code_fingerprint([f], libraries=()) == h.hexdigest()
    other = types.SimpleNamespace(version_info=types.SimpleNamespace(major=3, minor=sys.version_info.minor + 1))
    monkeypatch.setattr(cache, "sys", other)
    assert cache.code_fingerprint([f], libraries=()) != h.hexdigest()


def test_a_file_that_does_not_parse_is_named(tmp_path):
    f = tmp_path / "broken.py"
    f.write_text("X = 1\ndef g(:\n    return X\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"broken\.py does not parse as Python \(.*line 2\).*valid Python source"):
        cache.code_fingerprint([f])


def test_the_key_holds_the_library_versions(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("x = 1\n", encoding="utf-8")
    assert cache.code_fingerprint([f], libraries=("numpy",)) != cache.code_fingerprint([f], libraries=("scipy",))


def test_the_default_key_is_the_code_of_the_modules_that_build_the_models():
    for name in ("structures.beam", "structures.fem", "structures.solid", "structures.modal", "structures.hybrid",
                 "structures.reference", "structures.cache"):
        assert name in cache.CODE_MODULES
    root = Path(cache.__file__).parent
    files = [root / f"{m.split('.')[1]}.py" for m in cache.CODE_MODULES]
    assert cache.code_fingerprint() == cache.code_fingerprint(files)
    inputs = {"a": 1}
    assert cache.cache_key("hybrid-wing", inputs) == cache.cache_key("hybrid-wing", inputs, code=cache.code_fingerprint())
    assert cache.cache_key("hybrid-wing", inputs) != cache.cache_key("hybrid-wing", {"a": 2})
    assert cache.cache_key("hybrid-wing", inputs).startswith("hybrid-wing-")


def test_store_is_atomic_and_readable_by_others(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    path = cache.store("k-1", {"a": np.arange(3.0)})
    assert path == tmp_path / "structures" / "k-1.npz"
    assert path.stat().st_mode & 0o777 == file_mode()  # 0644 under umask 022
    assert [p.name for p in path.parent.iterdir()] == ["k-1.npz"]  # no temporary left
    np.testing.assert_array_equal(cache.load("k-1")["a"], [0.0, 1.0, 2.0])
    path.write_bytes(b"not a zip")
    assert cache.load("k-1") is None  # a damaged entry is absent


def test_the_session_cache_is_a_temporary_folder_not_the_users():
    # tests/conftest.py names the variable itself (it sets it before anything imports structures)
    conftest_text = (Path(__file__).resolve().parents[1] / "conftest.py").read_text(encoding="utf-8")
    assert f'CACHE_ENV = "{cache.CACHE_ENV}"' in conftest_text
    folder = Path(os.environ[cache.CACHE_ENV]).resolve()
    assert folder.is_relative_to(Path(tempfile.gettempdir()).resolve())
    assert not cache.cache_dir().resolve().is_relative_to((Path.home() / ".cache").resolve())
    # subprocesses (CLI tests run through them) inherit it
    out = subprocess.run([sys.executable, "-c", "from structures import cache; print(cache.cache_dir())"],
                         capture_output=True, text=True, check=True)
    assert Path(out.stdout.strip()) == cache.cache_dir()


@pytest.mark.parametrize("name", ["cache_key", "code_fingerprint", "store", "load", "cache_dir"])
def test_documented(name):
    assert getattr(cache, name).__doc__


@pytest.mark.parametrize("kind", ["a file", "read-only", "under /proc"])
def test_an_unusable_cache_folder_falls_back_to_a_temporary_one(tmp_path, monkeypatch, capsys, kind):
    # the cache folder a file, read-only (as for a read-only HOME), or under /proc: the model is
    # cached in a temporary folder for the rest of the run, with one warning line naming both
    import structures.cache as cache

    if kind == "a file":
        bad = tmp_path / "cache"
        bad.write_text("not a folder")
    elif kind == "read-only":
        bad = tmp_path / "ro"
        bad.mkdir()
        os.chmod(bad, 0o500)
        if os.access(bad, os.W_OK):
            os.chmod(bad, 0o700)
            pytest.skip("running as root: a read-only folder is still writable")
    else:
        bad = Path("/proc/mbs-jitter-cache")
    monkeypatch.setenv(cache.CACHE_ENV, str(bad))
    monkeypatch.setattr(cache, "_FALLBACK", [])
    key = cache.cache_key("test", {"n": 1}, code="c")
    path = cache.store(key, {"a": np.arange(3.0)})
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"warning: the finite-element cache {bad}/structures cannot be written")
    assert str(path.parent) in err[0] and path.is_file()
    assert err[0].count("cannot be written") == 1          # the reason alone in the brackets, said once
    np.testing.assert_array_equal(cache.load(key)["a"], np.arange(3.0))
    cache.store(cache.cache_key("test", {"n": 2}, code="c"), {"a": np.zeros(2)})
    assert capsys.readouterr().err == ""                  # one warning a run
