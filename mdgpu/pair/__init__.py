"""Pair styles, one class per module, registered under their LAMMPS names
(``mdgpu.styles.pair_style``); :func:`mdgpu.styles.load` imports them all. Shared machinery
(argument parsing, mixing, the kernel tables) is in :mod:`._base`."""
