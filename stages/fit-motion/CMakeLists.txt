dnf_program(fit-motion DEPS dnf_nn)
