"""core.kernel_cache: numba's cache cleared when a compiled module's source changes."""

from __future__ import annotations

from pathlib import Path

from qp_psdapf.core.kernel_cache import STAMP, clear_stale_kernels, kernel_sources_digest


def _package(root: Path) -> Path:
    package = root / "pkg"
    (package / "sub" / "__pycache__").mkdir(parents=True)
    (package / "kernels.py").write_text("import numba\n\n@numba.njit(cache=True)\ndef f(): ...\n")
    (package / "sub" / "callee.py").write_text("import numba\n")
    (package / "plain.py").write_text("x = 1\n")
    (package / "formulas.py").write_text('"""Also numba-compiled, elsewhere."""\n')
    return package


def _cache(package: Path) -> list[Path]:
    files = [
        package / "sub" / "__pycache__" / "callee.g-10.py311.nbi",
        package / "sub" / "__pycache__" / "callee.g-10.py311.1.nbc",
    ]
    for f in files:
        f.write_bytes(b"cached")
    return files


def test_caches_of_unknown_or_changed_sources_are_deleted_and_kept_otherwise(tmp_path):
    package = _package(tmp_path)
    cached = _cache(package)
    # No stamp: caches of unknown provenance go.
    assert clear_stale_kernels(package)
    assert not any(f.exists() for f in cached)
    assert (package / "__pycache__" / STAMP).read_text() == kernel_sources_digest(package)
    # Written for these sources: kept.
    cached = _cache(package)
    assert not clear_stale_kernels(package)
    assert all(f.exists() for f in cached)
    # A module without numba changes: kept.
    (package / "plain.py").write_text("x = 2\n")
    assert not clear_stale_kernels(package)
    assert all(f.exists() for f in cached)
    # A module without numba whose functions are compiled elsewhere changes: all go.
    (package / "formulas.py").write_text('"""Also numba-compiled, elsewhere."""\nx = 3\n')
    assert clear_stale_kernels(package)
    assert not any(f.exists() for f in cached)
    cached = _cache(package)
    assert not clear_stale_kernels(package)
    # A callee's file changes (the kernels calling it kept its old code): all go.
    (package / "sub" / "callee.py").write_text("import numba\n# changed\n")
    assert clear_stale_kernels(package)
    assert not any(f.exists() for f in cached)


def test_a_package_it_cannot_write_to_is_left_alone_without_raising(tmp_path):
    assert not clear_stale_kernels(tmp_path / "not-there")
    assert not (tmp_path / "not-there").exists()


def test_the_installed_package_has_its_stamp():
    import qp_psdapf

    package = Path(qp_psdapf.__file__).parent
    stamp = package / "__pycache__" / STAMP
    assert stamp.read_text() == kernel_sources_digest(package)


def _external(root: Path, package: Path) -> list[Path]:
    """Cached kernels of ``pkg/sub`` where numba keeps them outside the package."""
    from numba.core.caching import UserProvidedCacheLocator

    folder = root / UserProvidedCacheLocator.get_suitable_cache_subpath(
        str(package / "sub" / "callee.py")
    )
    folder.mkdir(parents=True)
    files = [folder / "callee.g-10.py311.nbi", folder / "callee.g-10.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"cached")
    return files


def test_caches_outside_the_package_go_too_named_as_numba_names_them(tmp_path, monkeypatch):
    package = _package(tmp_path)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    told = _external(tmp_path / "numba-cache", package)
    user_wide = _external(tmp_path / "xdg" / "numba", package)
    elsewhere = tmp_path / "numba-cache" / "other_0123" / "k.f-1.py311.nbi"
    elsewhere.parent.mkdir()
    elsewhere.write_bytes(b"another package's")
    assert clear_stale_kernels(package)
    assert not any(f.exists() for f in (*told, *user_wide))
    assert elsewhere.exists()  # only the package's own folders are touched
    told = _external(tmp_path / "again", package)  # a cache dir with nothing stale
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "again"))
    assert not clear_stale_kernels(package)
    assert all(f.exists() for f in told)


def test_a_read_only_package_keeps_its_caches_elsewhere(tmp_path, monkeypatch):
    from qp_psdapf.core import kernel_cache

    package = _package(tmp_path)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    user_wide = _external(tmp_path / "xdg" / "numba", package)
    monkeypatch.setattr(kernel_cache.os, "access", lambda path, mode: False)
    assert not clear_stale_kernels(package)  # no stamp can be written: nothing deleted
    assert all(f.exists() for f in user_wide)
