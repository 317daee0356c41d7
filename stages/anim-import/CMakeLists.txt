dnf_program(anim-import DEPS dnf_synth dnf_geometry)
