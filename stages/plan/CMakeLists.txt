dnf_program(plan DEPS dnf_plan)
