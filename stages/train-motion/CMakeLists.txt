dnf_program(train-motion DEPS dnf_diffusion)
