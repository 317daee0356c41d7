# Resources per pipeline stage for pipelines/slurm/submit.sh. Override any of them in the
# environment (e.g. DNF_MEM_fields=64G DNF_GPUS_priors=1 DNF_TASKS_priors=4 pipelines/slurm/submit.sh ...).
# Stages: samples (per-sequence array), fields, dicts, priors, generate.
: "${DNF_PARTITION:=}"          # empty = the cluster's default partition
: "${DNF_CPUS_samples:=2}"  "${DNF_MEM_samples:=4G}"  "${DNF_TIME_samples:=00:30:00}"
: "${DNF_CPUS_fields:=2}"   "${DNF_MEM_fields:=8G}"   "${DNF_TIME_fields:=24:00:00}"
: "${DNF_CPUS_dicts:=2}"    "${DNF_MEM_dicts:=8G}"    "${DNF_TIME_dicts:=24:00:00}"
: "${DNF_CPUS_priors:=2}"   "${DNF_MEM_priors:=8G}"   "${DNF_TIME_priors:=48:00:00}"
: "${DNF_CPUS_generate:=2}" "${DNF_MEM_generate:=8G}" "${DNF_TIME_generate:=04:00:00}"
# Data-parallel ranks (Slurm tasks) of the training stages: fit-shape/fit-motion (fields),
# svd-compress (dicts), train-shape/train-motion (priors). With more than 1, the job asks for
# that many tasks (CPUs and memory per task as above) and runs the trainer under srun; the ranks
# find each other from Slurm's environment (docs/pipeline.md).
: "${DNF_TASKS_fields:=1}" "${DNF_TASKS_dicts:=1}" "${DNF_TASKS_priors:=1}"
# GPUs per task (0 = none); --gpus-per-task with several tasks, else --gres=gpu:N. The programs
# pick CUDA with --device auto.
: "${DNF_GPUS_samples:=0}" "${DNF_GPUS_fields:=0}" "${DNF_GPUS_dicts:=0}" "${DNF_GPUS_priors:=0}" "${DNF_GPUS_generate:=0}"
