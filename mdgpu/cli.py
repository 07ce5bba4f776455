"""Command line: LAMMPS's own switches (``mdgpu -in in.lj ...``, see mdgpu.lmp_cli), or
``mdgpu run INPUT [-var NAME VALUE...] [--log FILE|none] [--screen none]
[--backend auto|reference|cpu|cuda] [--precision double|mixed|single] [--threads N]``;
``mdgpu run INPUT --engine lammps [--np N] [--lmp PATH] [-sf omp|gpu|kk|opt] [--check N]``;
``mdgpu sweep INPUT -var NAME VALUES ... [--scheduler ADDRESS | --cluster local|slurm|pbs]
[--workers N] [--out DIR]``."""
from __future__ import annotations

import argparse
import os
import sys

from .errors import MdgpuError


def _parser():
    p = argparse.ArgumentParser(prog="mdgpu", description="Lennard-Jones MD from LAMMPS input scripts")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a LAMMPS input script")
    r.add_argument("input", help="LAMMPS input script")
    r.add_argument("-var", "-v", dest="var", nargs="+", action="append", metavar=("NAME", "VALUE"),
                   default=[], help="define an index variable, as LAMMPS's -var")
    r.add_argument("--log", "-log", default=None, help="log file, or none (default log.mdgpu; log.lammps with --engine lammps)")
    r.add_argument("--screen", "-screen", default=None, help="none: print nothing to the screen")
    r.add_argument("--backend", default="auto", help="auto (cuda if a GPU is usable, else cpu), reference, cpu, cuda")
    r.add_argument("--precision", default="double", help="double, mixed or single")
    r.add_argument("--threads", type=int, default=None, help="CPU threads (default: all cores)")
    r.add_argument("--max-memory", default=None, metavar="SIZE",
                   help="refuse runs estimated to need more memory (e.g. 8G; default: what is available)")
    r.add_argument("--engine", choices=("mdgpu", "lammps"), default="mdgpu",
                   help="lammps: run the script in LAMMPS itself (mpiexec -n NP lmp -in INPUT)")
    r.add_argument("--np", type=int, default=1, help="--engine lammps: MPI ranks (default 1)")
    r.add_argument("--lmp", default=None, help="--engine lammps: LAMMPS executable (default: this environment's lmp)")
    r.add_argument("-sf", "--suffix", default=None, help="--engine lammps: style suffix omp, gpu, kk or opt")
    r.add_argument("--data", default="final.data", help="--engine lammps: final write_data file, or none")
    r.add_argument("--check", type=int, default=None, metavar="N",
                   help="--engine lammps: first run the first N steps in both engines; refuse if the rows differ")
    r.add_argument("--mdgpu-var", nargs="+", action="append", default=[], metavar=("NAME", "VALUE"),
                   help="--check: a variable for mdgpu only (to plant a difference)")
    s_ = sub.add_parser("sweep", help="run an input once per combination of variable values, on Dask")
    s_.add_argument("input", help="LAMMPS input script")
    s_.add_argument("-var", "-v", dest="var", nargs="+", action="append", metavar=("NAME", "VALUES"), default=[],
                    help="sweep variable: VALUES as a:b:n (n evenly spaced, ends included) or v1,v2,...")
    where = s_.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, help="address of a running dask scheduler (tcp://host:8786)")
    where.add_argument("--cluster", default="local", help="local (default), slurm or pbs (needs dask-jobqueue)")
    s_.add_argument("--workers", type=int, default=None, help="workers to start (local default: one per core)")
    s_.add_argument("--out", default="sweep_out", help="output folder (default sweep_out)")
    s_.add_argument("--backend", default="auto", help="backend of each run (default auto)")
    s_.add_argument("--precision", default="double", help="double, mixed or single")
    s_.add_argument("--threads", type=int, default=1, help="numba threads per run (default 1)")
    s_.add_argument("--blocks", type=int, default=5, help="blocks for the means' standard errors (default 5)")
    s_.add_argument("--plot", default=None, metavar="COLUMN", help="thermo column plotted (default Press)")
    s_.add_argument("--plot-x", default=None, metavar="NAME", help="variable on the plot's x axis (default the first)")
    s_.add_argument("--no-resume", action="store_true", help="run every combination again")
    v = sub.add_parser("validate", help="run an input in LAMMPS and mdgpu and compare", add_help=False)
    v.add_argument("rest", nargs=argparse.REMAINDER)
    b = sub.add_parser("bench", help="speed against error, side by side with LAMMPS", add_help=False)
    b.add_argument("rest", nargs=argparse.REMAINDER)
    return p


def _vars(entries, flag="-var"):
    variables = {}
    for entry in entries:
        if len(entry) < 2:
            raise MdgpuError(f"{flag} {entry[0]} needs a value")
        variables[entry[0]] = entry[1:]
    return variables


def _run_lammps(args, variables):
    from .lammps_engine import check_engines, run_lammps
    if not os.path.isfile(args.input):
        raise MdgpuError(f"cannot open input script {args.input}: no such file")
    if args.check is not None:
        ok, said = check_engines(args.input, args.check, variables, _vars(args.mdgpu_var, "--mdgpu-var"),
                                 backend="cpu" if args.backend == "auto" else args.backend,
                                 precision=args.precision, threads=args.threads, nprocs=args.np,
                                 lmp=args.lmp, suffix=args.suffix)
        if not ok:
            raise MdgpuError("\n".join(said))
        print(said, flush=True)
    log = "log.lammps" if args.log is None else args.log
    res = run_lammps(args.input, args.np, args.lmp, args.suffix, variables, log=None if log == "none" else log,
                     data=None if args.data == "none" else args.data, screen=args.screen is None)
    print(res.summary())
    return res.returncode


def _sweep(args):
    from .sweep import sweep
    if args.threads < 1:
        raise MdgpuError("--threads must be at least 1")
    table = sweep(args.input, _vars(args.var), client=args.scheduler, cluster=args.cluster, workers=args.workers,
                  out=args.out, backend=args.backend, precision=args.precision, threads=args.threads,
                  nblocks=args.blocks, plot_x=args.plot_x, plot_y=args.plot, resume=not args.no_resume)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    return 0 if all(r["status"] == "ok" for r in rows) else 1


def _run(args):
    from .lammps.script import run_script
    from .memory import parse_size
    variables = _vars(args.var)
    if args.engine == "lammps":
        return _run_lammps(args, variables)
    if args.check is not None:
        raise MdgpuError("--check needs --engine lammps")
    if args.screen not in (None, "none"):
        raise MdgpuError("--screen takes only 'none'")
    if args.threads is not None and args.threads < 1:
        raise MdgpuError("--threads must be at least 1")
    if os.path.isdir(args.input):
        raise MdgpuError(f"cannot open input script {args.input}: is a directory")
    if not os.path.isfile(args.input):
        raise MdgpuError(f"cannot open input script {args.input}: no such file")
    log = None if args.log == "none" else (args.log or "log.mdgpu")
    max_memory = None if args.max_memory is None else parse_size(args.max_memory)
    sim = run_script(args.input, variables=variables, backend=args.backend, precision=args.precision,
                     threads=args.threads, screen=args.screen is None, log=log, max_memory=max_memory)
    sim.close()
    return getattr(sim, "quit_status", 0)  # `quit N` in the script


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    from . import errors, signals
    # An unexpected exception leaves its traceback in a file; SIGTERM/SIGHUP/SIGINT close every
    # output on whole records, then exit. Both only for this call (tests call main in-process).
    crash, errors.CRASH_REPORTS = errors.CRASH_REPORTS, True
    previous = signals.install()
    try:
        return _main(argv)
    finally:
        errors.CRASH_REPORTS = crash
        signals.restore(previous)


def _main(argv) -> int:
    from . import lmp_cli
    if lmp_cli.looks_like_lmp(argv):  # lmp's own command line: mdgpu -in in.lj, mdgpu < in.lj
        return _report_errors(lambda: lmp_cli.main(argv))
    if argv[:1] in (["bench"], ["validate"]):  # REMAINDER takes no leading --option: dispatch directly
        args = argparse.Namespace(command=argv[0], rest=argv[1:])
    else:
        args = _parser().parse_args(argv)
    return _report_errors(lambda: _dispatch(args))


def _error_line(text):
    """``ERROR: text`` on its own line of the screen (stderr), after whatever was printed."""
    try:
        # A progress bar leaves the cursor on its own line: clear it first.
        from tqdm import tqdm
        for bar in list(getattr(tqdm, "_instances", ())):
            bar.close()
    except Exception:
        pass
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    try:
        sys.stderr.write(f"ERROR: {text}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _report_errors(call) -> int:
    from .errors import InputError, internal_error_line
    from .signals import Interrupted, Terminated
    try:
        return call()
    except InputError as exc:
        _error_line(str(exc))
        return 1
    except MdgpuError as exc:
        _error_line(f"mdgpu: {exc}")  # not located in a script
        return 1
    except (Interrupted, Terminated) as exc:  # SIGINT, SIGTERM, SIGHUP: the runner named the line and the step
        _error_line(str(exc))
        return exc.exit_code
    except KeyboardInterrupt:
        _error_line("mdgpu: interrupted")
        return 130
    except BrokenPipeError:
        # The reader went away (mdgpu ... | head): stop quietly as a Unix tool does on SIGPIPE;
        # the log file is closed normally by the run's own clean-up.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as exc:  # a bug: one line for the user, the traceback in a file
        _error_line(internal_error_line(exc))
        return 1


def _dispatch(args) -> int:
    if args.command == "run":
        return _run(args)
    if args.command == "sweep":
        return _sweep(args)
    if args.command == "validate":
        from .validate.cli import main as validate_main
        return validate_main(args.rest)
    if args.command == "bench":
        from .bench.cli import main as bench_main
        return bench_main(args.rest)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
