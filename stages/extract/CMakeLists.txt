dnf_program(extract DEPS dnf_meshing dnf_dictionary dnf_nn)
