dnf_program(mesh-sample DEPS dnf_geometry)
