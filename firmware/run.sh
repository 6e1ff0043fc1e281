#!/usr/bin/env bash
# The firmware proof: builds pam-core's f32 cascade and hybrid
# position/force loops and the seed 003 7-axis arm's decentralised cascade
# and seed 002's RST controller, RLS and adaptive loop (and the seed 000
# rig and seed 003 arm, as test plants) as a no_std
# static library, links a C program against it with the system C compiler
# (the link is the panic-never check, see src/lib.rs) and runs it.
#
# Usage, from anywhere (e.g. the repository root): bash firmware/run.sh
# Needs only cargo and cc. Prints one summary line when all is well.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
manifest="$here/Cargo.toml"
target="$here/target"
lib="$target/release/libpam_firmware.a"
out="$target/harness"
CC="${CC:-cc}"

fail() {
    echo "firmware: $*" >&2
    exit 1
}

# 1. The release static library. A std dependency fails this step
#    (duplicate `panic_impl` lang item), an alloc one fails it too.
cargo build --quiet --release --manifest-path "$manifest" --target-dir "$target"
[[ -f "$lib" ]] || fail "cargo did not produce $lib"

# 2. What the library needs from the platform when linked into C. For this
#    no_std crate the list is empty on Linux; pass on whatever it says.
if ! note="$(cargo rustc --quiet --release --lib --manifest-path "$manifest" \
    --target-dir "$target" -- --print native-static-libs 2>&1)"; then
    printf '%s\n' "$note" >&2
    fail "cargo rustc --print native-static-libs failed"
fi
native_libs="$(printf '%s\n' "$note" | sed -n 's/.*native-static-libs: *//p' | tail -n 1)"

# 3. Compile and link the harness. No --gc-sections: the whole library
#    object must link, so every exported function is covered, not only the
#    ones the harness happens to call.
mkdir -p "$out"
# shellcheck disable=SC2086 # native_libs is a list of linker flags
if ! "$CC" -std=c11 -O2 -Wall -Wextra -pedantic -I "$here/include" \
    "$here/harness/harness.c" "$lib" $native_libs -lm \
    -o "$out/harness" >"$out/link.log" 2>&1; then
    cat "$out/link.log" >&2
    if grep -q pam_firmware_panic_is_reachable "$out/link.log"; then
        fail "PANIC-NEVER CHECK FAILED: a panic path survived optimisation in" \
            "code reachable from the C ABI (the panic handler references the" \
            "undefined symbol pam_firmware_panic_is_reachable)."
    fi
    fail "compiling or linking the harness failed"
fi
# Compiler warnings are not fatal (a newer cc may add some), but shown.
if [[ -s "$out/link.log" ]]; then
    cat "$out/link.log" >&2
fi

# 4. Run it: it prints the summary line and exits non-zero on any failure.
"$out/harness" || fail "harness checks failed"

# 5. no_std once more, on a target that has no std at all. Toolchains are
#    not downloaded here: skipped unless the target is already installed.
bare=thumbv7em-none-eabihf
if command -v rustup >/dev/null 2>&1 &&
    rustup target list --installed 2>/dev/null | grep -qx "$bare"; then
    cargo build --quiet --release --manifest-path "$manifest" --target-dir "$target" \
        --target "$bare" || fail "the $bare (bare-metal) build failed"
    echo "firmware: $bare build ok"
else
    echo "firmware: $bare not installed, skipping the bare-metal build"
fi
