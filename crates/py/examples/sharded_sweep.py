"""A workspace map in shards, one process per shard, concatenated with polars.

For Dask, `stewart_vib.dask.sweep_to_parquet` does this and writes the files; the same
pattern fits Ray: a `Platform` pickles, each task sweeps its contiguous block of pose ids
(`shard="K/N"`, as the CLI's `--shard`), and the shards of one grid concatenate to the whole
sweep in pose-id order.

    python crates/py/examples/sharded_sweep.py
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import polars as pl

import stewart_vib as sv

GRID = "x=-0.1:0.1:41,y=-0.1:0.1:41,yaw=-10:10:5"
SHARDS = 4


def run_shard(platform: sv.Platform, k: int) -> pl.DataFrame:
    # one thread per task: the processes are the parallelism here
    return pl.DataFrame(platform.sweep(GRID, shard=(k, SHARDS), threads=1))


def main() -> None:
    platform = sv.Platform.default()
    with ProcessPoolExecutor(max_workers=2) as pool:
        parts = list(pool.map(run_shard, [platform] * SHARDS, range(1, SHARDS + 1)))
    df = pl.concat(parts)
    reachable = df.filter(pl.col("reachable"))
    print(f"{df.height} poses, {reachable.height} reachable, {reachable['overdamped'].mean():.1%} of them over-damped")
    worst = reachable.sort("xi_req_s", descending=True).head(1)
    print("needs the most damping:", worst.select("x_m", "y_m", "yaw_deg", "xi_req_s").to_dicts()[0])


if __name__ == "__main__":
    main()
