"""Where a sweep's tasks run: a LocalCluster (processes, one thread each) by default, a running
scheduler by address, or Slurm/PBS through dask-jobqueue (an optional extra)."""
from __future__ import annotations

import contextlib
import logging
import os

from ..errors import MdgpuError

JOBQUEUE = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}


def need_distributed():
    try:
        import distributed
    except ImportError:
        raise MdgpuError("mdgpu sweep needs dask.distributed, which is not installed: pip install 'mdgpu[sweep]'") from None
    return distributed


@contextlib.contextmanager
def open_client(client=None, cluster="local", workers=None):
    """A ``distributed.Client`` for the sweep, closed (with any cluster made here) on exit.

    ``client``: a Client (used as is, not closed), a scheduler address ("tcp://host:8786"),
    or None for a new cluster of kind ``cluster`` ("local", "slurm", "pbs") with ``workers``
    workers (local default: one per core)."""
    distributed = need_distributed()
    if client is not None and not isinstance(client, str):
        yield client
        return
    if client is not None:
        try:
            c = distributed.Client(client, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise MdgpuError(f"cannot reach the dask scheduler at {client}: {exc}") from None
        try:
            yield c
        finally:
            c.close()
        return
    if workers is not None and workers < 1:
        raise MdgpuError("--workers must be at least 1")
    if cluster == "local":
        n = workers or os.cpu_count() or 1
        # One thread per worker process: a run changes the working directory and numba's
        # threads are the run's own (--threads); processes keep the GIL out of the way.
        made = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=":0", worker_dashboard_address=":0",
                                        silence_logs=logging.ERROR)
    elif cluster in JOBQUEUE:
        try:
            import dask_jobqueue
        except ImportError:
            raise MdgpuError(f"--cluster {cluster} needs dask-jobqueue: pip install 'mdgpu[jobqueue]'") from None
        try:
            made = getattr(dask_jobqueue, JOBQUEUE[cluster])()
        except Exception as exc:  # configuration (cores, memory, queue) comes from jobqueue.yaml
            raise MdgpuError(f"cannot start the {cluster} cluster: {exc}") from None
        made.scale(jobs=workers or 1)
    else:
        raise MdgpuError(f"unknown --cluster {cluster!r}; choose from local, slurm, pbs")
    try:
        c = distributed.Client(made)
        try:
            yield c
        finally:
            c.close()
    finally:
        made.close()
