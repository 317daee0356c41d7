dnf_program(synth-animals DEPS dnf_synth)
