"""The CLI's Parquet maps as pyarrow sees them: the metadata on the schema, and row-group
statistics that pyarrow trusts (so `pyarrow.dataset` and Dask filters can skip row groups)."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pyarrow.compute as pc
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest
from test_columns import sweep_binary

# x and yaw cross zero; z = 0.9 m is beyond the stroke (unreachable rows, nulls)
GRID = "x=-0.1:0.1:5,y=-0.1:0.1:3,z=0.55:0.9:4,yaw=-10:10:3"


@pytest.fixture(scope="module")
def cli_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "map.parquet"
    subprocess.run(
        [str(sweep_binary()), "--grid", GRID, "--columns", "all", "--quiet", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out


def test_metadata_is_on_the_schema(cli_map: Path) -> None:
    footer = {k: v for k, v in pq.read_metadata(cli_map).metadata.items() if k != b"ARROW:schema"}
    schema = pq.read_table(cli_map).schema.metadata
    assert schema is not None
    ours = {k: v for k, v in schema.items() if k.startswith(b"stewart_vib.")}
    assert len(ours) == 10
    assert ours == footer
    assert ours[b"stewart_vib.grid_spec"].decode() == GRID
    # pandas carries it along too
    assert pq.read_pandas(cli_map).schema.metadata[b"stewart_vib.grid_spec"].decode() == GRID


def test_every_column_chunk_has_statistics_pyarrow_trusts(cli_map: Path) -> None:
    f = pq.ParquetFile(cli_map)
    md = f.metadata
    checked_zero_min = False
    for g in range(md.num_row_groups):
        table = f.read_row_group(g)
        for j in range(md.num_columns):
            col = md.row_group(g).column(j)
            values = table.column(col.path_in_schema)
            stats = col.statistics
            assert stats is not None, col.path_in_schema
            assert stats.null_count == values.null_count, col.path_in_schema
            if values.null_count == len(values):
                assert not stats.has_min_max, col.path_in_schema
                continue
            assert stats.has_min_max, f"{col.path_in_schema}: pyarrow ignores its statistics"
            mm = pc.min_max(values).as_py()
            if col.physical_type == "DOUBLE":
                # the classic float rules: equal bounds, a zero minimum as -0.0, a zero maximum as +0.0
                assert stats.min == mm["min"] and stats.max == mm["max"], col.path_in_schema
                if stats.min == 0.0:
                    assert math.copysign(1.0, stats.min) < 0, col.path_in_schema
                    checked_zero_min = True
                if stats.max == 0.0:
                    assert math.copysign(1.0, stats.max) > 0, col.path_in_schema
            else:
                assert (stats.min, stats.max) == (mm["min"], mm["max"]), col.path_in_schema
    assert checked_zero_min, "a column whose least value is zero (roll_deg) is covered"


def test_dataset_filters_skip_row_groups_by_float_statistics(cli_map: Path) -> None:
    (fragment,) = ds.dataset(cli_map, format="parquet").get_fragments()
    legs = pq.read_table(cli_map, columns=["l1_m"]).column("l1_m").to_numpy()
    # a float filter that no row can meet is decided from the statistics alone
    assert fragment.split_by_row_group(filter=ds.field("x_m") > 0.1000001) == []
    assert fragment.split_by_row_group(filter=ds.field("l1_m") < legs.min() * 0.999) == []
    # and one that some rows meet keeps the row group
    assert len(fragment.split_by_row_group(filter=ds.field("x_m") > 0.05)) == 1
    assert len(fragment.split_by_row_group(filter=ds.field("l1_m") <= legs.min())) == 1
