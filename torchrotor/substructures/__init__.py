"""One module per substructure, each turning its energies into matrices on the shaft basis:
the shaft (Timoshenko beam: bending, shear, rotary inertia), the disks (rigid-body terms on
the shaft, plate blocks and their coupling) and the bearings.  docs/theory.md derives them."""
