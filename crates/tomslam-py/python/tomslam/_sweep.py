"""Sweeps on a Dask cluster (or serially): one task per run, merged in the sweep's order."""

from typing import Any, Dict, List, Mapping, Optional

from . import _native


def run_key(key: Mapping[str, Any], spec: str, base_dir: str) -> Dict[str, Any]:
    """Runs one sweep run: what a worker executes. Module-level, and its arguments are plain
    text and dicts, so a task pickles; ``spec`` and ``base_dir`` come from
    :func:`tomslam.sweep_source`."""
    return _native.sweep_run_one(spec, key, base_dir)


def sweep(
    spec: Any,
    client: Any = None,
    out: Any = None,
    *,
    base_dir: Any = None,
) -> Dict[str, Any]:
    """Runs a sweep, as ``tomslam sweep SPEC --out OUT`` does, on a Dask cluster or here.

    ``spec`` is the path of a sweep spec file or its TOML text (relative scenario and law
    files are found next to the file, or in ``base_dir``). With a ``dask.distributed``
    ``client``, every run is one task (``client.map`` of :func:`run_key` over the runs'
    keys, with the spec's text, so nothing but text travels and workers need no spec file;
    relative scenario files must be readable at the same absolute path on the workers); the
    records are gathered and merged in the sweep's fixed order. Without a client the runs
    run one after another in this process. Every run's record depends only on its key, so
    the result is the same — with ``out``, the folder's files have the same bytes as the
    command line's — however the runs were spread out.

    Returns the merged result: ``manifest``, ``records`` (in run order), ``summary`` (one
    row per scenario variant × controller), ``summary_md`` (summary.md's text) and
    ``files`` (the paths written into ``out``, or None).

    On a Slurm cluster, ``dask-jobqueue`` gives the client::

        from dask.distributed import Client
        from dask_jobqueue import SLURMCluster
        import tomslam

        cluster = SLURMCluster(cores=1, processes=1, memory="2GB", walltime="01:00:00")
        cluster.scale(jobs=32)  # 32 Slurm jobs, one single-threaded worker each
        with Client(cluster) as client:
            result = tomslam.sweep("sweeps/example.toml", client=client, out="sweep-out")
        print(result["summary_md"])

    (The ``tomslam`` package must be installed in the workers' Python environment.)
    """
    text, base = _native.sweep_source(spec, base_dir)
    if out is not None:
        # As `tomslam sweep` checks --out: before any run, against the spec and its files.
        _native.sweep_check_out(spec, out, base_dir=base_dir)
    keys: List[Dict[str, Any]] = _native.sweep_runs(text, base)
    if client is None:
        records = [_native.sweep_run_one(text, k, base) for k in keys]
    else:
        futures = client.map(run_key, keys, spec=text, base_dir=str(base))
        records = client.gather(futures)
    if out is None:
        return _native.sweep_merge(_native.sweep_manifest(text, base), list(records))
    return _native.sweep_merge(spec, list(records), out, base_dir=base_dir)
