"""Page checksums: the CLI's maps and certify's cells carry the CRC-32 that pyarrow's
``page_checksum_verification`` checks (pyarrow computes it on its own); a bit flipped in any
column's pages fails pyarrow's check and ``read_map``, which names the file, the column and
the row group; files pyarrow writes with ``write_page_checksum`` (as ``stewart_vib.dask``
does) pass ``stewart-sweep verify``."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from test_columns import sweep_binary

import stewart_vib as sv

GRID = "x=-0.15:0.15:25,y=-0.15:0.15:25,z=0.58"  # 625 poses, some unreachable


def flip(src: Path, dst: Path, at: int, bit: int = 2) -> Path:
    b = bytearray(src.read_bytes())
    b[at] ^= 1 << bit
    dst.write_bytes(bytes(b))
    return dst


def chunk_ends(path: Path) -> list[tuple[str, int, int]]:
    """(column, row group, the last byte of its chunk: page data) of every column chunk."""
    md = pq.read_metadata(path)
    out = []
    for g in range(md.num_row_groups):
        for j in range(md.num_columns):
            c = md.row_group(g).column(j)
            start = c.dictionary_page_offset if c.has_dictionary_page else c.data_page_offset
            out.append((c.path_in_schema, g, start + c.total_compressed_size - 1))
    return out


def test_cli_maps_verify_in_pyarrow_and_damage_is_named(tmp_path):
    m = tmp_path / "map.parquet"
    subprocess.run([str(sweep_binary()), "--grid", GRID, "-q", "--out", str(m)], check=True)
    good = pq.read_table(m, page_checksum_verification=True)
    assert good.equals(pq.read_table(m))
    r = sv.read_map(m)
    assert r.to_arrow().equals(sv.sweep(GRID).to_arrow())
    ends = chunk_ends(m)
    assert len(ends) == len(good.column_names)
    for column, group, at in ends:
        bad = flip(m, tmp_path / f"bad-{column}.parquet", at)
        with pytest.raises(OSError, match="CRC checksum verification failed"):
            pq.read_table(bad, page_checksum_verification=True)
        with pytest.raises(sv.StewartError, match=rf"bad-{column}\.parquet.*column {column}, row group {group}"):
            sv.read_map(bad)


def test_a_damaged_shard_is_named_by_read_map(tmp_path):
    for k in (1, 2, 3):
        out = tmp_path / f"shard-{k}.parquet"
        subprocess.run([str(sweep_binary()), "--grid", GRID, "-q", "--shard", f"{k}/3", "--out", str(out)], check=True)
    assert sv.read_map(tmp_path / "shard-*.parquet").to_arrow().equals(sv.sweep(GRID).to_arrow())
    shard = tmp_path / "shard-2.parquet"
    column, group, at = next(e for e in chunk_ends(shard) if e[0] == "xi_req_s")
    flip(shard, shard, at, 5)
    with pytest.raises(sv.StewartError, match=rf"shard-2\.parquet.*column xi_req_s, row group {group}"):
        sv.read_map(tmp_path / "shard-*.parquet")


def test_certify_cells_verify_in_pyarrow(tmp_path):
    cells = tmp_path / "cells.parquet"
    box = "x=-0.05:0.05,y=-0.05:0.05,yaw=-5:5"
    subprocess.run([str(sweep_binary()), "certify", "--box", box, "--out", str(cells)], check=True, capture_output=True)
    t = pq.read_table(cells, page_checksum_verification=True)
    assert t.num_rows > 0 and set(t.column("status").to_pylist()) <= {"certified", "unreachable", "open"}
    # the keys on the Arrow schema too, as the sweep's maps have them
    assert b"stewart_vib.certificate" in t.schema.metadata and b"stewart_vib.platform" in t.schema.metadata
    for column, _, at in chunk_ends(cells):
        with pytest.raises(OSError, match="CRC checksum verification failed"):
            pq.read_table(flip(cells, tmp_path / f"bad-{column}.parquet", at), page_checksum_verification=True)


def test_pyarrow_checksums_pass_the_cli_verify(tmp_path):
    """What ``stewart_vib.dask`` writes (pyarrow, ``write_page_checksum=True``): the CLI's
    own page walk computes the same CRC-32; without checksums a file is refused."""
    p = sv.Platform.default()
    for k in (1, 2):
        t = sv.sweep_table(GRID, platform=p, shard=f"{k}/2")
        pq.write_table(t, tmp_path / f"part-{k}.parquet", write_page_checksum=True)
    run = subprocess.run([str(sweep_binary()), "verify", str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert [line.split()[0] for line in run.stdout.splitlines()] == ["ok", "ok", "ok"]
    plain = tmp_path / "plain" / "map.parquet"
    plain.parent.mkdir()
    pq.write_table(sv.sweep_table(GRID, platform=p), plain)
    run = subprocess.run([str(sweep_binary()), "summary", str(plain)], capture_output=True, text=True)
    assert run.returncode == 1 and "has no checksum" in run.stderr, run.stderr
