dnf_program(compare-runs DEPS dnf_metrics)
