dnf_program(render DEPS dnf_render dnf_geometry)
