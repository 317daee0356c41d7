#!/usr/bin/env bats
# Cluster batch jobs for real: a one-node Slurm cluster on localhost runs the tiny pipeline.
load helpers

@test "tiny pipeline end to end as Slurm job arrays and dependent jobs, the priors as 2 tasks each" {
  skip_unless_root "starting slurmctld/slurmd"
  cluster="$WORK/cluster"
  eval "$("$DNF_ROOT/pipelines/slurm/local-cluster.sh" start "$cluster")"
  # The priors run as 2 Slurm tasks each (data-parallel ranks under srun).
  DNF_CPUS_samples=1 DNF_MEM_samples=1G DNF_CPUS_fields=2 DNF_MEM_fields=2G DNF_MEM_dicts=2G \
    DNF_CPUS_priors=1 DNF_MEM_priors=2G DNF_TASKS_priors=2 DNF_MEM_generate=2G \
    run "$DNF_ROOT/pipelines/slurm/submit.sh" --wait OUT="$WORK/run" PRESET=tiny IDENTITIES=3 MOTIONS=2 \
      FRAMES=8 SAMPLES=2 BUILD="$(dirname "$DNF_BIN")"
  jobs_output="$output"
  squeue_after=$(squeue -h 2>/dev/null | wc -l)
  "$DNF_ROOT/pipelines/slurm/local-cluster.sh" stop "$cluster"
  echo "$jobs_output"
  [ "$status" -eq 0 ]
  [[ "$jobs_output" == *"all jobs completed"* ]]
  [ "$squeue_after" -eq 0 ]
  # The array ran one task per sequence, each with its own log.
  n=$(($(wc -l <"$WORK/run/manifest.tsv") - 1))
  [ "$(ls "$WORK"/run/logs/samples-*_*.out | wc -l)" -eq "$n" ]
  ls "$WORK"/run/logs/fields-*.out "$WORK"/run/logs/priors-*.out "$WORK"/run/logs/generate-*.out
  # train-shape and train-motion ran as 2 ranks found through Slurm's environment.
  [ "$(cat "$WORK"/run/logs/priors-*.out | grep -c '2 ranks (slurm)')" -eq 2 ] ||
    fail "priors did not run as 2 Slurm tasks: $(cat "$WORK"/run/logs/priors-*.out)"
  for f in fields/shape-field.h5 fields/motion-field.h5 dict/shape-dict.h5 dict/motion-dict.h5 \
           priors/shape-prior.h5 priors/motion-prior.h5 generated.h5 metrics.json preview.png report/index.html; do
    [ -s "$WORK/run/$f" ] || { echo "missing $f"; return 1; }
  done
  [ "$(ls "$WORK"/run/generated/*.glb | wc -l)" -eq 2 ]
  # Daemons are gone.
  run sinfo -h
  [ "$status" -ne 0 ]
}
