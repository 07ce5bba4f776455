"""Computes: one class per LAMMPS compute style, one module each (see mdgpu.styles)."""
