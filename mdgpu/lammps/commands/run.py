"""``run`` and ``reset_timestep``."""
from __future__ import annotations

from ...errors import MdgpuError, NotSupportedError
from ...parse import BIGINT_MAX, INT_MAX, bigint
from .common import _check_args, _int, _yesno


def _timespec_seconds(spec):
    """LAMMPS's timespec2seconds: off | SS | MM:SS | HH:MM:SS (fields may be fractional);
    -1 for off, None when a field is not a number."""
    if spec in ("off", "unlimited"):
        return -1.0
    vals = []
    for part in spec.split(":")[:3]:
        try:
            vals.append(float(part))
        except ValueError:
            return None
    if len(vals) == 3:
        return (vals[0] * 60.0 + vals[1]) * 60.0 + vals[2]
    if len(vals) == 2:
        return vals[0] * 60.0 + vals[1]
    return vals[0]


class RunCommands:
    _timer_style, _timer_mode = "normal", "nosync"

    def cmd_timer(self, args):
        """``timer [off|loop|normal|full] [sync|nosync] [timeout T] [every N]``: the timeout
        is LAMMPS's wall-clock limit (mdgpu.timeout); the styles and modes only change what
        this message reports (mdgpu's timing breakdown is always the normal one)."""
        limit = every = None
        k = 0
        while k < len(args):
            key = args[k]
            if key in ("off", "loop", "normal", "full"):
                self._timer_style = key
            elif key in ("sync", "nosync"):
                self._timer_mode = key
            elif key in ("timeout", "every"):
                if k + 1 >= len(args):
                    raise MdgpuError(f"Illegal timer {key} command: missing argument(s)")
                k += 1
                if key == "timeout":
                    limit = _timespec_seconds(args[k])
                    if limit is None or (limit < 0 and args[k] not in ("off", "unlimited")):
                        raise MdgpuError("Illegal timeout time: timeout")
                else:
                    try:
                        every = int(args[k])
                    except ValueError:
                        every = 0
                    if every <= 0:
                        raise MdgpuError("Illegal timer every frequency: every")
            else:
                raise MdgpuError(f"Unknown timer keyword {key}")
            k += 1
        t = self.sim.timeout
        t.set(limit, every)
        shown = "off"
        if t.limit >= 0.0:
            s = int(t.limit)
            shown = f"{s // 3600:02d}:{s // 60 % 60:02d}:{s % 60:02d}"
        self.out.print(f"New timer settings: style={self._timer_style}  mode={self._timer_mode}  timeout={shown}")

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
