dnf_program(anim-info DEPS dnf_geometry)
