"""Atomic writes: whole files, readable by others, no temporary left behind."""

import stat

from highway_sumo.files import atomic_write_text


def test_atomic_write_replaces_whole_and_leaves_a_readable_file(tmp_path):
    target = tmp_path / "sub" / "a.txt"
    atomic_write_text(target, "one")
    atomic_write_text(target, "two")
    assert target.read_text() == "two"
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
    assert [p.name for p in target.parent.iterdir()] == ["a.txt"]
