dnf_program(svd-compress DEPS dnf_dictionary)
