units lj
atom_style atomic
lattice fcc 0.8442
region b block 0 2 0 2 0 2
create_box 1 b
create_atoms 1 box
mass 1 1.0
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
velocity all create 1.0 87287 loop geom
fix 1 all nve
compute pe all pe/atom
compute ke all ke/atom
compute st all stress/atom NULL
variable a atom vx
thermo_style custom step v_a
run 0
