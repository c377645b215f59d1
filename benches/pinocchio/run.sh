#!/usr/bin/env bash
# vjoint against Pinocchio on this machine, in one run (benches/pinocchio/README.md).
#
#   benches/pinocchio/run.sh [--check-only] [--write-benchmarks] [SPEC.toml ...]
#
# 1. a virtual environment under the target directory with Pinocchio 4.1.0 and Eigen from PyPI
#    (`pin==4.1.0`, `cmeel-eigen`): headers and shared libraries only, nothing system-wide;
# 2. the C++ harness (benches/pinocchio/harness.cpp) built against them, -O3 -march=native;
# 3. per spec (default: the plain PUMA 560, UR5e and Panda), the export of the model, the
#    bench's configurations and vjoint's results (examples/pinocchio_export.rs), and the
#    harness's check that Pinocchio computes the same (1e-9 relative): a disagreement stops here;
# 4. unless --check-only: the harness's timings and the matching criterion benches of
#    benches/kernels.rs back to back, pinned to core 1 (`taskset -c 1` if present), and one
#    table with ratios, the load average before and after, the date and the machine, written
#    to benches/pinocchio/results.md (and, with --write-benchmarks, into BENCHMARKS.md between
#    its `<!-- pinocchio:begin -->` / `<!-- pinocchio:end -->` markers).
#
# Environment: CARGO_TARGET_DIR (default ./target; the venv and the harness live in
# $CARGO_TARGET_DIR/pinocchio), PINOCCHIO_VENV (another venv to use or create), PYTHON
# (default python3), CXX (default g++).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
check_only=0
write_benchmarks=0
specs=()
for a in "$@"; do
    case "$a" in
        --check-only) check_only=1 ;;
        --write-benchmarks) write_benchmarks=1 ;;
        -*) echo "usage: $0 [--check-only] [--write-benchmarks] [SPEC.toml ...]" >&2; exit 2 ;;
        *) specs+=("$a") ;;
    esac
done
[ ${#specs[@]} -gt 0 ] || specs=(generated/robots/puma560_plain.toml generated/robots/ur5e_plain.toml generated/robots/panda_plain.toml)
target=${CARGO_TARGET_DIR:-$root/target}
work=$target/pinocchio
venv=${PINOCCHIO_VENV:-$work/venv}
mkdir -p "$work"
start=$(date +%s)

echo "== Pinocchio 4.1.0 and Eigen from PyPI into $venv"
if [ ! -x "$venv/bin/python" ]; then
    "${PYTHON:-python3}" -m venv "$venv"
fi
if ! "$venv/bin/python" -m pip show pin 2>/dev/null | grep -qx 'Version: 4.1.0'; then
    "$venv/bin/python" -m pip install --quiet 'pin==4.1.0' cmeel-eigen
fi
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
prefix=$site/cmeel.prefix
[ -f "$prefix/include/pinocchio/multibody.hpp" ] && [ -d "$prefix/include/eigen3" ] || {
    echo "error: $prefix has no Pinocchio or Eigen headers" >&2
    exit 1
}

echo "== the harness (g++ -O3 -march=native; a few minutes on 2 busy cores)"
harness=$work/harness
src=benches/pinocchio/harness.cpp
if [ ! -x "$harness" ] || [ "$src" -nt "$harness" ]; then
    # The BOOST_* limits: Pinocchio's joint variant needs more than boost's default 20 types.
    "${CXX:-g++}" -std=c++17 -O3 -march=native -DNDEBUG -w \
        -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        -isystem "$prefix/include" -isystem "$prefix/include/eigen3" \
        "$src" -o "$harness.tmp"
    mv "$harness.tmp" "$harness"
fi

echo "== export and check: Pinocchio must compute what vjoint computes"
cargo build --release --quiet --example pinocchio_export
exporter=$target/release/examples/pinocchio_export
exports=()
for spec in "${specs[@]}"; do
    out=$work/$(basename "$spec" .toml).txt
    "$exporter" "$spec" "$out"
    "$harness" "$out" --check-only
    exports+=("$out")
done
if [ "$check_only" = 1 ]; then
    echo "== checked in $(( $(date +%s) - start )) s"
    exit 0
fi

pin=()
if command -v taskset >/dev/null 2>&1; then pin=(taskset -c 1); fi
echo "== the criterion benches (build first, unpinned)"
cargo bench --bench kernels --no-run --quiet
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for out in "${exports[@]}"; do
    echo "== Pinocchio: $(basename "$out" .txt) (${pin[*]:-not pinned})"
    "${pin[@]}" "$harness" "$out" | tee "$out.times"
done
arms=$(for out in "${exports[@]}"; do basename "$out" .txt; done | paste -sd'|')
echo "== vjoint: criterion, the matching kernels of $arms (${pin[*]:-not pinned})"
since=$(date +%s)
"${pin[@]}" cargo bench --bench kernels --quiet -- \
    "^($arms)/((mass_matrix|jacobian|gravity|inverse_dynamics|forward_dynamics|mass_matrix_inverse)/generated|step_plain_osc/generated_step)\$" \
    2>&1 | grep -E "^(($arms)/|time:)" || true
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

echo "== the table"
machine="$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1), $(nproc) CPUs, $(uname -sr)"
"${PYTHON:-python3}" benches/pinocchio/table.py \
    --criterion "$target/criterion" --since "$since" \
    --date "$(date -u '+%Y-%m-%d %H:%M UTC')" --machine "$machine" \
    --load-before "$load_before" --load-after "$load_after" \
    --pinned "${pin[*]:-no}" --rustc "$(rustc --version)" --cxx "$("${CXX:-g++}" --version | head -1)" \
    --out benches/pinocchio/results.md \
    $([ "$write_benchmarks" = 1 ] && echo --benchmarks BENCHMARKS.md) \
    "${exports[@]/%/.times}"
echo "== done in $(( $(date +%s) - start )) s: benches/pinocchio/results.md"
