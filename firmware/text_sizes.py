"""`.text` bytes of each firmware step function with everything it calls.

    python3 firmware/text_sizes.py [firmware/target/harness/harness]

Reads the linked C harness (built by `firmware/run.sh`) with `nm` and
`objdump`: the size of every function symbol, and the direct `call`/`jmp`
targets in its disassembly (x86-64; tail calls included). A step
function's figure is the sum over the functions reachable from it, so a
callee shared by two steps counts in both. Also prints the libm trig
routines' own sizes. Indirect calls (function pointers, none in the
kernel's step paths) are not followed.
"""

import re
import subprocess
import sys
from pathlib import Path

STEPS = [
    "pam_cascade_step",
    "pam_hybrid_step",
    "pam_arm7_step",
    "pam_rst_step",
    "pam_rls_update",
    "pam_adaptive_step",
    "pam_task7_step",
    "pam_rst_init_design",
    "pam_adaptive_init",
]
TRIG = re.compile(r"(sinf|cosf|sincosf|rem_pio2|k_sinf|k_cosf|sin_cos|bounded)", re.I)


def main() -> None:
    exe = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "target/harness/harness")
    sizes: dict[str, int] = {}
    for line in subprocess.run(["nm", "-S", "--defined-only", str(exe)], capture_output=True, text=True, check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTwW":
            sizes[parts[3]] = int(parts[1], 16)
    calls: dict[str, set[str]] = {}
    current = None
    dis = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(exe)], capture_output=True, text=True, check=True).stdout
    for line in dis.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            current = m.group(1)
            calls.setdefault(current, set())
            continue
        m = re.search(r"\s(?:call|jmp)\w*\s+[0-9a-f]+ <([^>+]+)(?:\+0x[0-9a-f]+)?>", line)
        if m and current and m.group(1) != current:
            calls[current].add(m.group(1).removesuffix("@plt"))
    print(f"{'function':<24} {'.text with callees':>18}  trig part")
    for step in STEPS:
        if step not in sizes:
            continue
        seen, todo = set(), [step]
        while todo:
            f = todo.pop()
            if f in seen:
                continue
            seen.add(f)
            todo.extend(calls.get(f, ()))
        total = sum(sizes.get(f, 0) for f in seen)
        trig = sum(sizes.get(f, 0) for f in seen if TRIG.search(f))
        print(f"{step:<24} {total:>18}  {trig}")
    print("trig routines in the binary:")
    for name, size in sorted(sizes.items()):
        if TRIG.search(name):
            print(f"  {name} {size}")


if __name__ == "__main__":
    main()
