"""The compiled kernels' cache folder follows every source file that holds compiled code."""

from pathlib import Path

import pytest

from nem import jit


@pytest.fixture
def package(tmp_path, monkeypatch) -> Path:
    """A stand-in package: jit.py, a kernel module, a helper module and a plain module."""
    root = tmp_path / "pkg"
    (root / "interp").mkdir(parents=True)
    (root / "jit.py").write_text("# decorators\n")
    (root / "interp" / "_evaluate.py").write_text("from nem.jit import kernel\n")
    (root / "interp" / "_rows.py").write_text("from nem.jit import helper\nX = 1\n")
    (root / "plain.py").write_text("Y = 1\n")
    monkeypatch.setattr(jit, "_PACKAGE", root)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    return root


def test_does_a_changed_helper_open_a_new_cache_folder(package):
    """A helper is inlined into kernels of other files, which numba's own check misses: does
    editing it (and only code that is compiled) change the folder, and is the old one removed?"""
    first = jit._cache_dir()
    first.mkdir(parents=True)
    (package / "plain.py").write_text("Y = 2\n")
    assert jit._cache_dir() == first
    (package / "interp" / "_rows.py").write_text("from nem.jit import helper\nX = 2\n")
    second = jit._cache_dir()
    assert second != first and second.parent == first.parent == package / "__pycache__" / "numba"
    assert not first.exists()


def test_is_a_shared_numba_cache_dir_used_and_left_alone(package, tmp_path, monkeypatch):
    """Under NUMBA_CACHE_DIR, which other checkouts may share, no folder is removed."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    first = jit._cache_dir()
    assert first.parent == tmp_path / "cache"
    first.mkdir(parents=True)
    (package / "interp" / "_rows.py").write_text("from nem.jit import helper\nX = 3\n")
    assert jit._cache_dir() != first and first.exists()
