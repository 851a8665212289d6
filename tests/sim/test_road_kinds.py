"""Road kinds (sim/road/kind.py): each road.network a class found by its name."""

import typing

import pytest

from highway_sumo.config import RoadConfig
from highway_sumo.sim.by_name import classes_by_name
from highway_sumo.sim.road.kind import road_kinds


def test_every_road_network_name_has_its_kind():
    names = typing.get_args(RoadConfig.model_fields["network"].annotation)
    assert sorted(road_kinds()) == sorted(names)
    assert all(road_kinds()[name].network == name for name in names)


def test_two_classes_claiming_one_name_are_refused(tmp_path, monkeypatch):
    package = tmp_path / "kinds_pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a_kind.py").write_text("class A:\n    network = 'same'\n")
    (package / "b_kind.py").write_text("class B:\n    network = 'same'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(RuntimeError, match="'same' is claimed by both A and B"):
        classes_by_name("kinds_pkg", package, "*_kind.py", "network")
