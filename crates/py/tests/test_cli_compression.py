"""The CLI's ``--compression`` codecs as other readers see them: every codec writes the map
the zstd one is, cell for cell (floats bit for bit, nulls in the same places), read back by
pyarrow and by DuckDB."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest
from test_columns import sweep_binary

# x and yaw cross zero; z = 0.9 m is beyond the stroke (unreachable rows, nulls)
GRID = "x=-0.1:0.1:5,y=-0.1:0.1:3,z=0.55:0.9:4,yaw=-10:10:3"

# --compression and the codec pyarrow names in the column chunks' metadata (Arrow reads
# and writes Parquet's LZ4_RAW as "LZ4")
CODECS = {"zstd": "ZSTD", "lz4": "LZ4", "snappy": "SNAPPY", "none": "UNCOMPRESSED"}


@pytest.fixture(scope="module")
def maps(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("compression")
    out = {}
    for codec in CODECS:
        path = folder / f"{codec}.parquet"
        subprocess.run(
            [str(sweep_binary()), "--grid", GRID, "--columns", "all", "--quiet"]
            + ["--compression", codec, "--out", str(path)],
            check=True,
            capture_output=True,
        )
        out[codec] = path
    return out


def assert_same(got: pa.Table, want: pa.Table, what: str) -> None:
    """Equal schemas (names, types) and cells: nulls in the same places, floats bit for bit."""
    assert got.column_names == want.column_names, what
    assert got.num_rows == want.num_rows, what
    nulls = 0
    for name in want.column_names:
        a, b = got.column(name).combine_chunks(), want.column(name).combine_chunks()
        assert a.type == b.type, f"{what}: {name}"
        assert a.is_null().equals(b.is_null()), f"{what}: nulls of {name}"
        nulls += b.null_count
        if pa.types.is_floating(b.type):
            bits = [np.asarray(pc.fill_null(x, 0.0)).view(np.uint64) for x in (a, b)]
            assert np.array_equal(bits[0], bits[1]), f"{what}: bits of {name}"
        else:
            assert a.equals(b), f"{what}: {name}"
    assert nulls > 0, "the map has unreachable poses (nulls)"


@pytest.mark.parametrize("codec", CODECS)
def test_every_codec_is_in_every_column_chunk(maps: dict[str, Path], codec: str) -> None:
    md = pq.read_metadata(maps[codec])
    seen = {md.row_group(g).column(j).compression for g in range(md.num_row_groups) for j in range(md.num_columns)}
    assert seen == {CODECS[codec]}, seen


@pytest.mark.parametrize("codec", CODECS)
def test_pyarrow_reads_every_codec_as_the_zstd_map(maps: dict[str, Path], codec: str) -> None:
    zstd = pq.read_table(maps["zstd"])
    got = pq.read_table(maps[codec])
    assert_same(got, zstd, f"pyarrow, --compression {codec}")
    # the schema and its metadata (the sweep's, on the Arrow schema) too
    assert got.schema.equals(zstd.schema, check_metadata=True)
    assert pq.read_metadata(maps[codec]).metadata == pq.read_metadata(maps["zstd"]).metadata


@pytest.mark.parametrize("codec", CODECS)
def test_duckdb_reads_every_codec_as_the_zstd_map(maps: dict[str, Path], codec: str) -> None:
    import duckdb

    def read(path: Path) -> pa.Table:
        return duckdb.sql(f"SELECT * FROM read_parquet('{path}') ORDER BY pose_id").to_arrow_table()

    zstd = read(maps["zstd"])
    assert_same(read(maps[codec]), zstd, f"DuckDB, --compression {codec}")
    # and DuckDB's zstd map is pyarrow's (the same cells, whichever reader)
    assert_same(zstd, pq.read_table(maps["zstd"]), "DuckDB against pyarrow")
