"""Python-first set-ups for the common cases, as the LAMMPS commands they stand for.

Each builder writes the input a LAMMPS user would write (``*_script``) and runs it through
the script front end, so the state it gives is the equivalent script's, bit for bit, and
``sim.command`` can change it afterwards in LAMMPS's terms.
"""
from __future__ import annotations

from .errors import MdgpuError
from .simulation import Simulation

ENSEMBLES = ("nve", "nvt", "langevin")


def lj_fluid_script(cells: int = 5, density: float = 0.8442, temperature: float = 1.44,
                    seed: int = 87287, cutoff: float = 2.5, dt: float = 0.005, thermo: int = 50,
                    ensemble: str = "nve", tdamp: float = 0.5) -> str:
    """The LAMMPS commands of an fcc-started LJ fluid (lj units, mass 1, epsilon = sigma = 1):
    ``cells``^3 unit cells (4 cells^3 atoms) at reduced ``density``, velocities at
    ``temperature`` from ``seed``, cut-off ``cutoff`` (sigma), timestep ``dt`` (tau), thermo
    every ``thermo`` steps, ``ensemble`` nve | nvt (Nose-Hoover, ``tdamp`` tau) | langevin."""
    if ensemble not in ENSEMBLES:
        raise MdgpuError(f"ensemble must be one of {', '.join(ENSEMBLES)}, got {ensemble!r}")
    for name, value in (("cells", cells), ("seed", seed), ("thermo", thermo)):
        if isinstance(value, bool) or not isinstance(value, int) or value < (0 if name == "thermo" else 1):
            raise MdgpuError(f"{name} must be a positive integer, got {value!r}")
    for name, value in (("density", density), ("temperature", temperature), ("cutoff", cutoff),
                        ("dt", dt), ("tdamp", tdamp)):
        if not isinstance(value, (int, float)) or not value > 0:
            raise MdgpuError(f"{name} must be a positive number, got {value!r}")
    integrator = {"nve": "fix 1 all nve",
                  "nvt": f"fix 1 all nvt temp {temperature!r} {temperature!r} {tdamp!r}",
                  "langevin": f"fix 1 all nve\nfix 2 all langevin {temperature!r} {temperature!r} {tdamp!r} {seed}"}
    return f"""units lj
atom_style atomic
lattice fcc {density!r}
region box block 0 {cells} 0 {cells} 0 {cells}
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create {temperature!r} {seed} loop geom
pair_style lj/cut {cutoff!r}
pair_coeff 1 1 1.0 1.0 {cutoff!r}
neighbor 0.3 bin
neigh_modify delay 0 every 20 check no
timestep {dt!r}
{integrator[ensemble]}
thermo {thermo}
"""


def lj_fluid(backend: str = "auto", precision: str = "double", threads: int | None = None,
             screen: bool = False, log: str | None = None, **settings) -> Simulation:
    """A set-up (not yet run) LJ fluid Simulation; ``settings`` as :func:`lj_fluid_script`."""
    return Simulation.from_string(lj_fluid_script(**settings), backend=backend, precision=precision,
                                  threads=threads, screen=screen, log=log)
