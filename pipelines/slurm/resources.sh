# Resources per pipeline stage for pipelines/slurm/submit.sh. Override any of them in the
# environment (e.g. DNF_MEM_fields=64G DNF_GPUS_priors=1 pipelines/slurm/submit.sh ...).
# Stages: samples (per-sequence array), fields, dicts, priors, generate.
: "${DNF_PARTITION:=}"          # empty = the cluster's default partition
: "${DNF_CPUS_samples:=2}"  "${DNF_MEM_samples:=4G}"  "${DNF_TIME_samples:=00:30:00}"
: "${DNF_CPUS_fields:=2}"   "${DNF_MEM_fields:=8G}"   "${DNF_TIME_fields:=24:00:00}"
: "${DNF_CPUS_dicts:=2}"    "${DNF_MEM_dicts:=8G}"    "${DNF_TIME_dicts:=24:00:00}"
: "${DNF_CPUS_priors:=2}"   "${DNF_MEM_priors:=8G}"   "${DNF_TIME_priors:=48:00:00}"
: "${DNF_CPUS_generate:=2}" "${DNF_MEM_generate:=8G}" "${DNF_TIME_generate:=04:00:00}"
# GPUs per stage (0 = none); passed as --gres=gpu:N. The programs pick CUDA with --device auto.
: "${DNF_GPUS_samples:=0}" "${DNF_GPUS_fields:=0}" "${DNF_GPUS_dicts:=0}" "${DNF_GPUS_priors:=0}" "${DNF_GPUS_generate:=0}"
