# Dask settings for the scheduler and the workers that run truckmpc's tasks (docs/sweeps.md,
# "Dask" and "Throughput"): start `dask-scheduler`, `dask-worker` and `truckmpc sweep` with
# DASK_CONFIG=<this folder> in their environment. tools/sweep_throughput.py measures with it.
# Each value is one of Dask's documented settings (distributed-schema.yaml); each cuts CPU that a
# machine without a spare core takes from the runs.
distributed:
  worker:
    profile:
      # Dask's statistical profiler samples every worker thread every 10 ms (default on).
      enabled: false
    memory:
      # The check of the spill/pause/terminate thresholds, in the worker and its nanny
      # (default 100ms); a run's memory is tens of MB.
      monitor-interval: 1s
  admin:
    tick:
      # The event-loop health check of every Dask process (default 20ms); it only warns about
      # a blocked event loop.
      interval: 200ms
    system-monitor:
      # The CPU/memory/network/disk statistics of every Dask process, for the dashboard
      # (default 500ms).
      interval: 5s
