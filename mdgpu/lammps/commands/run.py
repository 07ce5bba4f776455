"""``run`` and ``reset_timestep``."""
from __future__ import annotations

from ...errors import MdgpuError, NotSupportedError
from ...parse import BIGINT_MAX, INT_MAX, bigint
from .common import _check_args, _int, _yesno


class RunCommands:
    def cmd_reset_timestep(self, args):
        _check_args(args, 1, "reset_timestep N")
        n = bigint(args[0], "timestep")
        if n < 0:
            raise MdgpuError(f"timestep must not be negative, got {n}")
        if len(args) > 1:
            raise NotSupportedError(f"reset_timestep keyword {args[1]} is not supported by mdgpu")
        self.sim.step = n

    def cmd_run(self, args):
        _check_args(args, 1, "run N [upto] [start N] [stop N] [pre yes|no] [post yes|no] [every M cmd ...]")
        self._need_box()
        n = bigint(args[0], "number of steps")
        k = 1
        upto = False
        start = stop = None
        post = True
        every, commands = 0, []
        while k < len(args):
            key = args[k]
            if key == "upto":
                upto = True
                k += 1
                continue
            if key == "every":
                # every M takes all remaining words as commands (NULL alone: none)
                if k + 2 >= len(args):
                    raise MdgpuError("missing values for run keyword every (every M cmd ... | every M NULL)")
                every = _int(args[k + 1], "run every")
                if every <= 0:
                    raise MdgpuError(f"run every must be a positive integer, got {every}")
                commands = args[k + 2:]
                if commands == ["NULL"]:
                    commands = []
                break
            if key in ("pre", "post", "start", "stop"):
                if k + 1 >= len(args):
                    raise MdgpuError(f"missing value for run keyword {key}")
                if key == "pre":
                    _yesno(args[k + 1], key)  # set-up is always complete in mdgpu: same result
                elif key == "post":
                    post = _yesno(args[k + 1], key)
                elif key == "start":
                    start = bigint(args[k + 1], "start step")
                else:
                    stop = bigint(args[k + 1], "stop step")
                k += 2
                continue
            raise MdgpuError(f"unknown run keyword {key}")
        if upto:
            n = n - self.sim.step
            if n < 0:
                raise MdgpuError("run upto a step before the current one")
        elif n < 0:
            raise MdgpuError(f"number of steps must not be negative, got {n}")
        if n > INT_MAX:
            # LAMMPS reads N as a bigint and refuses a run longer than a 32-bit int
            raise MdgpuError(f"Invalid run command N value: {args[0]}")
        if self.sim.step + n > BIGINT_MAX:
            raise MdgpuError("Too many timesteps")
        if start is not None and start < 0 or stop is not None and stop < 0:
            raise MdgpuError("run start and stop must not be negative")
        if self.skip_runs:
            n = 0
        if not every:
            self.sim.run(n, start=start, stop=stop, post=post)
            return
        if stop is not None and stop < self.sim.step + n:
            raise MdgpuError(f"run stop {stop} is before the last step of the run ({self.sim.step + n})")
        # LAMMPS: chunks of M steps (at least one run, also for N = 0), each its own run with
        # start/stop defaulting to the chunk's ends; the commands run after every chunk.
        left, first = n, True
        while left > 0 or first:
            chunk = min(left, every)
            self.sim.run(chunk, start=start, stop=stop, post=post or left <= chunk)
            if commands:
                # LAMMPS runs these still inside the run (whichflag set) after clearing the
                # computes' invocation flags: a keyword read here is evaluated afresh.
                for comp in self.sim.computes.values():
                    comp.clear()
                self.sim.running = True
                try:
                    for text in commands:
                        self.run_script_line(text)
                finally:
                    self.sim.running = False
            left -= chunk
            first = False

    def run_script_line(self, text):
        """Execute one input line (set by the script runner; run every's commands)."""
        raise MdgpuError("run every needs the script runner to execute its commands")
