#!/usr/bin/env bash
# Submits the DNF pipeline to Slurm. The per-sequence stages (sdf-bake, mesh-sample) run as a
# job array over the manifest; fitting, dictionaries, priors and generation are dependent jobs
# (afterok). Every job runs the same make targets as a local run, so a resubmission redoes only
# what is missing or out of date.
#
#   pipelines/slurm/submit.sh [--wait] OUT=runs/x PRESET=paper DATA=path/to/data [VAR=value...]
#
# Resources per stage: pipelines/slurm/resources.sh (environment overrides). Logs: OUT/logs/.
# Prints the job ids; with --wait, waits for the last job and exits non-zero if any job failed.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
# shellcheck source=resources.sh
. pipelines/slurm/resources.sh

wait_for_end=0
vars=()
out=""
preset=demo
build=build
for a in "$@"; do
  case "$a" in
    --wait) wait_for_end=1 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    OUT=*) out=${a#OUT=}; vars+=("$a") ;;
    PRESET=*) preset=${a#PRESET=}; vars+=("$a") ;;
    BUILD=*) build=${a#BUILD=}; vars+=("$a") ;;
    *=*) vars+=("$a") ;;
    *) echo "submit.sh: error: unknown argument '$a' (expected VAR=value or --wait)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { out=runs/$preset; vars+=("OUT=$out"); }
command -v sbatch >/dev/null || { echo "submit.sh: error: sbatch not found (is this a Slurm login node?)" >&2; exit 1; }
[ -x "$build/bin/fit-shape" ] || { echo "submit.sh: error: programs not built (run make build first)" >&2; exit 1; }

# The manifest is made once here, so array tasks only read it.
make --no-print-directory "${vars[@]}" "$out/manifest.mk" >/dev/null
count=$(($(wc -l <"$out/manifest.tsv") - 1))
[ "$count" -gt 0 ] || { echo "submit.sh: error: empty manifest ($out/manifest.tsv)" >&2; exit 3; }
logs="$out/logs"
mkdir -p "$logs"
quoted=$(printf '%q ' "${vars[@]}")

# submit STAGE DEPENDENCIES SBATCH-ARGS... -> job id
submit() {
  local stage=$1 deps=$2
  shift 2
  local cpus="DNF_CPUS_$stage" mem="DNF_MEM_$stage" time="DNF_TIME_$stage" gpus="DNF_GPUS_$stage"
  local tasks="DNF_TASKS_$stage"
  local n=${!tasks:-1}
  local args=(--parsable --chdir="$root" --job-name="dnf-$stage" --cpus-per-task="${!cpus}" --time="${!time}")
  [ -n "$DNF_PARTITION" ] && args+=(--partition="$DNF_PARTITION")
  if [ "$n" -gt 1 ]; then
    args+=(--ntasks="$n" --mem-per-cpu="$(mem_per_cpu "${!mem}" "${!cpus}")")
    [ "${!gpus}" != 0 ] && args+=(--gpus-per-task="${!gpus}")
  else
    args+=(--mem="${!mem}")
    [ "${!gpus}" != 0 ] && args+=(--gres="gpu:${!gpus}")
  fi
  [ -n "$deps" ] && args+=(--dependency="afterok:$deps" --kill-on-invalid-dep=yes)
  sbatch "${args[@]}" "$@"
}
# The memory of one task spread over its CPUs ("8G" over 2 -> "4096M").
mem_per_cpu() {
  local m=$1 c=$2 mb
  case "$m" in
    *G) mb=$((${m%G} * 1024)) ;;
    *M) mb=${m%M} ;;
    *) mb=$m ;;
  esac
  echo "$((mb / c))M"
}
make_job() {  # make_job STAGE DEPS TARGET...
  local stage=$1 deps=$2
  shift 2
  local tasks="DNF_TASKS_$stage" launch=""
  # Several tasks: make runs once, its training commands run as srun's ranks.
  [ "${!tasks:-1}" -gt 1 ] && launch="LAUNCH=srun --kill-on-bad-exit=1 --ntasks=${!tasks}"
  submit "$stage" "$deps" --output="$logs/$stage-%j.out" \
    --wrap "make --no-print-directory $quoted $(printf '%q ' "$@") ${launch:+$(printf '%q' "$launch")}"
}

samples=$(submit samples "" --array="0-$((count - 1))" --output="$logs/samples-%A_%a.out" \
  --wrap "pipelines/slurm/sequence-task.sh $(printf '%q' "$out") $quoted")
shape_field=$(make_job fields "$samples" "$out/fields/shape-field.h5")
motion_field=$(make_job fields "$shape_field" "$out/fields/motion-field.h5")
shape_dict=$(make_job dicts "$shape_field" "$out/dict/shape-dict.h5")
motion_dict=$(make_job dicts "$motion_field" "$out/dict/motion-dict.h5")
shape_prior=$(make_job priors "$shape_dict" "$out/priors/shape-prior.h5")
motion_prior=$(make_job priors "$shape_dict:$motion_dict" "$out/priors/motion-prior.h5")
final=$(make_job generate "$shape_prior:$motion_prior" outputs)

echo "submitted: samples=$samples (array of $count) shape-field=$shape_field motion-field=$motion_field"
echo "           shape-dict=$shape_dict motion-dict=$motion_dict shape-prior=$shape_prior motion-prior=$motion_prior"
echo "           generate=$final   logs: $logs/"
all="$samples $shape_field $motion_field $shape_dict $motion_dict $shape_prior $motion_prior $final"
echo "$all" >"$logs/jobs.txt"

[ "$wait_for_end" = 1 ] || exit 0
while squeue -h -j "${all// /,}" 2>/dev/null | grep -q .; do sleep 5; done
failed=0
for j in $all; do
  state=$(scontrol -o show job "$j" 2>/dev/null | grep -oE 'JobState=[A-Z_]+' | sort -u | tr '\n' ' ')
  if echo "$state" | grep -qvE '^(JobState=COMPLETED ?)+$'; then
    echo "submit.sh: job $j ended with ${state:-unknown state} (see $logs/)" >&2
    failed=1
  fi
done
[ "$failed" = 0 ] && echo "submit.sh: all jobs completed ($out)"
exit "$failed"
