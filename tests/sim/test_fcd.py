"""Reading FCD: the three formats agree, and damaged files give one clear error."""

import pandas as pd
import pytest

from highway_sumo.env.actions import MetaAction
from highway_sumo.sim.fcd import COLUMNS, FcdError, read_fcd


@pytest.fixture
def recorded(make_env, tmp_path):
    """One short episode recorded as XML, CSV and Parquet (the same seed and actions)."""
    paths = {}
    for fmt in ("xml", "csv", "parquet"):
        env = make_env(fcd_output=tmp_path / f"fcd.{fmt}", traffic={"vehicles": 6})
        env.reset(seed=1)
        for a in (MetaAction.SLOWER, MetaAction.SLOWER, MetaAction.IDLE):
            env.step(a)
        env.close()
        paths[fmt] = tmp_path / f"fcd.{fmt}"
    return paths


def test_the_three_formats_read_alike(recorded):
    frames = {fmt: read_fcd(p, require="ego") for fmt, p in recorded.items()}
    xml = frames["xml"]
    assert list(xml.columns) == COLUMNS
    assert len(xml) == 7 * (3 * 20 + 1)  # 7 vehicles, 61 time steps
    assert set(xml["lane_index"]) <= {0, 1, 2}
    for other in ("csv", "parquet"):
        f = frames[other]
        assert list(f["id"]) == list(xml["id"]) and list(f["time"]) == pytest.approx(list(xml["time"]))
        for col in ("x", "y", "speed", "pos"):
            assert f[col].to_numpy() == pytest.approx(xml[col].to_numpy(), abs=1e-3)
        assert (f["lane_index"] == xml["lane_index"]).all()


def test_truncated_xml_names_the_file(recorded, tmp_path):
    text = recorded["xml"].read_text()
    cut = tmp_path / "cut.xml"
    cut.write_text(text[: len(text) // 2])
    with pytest.raises(FcdError, match=r"cut\.xml: truncated"):
        read_fcd(cut)


def test_malformed_vehicle_line_names_the_line(recorded, tmp_path):
    lines = recorded["xml"].read_text().splitlines(keepends=True)
    k = next(i for i, line in enumerate(lines) if "<vehicle " in line and i > 40)
    lines[k] = lines[k].replace(' x="', ' x="oops')
    bad = tmp_path / "bad.xml"
    bad.write_text("".join(lines))
    with pytest.raises(FcdError, match=rf"bad\.xml: malformed vehicle element at line {k + 1}"):
        read_fcd(bad)


def test_damaged_parquet_and_missing_ego_and_missing_file(recorded, tmp_path):
    broken = tmp_path / "broken.parquet"
    broken.write_bytes(recorded["parquet"].read_bytes()[:500])
    with pytest.raises(FcdError, match=r"broken\.parquet: not a readable FCD table"):
        read_fcd(broken)
    with pytest.raises(FcdError, match="no vehicle 'nobody'"):
        read_fcd(recorded["csv"], require="nobody")
    with pytest.raises(FcdError, match="no such FCD file"):
        read_fcd(tmp_path / "absent.xml")
    not_fcd = tmp_path / "table.csv"
    pd.DataFrame({"a": [1]}).to_csv(not_fcd, sep=";", index=False)
    with pytest.raises(FcdError, match="not an FCD table"):
        read_fcd(not_fcd)


def test_vehicle_count_sees_matches_across_read_blocks(tmp_path):
    from highway_sumo.sim import fcd

    path = tmp_path / "blocks.xml"
    block = 1 << 22
    path.write_bytes(b"x" * (block - 4) + b"<vehicle " + b"y" * 10 + b"<vehicle ")
    assert fcd._count_occurrences(path, b"<vehicle ") == 2


def test_csv_cut_mid_row_or_between_rows_and_non_numbers_are_named(recorded, tmp_path):
    lines = recorded["csv"].read_text().splitlines()
    mid = tmp_path / "mid.csv"
    mid.write_text("\n".join(lines)[: -20])  # cut inside the last row
    with pytest.raises(FcdError, match=r"mid\.csv: looks cut mid-row"):
        read_fcd(mid)
    between = tmp_path / "between.csv"
    between.write_text("\n".join(lines[:-3]) + "\n")  # three whole rows of the last step lost
    with pytest.raises(FcdError, match=r"between\.csv: looks cut: its last time step .* lists 4 of the 7"):
        read_fcd(between)
    fields = lines[5].split(";")
    fields[2] = "abc"  # vehicle_x
    bad = tmp_path / "nan.csv"
    bad.write_text("\n".join([*lines[:5], ";".join(fields), *lines[6:]]) + "\n")
    with pytest.raises(FcdError, match=r"nan\.csv: line 6: a number is missing or does not parse"):
        read_fcd(bad)


def test_binary_other_xml_folders_and_time_gaps_are_named(recorded, tmp_path):
    binary = tmp_path / "bin.xml"
    binary.write_bytes(b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)) * 4)
    with pytest.raises(FcdError, match=r"bin\.xml: not an FCD file: it is not XML text"):
        read_fcd(binary)
    routes = tmp_path / "routes.xml"
    routes.write_text('<?xml version="1.0"?>\n<!-- a route file -->\n<routes><vehicle id="a"/></routes>\n')
    with pytest.raises(FcdError, match=r"routes\.xml: not an FCD file: its root element is <routes>"):
        read_fcd(routes)
    with pytest.raises(FcdError, match="is a folder"):
        read_fcd(tmp_path)
    text = recorded["xml"].read_text()
    cut_at = text.index('<timestep time="2.000"')
    gap = tmp_path / "gap.xml"
    gap.write_text(text[:cut_at] + text[cut_at:].replace('<timestep time="', '<timestep time="1000'))
    with pytest.raises(FcdError, match=r"time jumps from 1\.95 s to 10002 s"):
        read_fcd(gap)


def test_time_that_goes_back_is_named(recorded, tmp_path):
    lines = recorded["csv"].read_text().splitlines()
    spliced = tmp_path / "spliced.csv"
    spliced.write_text("\n".join([*lines, *lines[1:]]) + "\n")  # the episode twice, one after the other
    with pytest.raises(FcdError, match=r"spliced\.csv: time goes back from 3 s to 0 s"):
        read_fcd(spliced)
