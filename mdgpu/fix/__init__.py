"""Fix styles, one class per module, registered under their LAMMPS names
(``mdgpu.styles.fix_style``); ``mdgpu.styles.lookup("fix", name)`` finds them."""
