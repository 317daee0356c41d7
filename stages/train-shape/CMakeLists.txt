dnf_program(train-shape DEPS dnf_diffusion)
