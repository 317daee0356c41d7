dnf_program(report DEPS dnf_report)
