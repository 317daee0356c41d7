#!/usr/bin/env bats
# plan: the cost of a preset's training, per stage, before a run is submitted.
load helpers

@test "plan --help names its inputs and the GPUs it knows" {
  run plan --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"H100"* ]]
}

@test "plan tiny --json: six stages with positive costs, and the paper costs more" {
  run plan tiny --json --timing-seconds 0.1 --sequences 8 -q
  [ "$status" -eq 0 ]
  echo "$output" >tiny.json
  run plan paper --json --timing-seconds 0.1 --sequences 8 -q
  [ "$status" -eq 0 ]
  echo "$output" >paper.json
  python3 - <<'PY'
import json
tiny, paper = json.load(open("tiny.json")), json.load(open("paper.json"))
names = [s["stage"] for s in tiny["stages"]]
assert names == ["fit-shape", "svd-compress shape", "fit-motion", "svd-compress motion",
                 "train-shape", "train-motion"], names
for t, p in zip(tiny["stages"], paper["stages"]):
    for key in ("parameters", "flops_per_epoch", "step_bytes", "machine_flops", "machine_seconds", "gpu_seconds"):
        assert t[key] > 0 and p[key] > 0, (t["stage"], key)
    assert p["parameters"] > t["parameters"], t["stage"]
    assert p["flops_per_epoch"] * p["epochs"] > t["flops_per_epoch"] * t["epochs"], t["stage"]
    # The GPU estimate is the FLOPs over the GPU's rate at the stated efficiency.
    peak = (989e12 if p["precision"] == "bf16" else 67e12) * paper["gpu_efficiency"]
    assert abs(p["gpu_seconds"] - p["flops_per_epoch"] * p["epochs"] / peak) < 1e-6 * p["gpu_seconds"]
PY
}

@test "plan: a small --memory splits the paper's steps into more micro-batches" {
  run plan paper --json --timing-seconds 0.1 --memory 0.25 -q
  [ "$status" -eq 0 ]
  echo "$output" >small.json
  run plan paper --json --timing-seconds 0.1 --memory 64 -q
  [ "$status" -eq 0 ]
  echo "$output" >large.json
  python3 - <<'PY'
import json
small, large = json.load(open("small.json")), json.load(open("large.json"))
fit_small, fit_large = small["stages"][2], large["stages"][2]
assert fit_small["stage"] == "fit-motion"
assert fit_small["micro_batches"] > fit_large["micro_batches"], (fit_small, fit_large)
assert fit_small["step_bytes"] <= 0.25e9 * 1.05 < fit_large["step_bytes"], (fit_small, fit_large)
PY
}

@test "plan: the table ends with the total, here and on the GPU" {
  run plan tiny --timing-seconds 0.1 --gpu A100 -q
  [ "$status" -eq 0 ]
  [[ "$output" == *"| A100 |"* ]]
  [[ "${lines[-1]}" == "| all |"* ]]
}

@test "plan: an unknown GPU is a usage error naming it; a broken preset file is invalid input" {
  run plan tiny --gpu TPU9 --timing-seconds 0.1
  assert_error 2
  [[ "$output" == *"TPU9"* ]]
  echo '{"frames": ' >broken.json
  run plan broken.json --timing-seconds 0.1
  assert_error 3
  [[ "$output" == *"broken.json"* ]]
}
