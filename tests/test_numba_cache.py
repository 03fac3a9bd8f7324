"""With the install and the home both read-only, numba refused to compile (a traceback
for every command); the cache goes to a private temporary folder instead."""

from __future__ import annotations

import os

from equiroad import _numba_cache


def test_a_read_only_install_and_home_get_a_temporary_cache(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home-cache"))
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # everything read-only
    chosen = _numba_cache.choose_numba_cache()
    assert chosen is not None and os.environ["NUMBA_CACHE_DIR"] == chosen
    assert chosen.startswith(os.path.realpath(os.path.dirname(chosen)))


def test_a_writable_place_or_the_users_choice_is_kept(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    package = os.path.dirname(os.path.abspath(_numba_cache.__file__))
    monkeypatch.setattr(os, "access", lambda path, mode: path != package)  # the home only
    assert _numba_cache.choose_numba_cache() is None
    assert "NUMBA_CACHE_DIR" not in os.environ
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    assert _numba_cache.choose_numba_cache() is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
