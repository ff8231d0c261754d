"""What bounds the metrics kernel: its executed instructions, weighted onto the CPU's pipes.

Runs one batch of ``rust/core/examples/metrics_rate.rs`` (Example 1's r_4, λ uniform in the
paper's box, one thread) under valgrind's callgrind, which counts how often each machine
instruction ran. Every executed instruction of the metrics chunk (the ``metrics_chunk``
version the CPU was dispatched to) then goes through ``llvm-mca``, whose model of the CPU
(``--mcpu``, default ``znver3``) says which pipes it occupies and for how long. Weighted by the
counts, that is each pipe's busy cycles per sample, and the busiest (for AMD Zen: the mean of
the two multiply pipes, which share the multiplies between them) is a lower bound on a
sample's cycles in any order of execution. Each executed basic block is also simulated by
llvm-mca as a loop of itself; summed with the counts, that adds the dependency chains inside
the blocks (not branch mispredictions or chains between blocks). Last, the example is timed
natively (it measures the core clock itself) and the fractions of both are printed.

On AMD Zen 3 the square-root/divide unit sits on floating-point pipe 1, one of the two pipes
that multiply, so square roots, divisions and multiplies compete; a bound from the square
roots and divisions alone (the roofline line of ``cargo bench --bench curve``) misses that.

Needs valgrind, objdump and llvm-mca (Debian: ``valgrind``, ``binutils``, ``llvm``); a few
seconds. Usage: ``python benches/port_pressure.py [--samples 5000] [--mcpu znver3]
[--tier default|fast] [--timed-samples 200000]``. valgrind hides AVX-512, so the AVX2 chunk
is the one counted.
"""

from __future__ import annotations

import argparse
import collections
import itertools
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHUNK = "metrics_chunk"
MCA = ("llvm-mca", "llvm-mca-14", "llvm-mca-15", "llvm-mca-16")


def tool(*names: str) -> str:
    for n in names:
        if shutil.which(n):
            return n
    sys.exit(f"port_pressure: none of {', '.join(names)} is installed")


def build() -> Path:
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "opah-core", "--example", "metrics_rate"],
        cwd=ROOT,
        check=True,
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "examples" / "metrics_rate"


def instruction_counts(binary: Path, samples: int, tier: str) -> dict[str, collections.Counter]:
    """Executed count of every instruction address, per function name (callgrind, self cost)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(
            [
                tool("valgrind"),
                "--tool=callgrind",
                "--dump-instr=yes",
                f"--callgrind-out-file={out}",
                str(binary),
                str(samples),
                "0",
                tier,
            ],
            check=True,
            capture_output=True,
        )
        text = out.read_text()
    names: dict[str, str] = {}
    counts: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    fn, addr, after_call = "", 0, False
    for line in text.splitlines():
        m = re.match(r"c?fn=\((\d+)\)(?: (.*))?", line)
        if m:
            if m.group(2):
                names[m.group(1)] = m.group(2)
            if line.startswith("fn="):
                fn = names.get(m.group(1), "")
            continue
        if line.startswith("calls="):
            after_call = True  # the next cost line is the call's inclusive cost
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        parts = line.split()
        a = parts[0]
        if a.startswith("0x"):
            addr = int(a, 16)
        elif a[0] in "+-":
            step = int(a[1:], 16) if a[1:].startswith("0x") else int(a[1:])
            addr += step if a[0] == "+" else -step
        if after_call:
            after_call = False
            continue
        if len(parts) >= 3:
            counts[fn][addr] += int(parts[2])
    return counts


def disassembly(binary: Path, lo: int, hi: int) -> dict[int, str]:
    """Address → instruction text (AT&T syntax) of [lo, hi)."""
    out = subprocess.run(
        [
            tool("objdump"),
            "-d",
            "--no-show-raw-insn",
            f"--start-address={lo:#x}",
            f"--stop-address={hi:#x}",
            str(binary),
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    code = {}
    for line in out.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(.*)", line)
        if m:
            code[int(m.group(1), 16)] = m.group(2).split("#")[0].strip()
    return code


def symbol_range(binary: Path, name: str) -> tuple[int, int]:
    out = subprocess.run(
        [tool("nm", "llvm-nm"), "-C", "--defined-only", str(binary)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    fields = (row.split(" ", 2) for row in out.splitlines())
    syms = sorted((int(f[0], 16), f[2]) for f in fields if len(f) == 3)
    for i, (a, n) in enumerate(syms):
        if n == name:
            return a, next(b for b, _ in syms[i + 1 :] if b > a)
    sys.exit(f"port_pressure: symbol {name} not found")


def pipe_cycles(code: list[str], weights: list[float], mcpu: str) -> dict[str, float]:
    """Busy cycles of each of the CPU's resources, Σ weight × llvm-mca's per-instruction use."""
    # Control flow is the branch unit's; llvm-mca reads the block as straight-line code.
    asm = "\n".join("nop" if is_branch(c) else re.sub(r"<[^>]*>", "", c) for c in code)
    out = subprocess.run(
        [
            tool(*MCA),
            f"-mcpu={mcpu}",
            "-iterations=1",
            "-resource-pressure",
            "-instruction-info=false",
            "-timeline=false",
            "-dispatch-stats=false",
            "-",
        ],
        input=asm + "\n",
        check=True,
        capture_output=True,
        text=True,
    ).stdout.splitlines()
    legend = dict(re.findall(r"^(\[[\d.]+\])\s+-\s+(\S+)", "\n".join(out), re.M))
    i = next(k for k, line in enumerate(out) if line.startswith("Resource pressure by instruction"))
    header = out[i + 1].split()[:-1]
    busy: dict[str, float] = collections.Counter()
    for row, w in zip(out[i + 2 : i + 2 + len(code)], weights, strict=True):
        for key, v in zip(header, row.split()[: len(header)], strict=True):
            if v != "-":
                name = legend.get(key, key) + (key[key.index(".") : -1] if "." in key else "")
                busy[name] += float(v) * w
    return busy


def simulated_cycles(
    code: dict[int, str], counts: collections.Counter, samples: int, mcpu: str
) -> float:
    """llvm-mca's steady-state cycles of each executed basic block, times its runs per sample.

    A block is a run of consecutive executed instructions that ran equally often; each is
    simulated as a loop of itself, so dependencies between blocks, branch mispredictions and
    cache misses are not in the sum: it is what the pipes and the dependency chains inside
    the blocks allow.
    """
    addrs = sorted(a for a in counts if a in code)
    order = sorted(code)
    nxt = dict(itertools.pairwise(order))
    blocks, cur = [], [addrs[0]]
    for a in addrs[1:]:
        prev = cur[-1]
        if nxt.get(prev) == a and counts[a] == counts[prev] and not is_branch(code[prev]):
            cur.append(a)
        else:
            blocks.append(cur)
            cur = [a]
    blocks.append(cur)
    total = 0.0
    mca = tool(*MCA)
    for block in blocks:
        body = [re.sub(r"<[^>]*>", "", code[a]) for a in block if not is_branch(code[a])]
        if not body:
            continue
        out = subprocess.run(
            [
                mca,
                f"-mcpu={mcpu}",
                "-iterations=100",
                "-summary-view",
                "-resource-pressure=false",
                "-instruction-info=false",
                "-",
            ],
            input="\n".join(body) + "\n",
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        cycles = int(re.search(r"Total Cycles:\s+(\d+)", out).group(1)) / 100
        total += cycles * counts[block[0]] / samples
    return total


def is_branch(instruction: str) -> bool:
    return instruction.split()[0].startswith(("j", "call", "ret"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=5000, help="samples counted under valgrind")
    ap.add_argument("--timed-samples", type=int, default=200_000, help="samples timed natively")
    ap.add_argument("--mcpu", default="znver3", help="llvm-mca's CPU model")
    ap.add_argument("--tier", default="default", choices=["default", "fast"])
    args = ap.parse_args()
    binary = build()
    counts = instruction_counts(binary, args.samples, args.tier)
    chunks = {fn: c for fn, c in counts.items() if CHUNK in fn and "resolver" not in fn}
    fn = max(chunks, key=lambda k: sum(chunks[k].values()))
    lo, hi = symbol_range(binary, fn)
    code = disassembly(binary, lo, hi)
    hot = sorted(a for a in chunks[fn] if a in code)
    per_sample = [chunks[fn][a] / args.samples for a in hot]
    busy = pipe_cycles([code[a] for a in hot], per_sample, args.mcpu)
    print(f"{fn.split('::')[-1]}: {sum(per_sample):.0f} instructions per sample executed")
    print(f"busy cycles per sample on each resource ({args.mcpu} model of llvm-mca):")
    for name, v in sorted(busy.items(), key=lambda kv: -kv[1]):
        if v >= 1:
            print(f"  {name:12s} {v:8.0f}")
    # llvm-mca puts each multiply on one of the two pipes that can take it; the CPU balances
    # them as it goes, so the pair's mean busy time is the bound, not the busier one's.
    fp = [k for k in busy if re.match(r"Zn\dFPP[01]$", k)]
    pair = sum(busy[k] for k in fp) / 2 if len(fp) == 2 else 0.0
    others = max(v for k, v in busy.items() if k not in fp)
    bound = max(pair, others)
    sim = simulated_cycles(code, chunks[fn], args.samples, args.mcpu)
    print(f"llvm-mca's simulation, block by block: {sim:.0f} cycles per sample")
    timed = subprocess.run(
        [str(binary), str(args.timed_samples), "7", args.tier],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    print(timed)
    m = re.search(r"([\d.]+) cycles/sample", timed)
    if m:
        cycles = float(m.group(1))
        which = "the two multiply pipes, evenly shared" if bound == pair else "the busiest resource"
        print(
            f"bound: {bound:.0f} cycles per sample ({which}); measured {cycles:.0f}: "
            f"{100 * bound / cycles:.0f} % of the bound, {100 * sim / cycles:.0f} % of the simulation"
        )


if __name__ == "__main__":
    main()
