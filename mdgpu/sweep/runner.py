"""``sweep``: every combination of -var values as one Dask task, gathered into one table."""
from __future__ import annotations

import json
import os

from ..errors import MdgpuError
from . import output
from .cluster import need_distributed, open_client
from .grid import combinations, run_key
from .stats import summarize
from .task import run_one


def _save(path: str, record: dict) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(record, fh)
    os.replace(tmp, path)  # an interrupted client never leaves half a result behind


def _load(path: str):
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def task_resources(client, backend):
    """{"GPU": 1} when some worker advertises a GPU resource (``dask worker --resources GPU=1``,
    one worker per device) and the runs may use CUDA: one run per GPU at a time. Else None
    (asking for a resource no worker has would leave the task waiting forever)."""
    if backend not in ("auto", "cuda"):
        return None
    workers = client.scheduler_info().get("workers", {}).values()
    return {"GPU": 1} if any(w.get("resources", {}).get("GPU") for w in workers) else None


def sweep(input, variables: dict, client=None, workers=None, out="sweep_out", backend="auto",
          precision="double", threads=1, cluster="local", nblocks=5, plot_x=None, plot_y=None,
          resume=True, echo=print):
    """Run the script ``input`` once per combination of ``variables`` ({name: values}, values
    as ``a:b:n``, ``"v1,v2"`` or a list) on Dask and return the results table.

    ``client``: a distributed.Client, a scheduler address, or None for a new ``cluster``
    ("local": a LocalCluster of ``workers`` processes, default one per core; "slurm"/"pbs":
    dask-jobqueue). Each run uses ``backend``/``precision`` with ``threads`` numba threads, in
    its folder ``out/runs/KEY`` (KEY = sha1 of script text + variables + backend; file names
    in the script resolve there). Table: one row per run (pandas DataFrame when pandas is
    installed, else a list of dicts) with the variables, ``status``/``error``, ``executed``
    (False: the finished result of an earlier sweep, not run again when ``resume``) and, per
    thermo column of the script's last run, the block mean and ``_err`` (see mdgpu.sweep.stats).
    Written to ``out``: results.csv, results.json and plot.png (``plot_y``, default Press,
    against ``plot_x``, default the first variable). A worker that dies mid-run has its
    task rerun on another (Dask reschedules it); a run's own error is reported in its row.
    """
    if not variables:
        raise MdgpuError("a sweep needs at least one variable (-var NAME VALUES)")
    try:
        with open(input) as fh:
            text = fh.read()
    except OSError as exc:
        raise MdgpuError(f"cannot open input script {input}: {exc.strerror}") from None
    combos = combinations(variables)
    names = list(variables)
    if plot_x is not None and plot_x not in names:
        raise MdgpuError(f"plot variable {plot_x!r} is not a sweep variable ({', '.join(names)})")
    tag = f"{backend}/{precision}"
    out = os.path.abspath(out)
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    records, todo = {}, []
    for combo in combos:
        key = run_key(text, combo, tag)
        done = _load(os.path.join(runs_dir, key, "result.json")) if resume else None
        if done is not None and done.get("status") == "ok":
            records[key] = {**done, "executed": False}
            continue
        todo.append({"key": key, "variables": combo, "input_text": text, "backend": backend,
                     "precision": precision, "threads": threads, "run_dir": os.path.join(runs_dir, key)})
    if echo and len(todo) < len(combos):
        echo(f"sweep: {len(combos) - len(todo)} of {len(combos)} runs already finished in {out}, skipped")
    if todo:
        distributed = need_distributed()
        with open_client(client, cluster=cluster, workers=workers) as c:
            res = task_resources(c, backend)
            futures = {c.submit(run_one, spec, key=f"mdgpu-run-{spec['key']}", resources=res): spec
                       for spec in todo}
            for k, fut in enumerate(distributed.as_completed(futures), 1):
                spec = futures[fut]
                try:
                    rec = fut.result()
                except Exception as exc:  # the task itself was lost (e.g. its workers kept dying)
                    rec = {"key": spec["key"], "variables": spec["variables"], "status": "failed",
                           "error": f"dask: {type(exc).__name__}: {exc}".splitlines()[0], "thermo": {}}
                rec["executed"] = True
                rec["summary"] = summarize(rec["thermo"], nblocks) if rec["status"] == "ok" else {}
                os.makedirs(spec["run_dir"], exist_ok=True)
                _save(os.path.join(spec["run_dir"], "result.json"), rec)
                records[spec["key"]] = rec
                if echo:
                    what = f"ok {rec.get('wall_s', 0.0):.2f} s" if rec["status"] == "ok" else f"FAILED: {rec['error']}"
                    echo(f"sweep: [{k}/{len(todo)}] " + " ".join(f"{n}={v}" for n, v in spec["variables"].items())
                         + f": {what}")
    ordered = [records[run_key(text, combo, tag)] for combo in combos]
    for rec in ordered:
        if str(rec.get("log", "")).startswith(out + os.sep):
            rec["log"] = os.path.relpath(rec["log"], out)  # the table stays right when DIR moves
    rows = output.table_rows(ordered, names)
    meta = {"input": str(input), "variables": {n: list(dict.fromkeys(c[n] for c in combos)) for n in names},
            "backend": tag, "nblocks": nblocks,
            "averages": "rows of the script's last run after its first; mean of nblocks contiguous block "
                        "means, error = their std (ddof=1) / sqrt(nblocks)"}
    output.write_csv(rows, os.path.join(out, "results.csv"))
    output.write_json(rows, meta, os.path.join(out, "results.json"))
    y = plot_y or output.default_y(rows)
    x = plot_x or names[0]
    if y is not None:
        output.plot(rows, names, x, y, os.path.join(out, "plot.png"))
    failed = sum(r["status"] != "ok" for r in ordered)
    if echo:
        echo(f"sweep: {len(combos) - failed} of {len(combos)} runs ok; results.csv, results.json"
             + (", plot.png" if y else "") + f" in {out}")
    return output.as_table(rows)
