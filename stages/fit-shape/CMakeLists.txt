dnf_program(fit-shape DEPS dnf_nn)
