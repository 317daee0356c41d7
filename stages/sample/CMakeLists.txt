dnf_program(sample DEPS dnf_diffusion)
