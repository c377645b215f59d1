#!/usr/bin/env bash
# vjoint against Pinocchio on this machine, in one run (benches/pinocchio/README.md).
#
#   benches/pinocchio/run.sh [--check-only] [--casadi] [--write-benchmarks] [SPEC.toml ...]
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
# With --casadi, also Pinocchio's CasADi-generated C (off by default, so CI's --check-only run
# stays as it was): CasADi 3.7.2 from PyPI into the same venv, benches/pinocchio/casadi_codegen.cpp
# built against its libcasadi.so, per spec the C it writes (M, J, g, inverse dynamics) compiled
# with gcc -O3 -march=native and linked into benches/pinocchio/casadi_harness.cpp, checked
# against vjoint (1e-9 relative) and, unless --check-only, timed beside the harness. CasADi's
# default options; CASADI_CSE=1 turns on its `cse` option (common subexpression elimination).
#
# Environment: CARGO_TARGET_DIR (default ./target; the venv and the harness live in
# $CARGO_TARGET_DIR/pinocchio), PINOCCHIO_VENV (another venv to use or create), PYTHON
# (default python3), CXX (default g++), CC (default gcc, for the generated C).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
check_only=0
casadi=0
write_benchmarks=0
specs=()
for a in "$@"; do
    case "$a" in
        --check-only) check_only=1 ;;
        --casadi) casadi=1 ;;
        --write-benchmarks) write_benchmarks=1 ;;
        -*) echo "usage: $0 [--check-only] [--casadi] [--write-benchmarks] [SPEC.toml ...]" >&2; exit 2 ;;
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

# The BOOST_* limits: Pinocchio's joint variant needs more than boost's default 20 types.
cxxflags=(-std=c++17 -O3 -march=native -DNDEBUG -w
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -isystem "$prefix/include" -isystem "$prefix/include/eigen3")

echo "== the harness (g++ -O3 -march=native; a few minutes on 2 busy cores)"
harness=$work/harness
src=benches/pinocchio/harness.cpp
if [ ! -x "$harness" ] || [ "$src" -nt "$harness" ] || [ benches/pinocchio/export.hpp -nt "$harness" ]; then
    "${CXX:-g++}" "${cxxflags[@]}" "$src" -o "$harness.tmp"
    mv "$harness.tmp" "$harness"
fi

if [ "$casadi" = 1 ]; then
    echo "== CasADi 3.7.2 from PyPI, and the code generator (g++; about 2.5 CPU-minutes, 4 GB)"
    if ! "$venv/bin/python" -m pip show casadi 2>/dev/null | grep -qx 'Version: 3.7.2'; then
        "$venv/bin/python" -m pip install --quiet 'casadi==3.7.2'
    fi
    casadi_dir=$site/casadi
    [ -f "$casadi_dir/include/casadi/casadi.hpp" ] && [ -f "$casadi_dir/libcasadi.so" ] || {
        echo "error: $casadi_dir has no CasADi headers or libcasadi.so" >&2
        exit 1
    }
    codegen=$work/casadi_codegen
    if [ ! -x "$codegen" ] || [ benches/pinocchio/casadi_codegen.cpp -nt "$codegen" ] ||
        [ benches/pinocchio/export.hpp -nt "$codegen" ]; then
        # The wheel's libcasadi.so is built with the pre-C++11 std::string ABI (manylinux2014).
        "${CXX:-g++}" "${cxxflags[@]}" -D_GLIBCXX_USE_CXX11_ABI=0 -isystem "$casadi_dir/include" \
            benches/pinocchio/casadi_codegen.cpp -o "$codegen.tmp" \
            -L"$casadi_dir" -lcasadi -Wl,-rpath,"$casadi_dir"
        mv "$codegen.tmp" "$codegen"
    fi
    casadi_main=$work/casadi_harness.o
    if [ ! -f "$casadi_main" ] || [ benches/pinocchio/casadi_harness.cpp -nt "$casadi_main" ] ||
        [ benches/pinocchio/export.hpp -nt "$casadi_main" ]; then
        "${CXX:-g++}" "${cxxflags[@]}" -c benches/pinocchio/casadi_harness.cpp -o "$casadi_main.tmp"
        mv "$casadi_main.tmp" "$casadi_main"
    fi
fi

# Per export: CasADi's C for it, compiled as the issue's figures were (gcc -O3 -march=native),
# linked with the checking and timing main; prints the sizes and the compile time.
casadi_build() {
    local out=$1 dir=${1%.txt}.casadi
    mkdir -p "$dir"
    "$codegen" "$out" "$dir" $([ "${CASADI_CSE:-0}" = 1 ] && echo --cse)
    local t0=$SECONDS
    "${CC:-gcc}" -O3 -march=native -c "$dir/vj_casadi.c" -o "$dir/vj_casadi.o"
    echo "   gcc -O3 -march=native vj_casadi.c ($(wc -l <"$dir/vj_casadi.c") lines): $((SECONDS - t0)) s"
    "${CXX:-g++}" "$casadi_main" "$dir/vj_casadi.o" -o "$dir/casadi_harness"
}

echo "== export and check: Pinocchio must compute what vjoint computes"
cargo build --release --quiet --example pinocchio_export
exporter=$target/release/examples/pinocchio_export
exports=()
for spec in "${specs[@]}"; do
    out=$work/$(basename "$spec" .toml).txt
    "$exporter" "$spec" "$out"
    "$harness" "$out" --check-only
    if [ "$casadi" = 1 ]; then
        casadi_build "$out"
        "${out%.txt}.casadi/casadi_harness" "$out" --check-only
    fi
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
    if [ "$casadi" = 1 ]; then
        echo "== CasADi-generated C: $(basename "$out" .txt) (${pin[*]:-not pinned})"
        "${pin[@]}" "${out%.txt}.casadi/casadi_harness" "$out" | tee -a "$out.times"
    fi
done
arms=$(for out in "${exports[@]}"; do basename "$out" .txt; done | paste -sd'|')
echo "== vjoint: criterion, the matching kernels of $arms (${pin[*]:-not pinned})"
since=$(date +%s)
"${pin[@]}" cargo bench --bench kernels --quiet -- \
    "^($arms)/((mass_matrix|jacobian|gravity|inverse_dynamics|forward_dynamics|mass_matrix_inverse)/generated|step_plain_osc/generated_step)\$" \
    2>&1 | grep -E "^(($arms)/|time:)" || true
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

echo "== the table"
casadi_table=()
if [ "$casadi" = 1 ] && [ "${CASADI_CSE:-0}" = 1 ]; then
    casadi_table=(--casadi "3.7.2, cse on")
elif [ "$casadi" = 1 ]; then
    casadi_table=(--casadi 3.7.2)
fi
machine="$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1), $(nproc) CPUs, $(uname -sr)"
"${PYTHON:-python3}" benches/pinocchio/table.py \
    --criterion "$target/criterion" --since "$since" \
    --date "$(date -u '+%Y-%m-%d %H:%M UTC')" --machine "$machine" \
    --load-before "$load_before" --load-after "$load_after" \
    --pinned "${pin[*]:-no}" --rustc "$(rustc --version)" --cxx "$("${CXX:-g++}" --version | head -1)" \
    "${casadi_table[@]}" \
    --out benches/pinocchio/results.md \
    $([ "$write_benchmarks" = 1 ] && echo --benchmarks BENCHMARKS.md) \
    "${exports[@]/%/.times}"
echo "== done in $(( $(date +%s) - start )) s: benches/pinocchio/results.md"
