dnf_program(evaluate DEPS dnf_metrics dnf_formats)
