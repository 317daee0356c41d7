dnf_program(sdf-bake DEPS dnf_geometry)
