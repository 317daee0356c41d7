dnf_program(extract DEPS dnf_dictionary)
