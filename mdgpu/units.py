"""LAMMPS's unit styles: the conversion constants and per-style defaults of its ``units`` command.

The numbers are the values LAMMPS uses (facts read from its documentation and update.cpp),
so that thermodynamics and integration in any unit style match LAMMPS's own:
``boltz`` (energy/temperature), ``mvv2e`` (mass*velocity^2 -> energy), ``ftm2v``
(force/mass*time -> velocity), ``nktv2p`` (energy/volume -> pressure), ``mv2d`` (mass/volume
-> density). ``dt`` and ``skin`` are the default timestep and neighbour skin of the style;
``femtosecond`` is one fs in the style's time unit (the run summary's Performance line),
``angstrom`` one Angstrom in its length unit (dump xtc's conversion to nm).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Units:
    name: str
    boltz: float
    mvv2e: float
    ftm2v: float
    nktv2p: float
    mv2d: float
    dt: float
    skin: float
    femtosecond: float = 1.0
    angstrom: float = 1.0


UNITS = {
    "lj": Units("lj", 1.0, 1.0, 1.0, 1.0, 1.0, 0.005, 0.3, 1.0),
    "real": Units("real", 0.0019872067, 48.88821291 * 48.88821291, 1.0 / 48.88821291 / 48.88821291,
                  68568.415, 1.0 / 0.602214129, 1.0, 2.0, 1.0),
    "metal": Units("metal", 8.617343e-5, 1.0364269e-4, 1.0 / 1.0364269e-4, 1.6021765e6,
                   1.0 / 0.602214129, 0.001, 2.0, 0.001),
    "si": Units("si", 1.3806504e-23, 1.0, 1.0, 1.0, 1.0, 1.0e-8, 0.001, 1.0e-15, 1.0e-10),
    "cgs": Units("cgs", 1.3806504e-16, 1.0, 1.0, 1.0, 1.0, 1.0e-8, 0.1, 1.0e-15, 1.0e-8),
    "electron": Units("electron", 3.16681534e-6, 1.06657236, 0.937582899, 2.94210108e13, 1.0, 0.001, 2.0, 1.0, 1.88972612),
    "micro": Units("micro", 1.3806504e-8, 1.0, 1.0, 1.0, 1.0, 2.0, 0.1, 1.0e-9, 1.0e-4),
    "nano": Units("nano", 0.013806504, 1.0, 1.0, 1.0, 1.0, 0.00045, 0.1, 1.0e-6, 0.1),
}

LJ = UNITS["lj"]
