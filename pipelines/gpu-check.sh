#!/usr/bin/env bash
# The GPU check: on a machine with an NVIDIA GPU, PyTorch (whose libtorch we build against),
# CMake and ninja but none of our other dependencies, build the libtorch modules with their
# programs, unit tests and benches (cmake -DDNF_MINIMAL=ON), run the field, dictionary and
# diffusion unit tests on CUDA and print the benches (steps/s at paper width, GPU memory).
#
#   pipelines/gpu-check.sh [DEPS]    DEPS: a folder with Debian's .deb files of the other build
#                                    dependencies unpacked (make gpu-deps makes it; default gpu-deps)
#
# Prints "gpu-check: ok" at the end when everything passed; exits non-zero otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
deps=$(cd "${1:-gpu-deps}" 2>/dev/null && pwd || true)
build=${GPU_BUILD:-build-gpu}
torch_dir=${TORCH_DIR:-$(python3 -c 'import torch, os; print(os.path.join(torch.utils.cmake_prefix_path, "Torch"))')}
echo "gpu-check: libtorch $torch_dir"
python3 -c 'import torch; print("gpu-check: torch", torch.__version__, "cuda", torch.version.cuda,
  "devices", torch.cuda.device_count(), torch.cuda.get_device_name(0) if torch.cuda.is_available() else "")'
prefix=""
if [ -n "$deps" ]; then
  prefix="$deps/usr;$deps/usr/lib/x86_64-linux-gnu/cmake"
  export LD_LIBRARY_PATH="$deps/usr/lib/x86_64-linux-gnu:$deps/usr/lib/x86_64-linux-gnu/hdf5/serial:${LD_LIBRARY_PATH:-}"
  export CPATH="$deps/usr/include:$deps/usr/include/hdf5/serial:${CPATH:-}"
fi
t0=$SECONDS
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDNF_MINIMAL=ON -DTorch_DIR="$torch_dir" \
  ${prefix:+-DCMAKE_PREFIX_PATH="$prefix"} ${deps:+-DHDF5_ROOT="$deps/usr"} >"$build.cmake.log" 2>&1 ||
  { tail -n 40 "$build.cmake.log"; exit 1; }
cmake --build "$build" -j "$(nproc)" 2>&1 | tail -n 3
echo "gpu-check: built in $((SECONDS - t0)) s"
(cd "$build" && ctest --output-on-failure -R 'Gpu|Field|Dictionary|Diffusion|Fit|Train|Sample' -j 4) | tail -n 25
for b in "$build"/bench/bin/*_bench; do
  [ -x "$b" ] || continue
  echo "gpu-check: $(basename "$b")"
  DNF_BENCH_DEVICE=cuda "$b"
done
echo "gpu-check: ok ($((SECONDS - t0)) s)"
