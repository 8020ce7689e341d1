"""numba's cache is keyed on each entry point's own file: editing the mesh element alone would
leave the compiled right-hand side with the old force. The kernel's sources are stamped
together, and a change in any of them drops the cached entry points."""

from __future__ import annotations

from gearset.jit import drop_stale_caches


def _package(tmp_path):
    for name in ("element", "integrator"):
        (tmp_path / f"{name}.py").write_text(f"# {name}\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    return cache


def _compiled(cache):
    files = ("integrator.rhs-102.py311.nbi", "integrator.rhs-102.py311.1.nbc", "other.f-1.py311.nbi")
    for name in files:
        (cache / name).write_text("")
    return sorted(p.name for p in cache.glob("*.nb[ic]"))


def test_an_edit_of_a_callee_drops_the_cached_entry_points(tmp_path):
    cache = _package(tmp_path)
    sources = ("element", "integrator")
    drop_stale_caches(tmp_path, sources)  # first stamp
    kept = _compiled(cache)
    drop_stale_caches(tmp_path, sources)  # unchanged sources: the cache stays
    assert sorted(p.name for p in cache.glob("*.nb[ic]")) == kept
    (tmp_path / "element.py").write_text("# element, edited\n")
    drop_stale_caches(tmp_path, sources)
    assert [p.name for p in cache.glob("*.nb[ic]")] == ["other.f-1.py311.nbi"]  # not a kernel file


def test_a_numba_cache_dir_is_stamped_too(tmp_path, monkeypatch):
    """With NUMBA_CACHE_DIR set, numba caches in a folder of its own: stale entries there are
    dropped as well."""
    from numba.core import config

    from gearset.jit import cache_folders

    package = tmp_path / "package"
    package.mkdir()
    for name in ("element", "integrator"):
        (package / f"{name}.py").write_text(f"# {name}\n")
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "numba-cache"))
    cache = cache_folders(package)[0]
    assert cache.parent == tmp_path / "numba-cache"
    cache.mkdir(parents=True)
    sources = ("element", "integrator")
    drop_stale_caches(package, sources)
    kept = _compiled(cache)
    drop_stale_caches(package, sources)
    assert sorted(p.name for p in cache.glob("*.nb[ic]")) == kept
    (package / "element.py").write_text("# element, edited\n")
    drop_stale_caches(package, sources)
    assert [p.name for p in cache.glob("*.nb[ic]")] == ["other.f-1.py311.nbi"]
