from dask.distributed import Client, LocalCluster

from stewart_vib.dask import sweep_to_parquet

GRID = "x=-0.15:0.15:31,y=-0.15:0.15:31,z=0.5:0.75:6,yaw=-10:10:11"

if __name__ == "__main__":  # the workers are processes: they import this file
    # on a cluster: Client("tcp://scheduler:8786"), and a folder every worker can write to
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster,
        Client(cluster) as client,
    ):
        summary = sweep_to_parquet(client, "maps/dask", GRID, overwrite=True)
    print(summary)  # what one `stewart-sweep --grid $GRID` run prints (without its timing line)
