"""Which variant of the C library's maths functions runs, and a fingerprint of what they compute.

PyBullet calls ``sin``, ``cos``, ``atan2``, ``exp``, ``pow`` and more from
the C library, and so do Python's ``math`` module and the policy's compiled
step.  On x86-64, glibc chooses at start-up among variants of these
functions for the CPU: one built with fused multiply-adds (FMA) where the
CPU has them, one with AVX, a plain SSE2 one.  They differ in the last bit
for some inputs, and a simulated robot turns one bit into another episode.

A process started with ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,...``
(``PINNED_TUNABLE``) has glibc treat those extensions as absent, so the SSE2
variant runs on every x86-64 CPU.  glibc reads the variable only at
start-up, so ``pin_by_reexec`` starts the ``poet`` command again with it
set, and Ray workers are started with it (``poet.learner.workers``).  Whether a
process is pinned is read from the environment it started with
(``/proc/self/environ``), not from ``os.environ``, which a process may
change after glibc has chosen.

``fingerprint()`` hashes what the functions return on fixed inputs,
including inputs where the FMA and SSE2 variants of this glibc differ.
Processes with equal fingerprints compute the same; a run records its
fingerprint and every worker's must match it.  Another glibc version may
compute some functions differently even when pinned: the fingerprint then
differs and says so.
"""

from __future__ import annotations

import hashlib
import math
import os
import platform
import struct
import sys

# Every extension a glibc maths variant is chosen by; glibc ignores names it does not know.
PINNED_HWCAPS = "-AVX,-AVX2,-FMA,-FMA4,-AVX512F"
PINNED_TUNABLE = f"glibc.cpu.hwcaps={PINNED_HWCAPS}"
# Set in the started-again process's environment to the GLIBC_TUNABLES it was given: if the pin still did not
# take there, it goes on unpinned instead of starting again and again.
REEXEC_MARK = "POET_LIBM_REEXEC"


def pinned_tunables(current: str | None) -> str:
    """``GLIBC_TUNABLES``'s value with the pin added: the user's other tunables kept, any hwcaps replaced.

    The pin goes first: glibc 2.36 cuts the variable at its first ``:`` in
    the start-up environment (``/proc/self/environ``) as it parses it, and
    ``is_pinned`` reads it there.
    """
    kept = [part for part in (current or "").split(":") if part and not part.startswith("glibc.cpu.hwcaps=")]
    return ":".join([PINNED_TUNABLE, *kept])


def startup_environment() -> dict[str, str] | None:
    """The environment this process started with (what glibc read), or None where it cannot be read."""
    try:
        with open("/proc/self/environ", "rb") as handle:
            raw = handle.read()
    except OSError:
        return None
    pairs = (item.split(b"=", 1) for item in raw.split(b"\0") if b"=" in item)
    return {key.decode(errors="replace"): value.decode(errors="replace") for key, value in pairs}


def uses_glibc() -> bool:
    return sys.platform.startswith("linux") and platform.libc_ver()[0] == "glibc"


def is_pinned() -> bool:
    """Whether glibc chose its maths functions with the pin: False where it did not, or cannot have."""
    if not uses_glibc():
        return False
    environment = startup_environment()
    if environment is None:
        return False
    return PINNED_TUNABLE in environment.get("GLIBC_TUNABLES", "").split(":")


def pinned_environment(environment: dict | None = None) -> dict[str, str]:
    """A copy of ``environment`` (default ``os.environ``) with the pin: for a process about to be started."""
    environment = dict(os.environ if environment is None else environment)
    environment["GLIBC_TUNABLES"] = pinned_tunables(environment.get("GLIBC_TUNABLES"))
    return environment


def already_started_again() -> bool:
    """Whether this process is one ``pin_by_reexec`` started, with the tunables it still has."""
    mark = os.environ.get(REEXEC_MARK)
    return mark is not None and mark == os.environ.get("GLIBC_TUNABLES")


def pin_by_reexec() -> None:
    """Start this program again, the same command line, with glibc pinned; return if it already is.

    Call it first thing in a command's ``main``: nothing before it runs twice
    but the interpreter's start.  Does nothing off glibc, or if this process
    was already started again (then the pin did not take: ``is_pinned`` says
    so and the run records it).
    """
    if not uses_glibc() or is_pinned() or already_started_again():
        return
    environment = pinned_environment()
    environment[REEXEC_MARK] = environment["GLIBC_TUNABLES"]
    sys.stdout.flush()
    sys.stderr.flush()
    argv = [sys.executable, *sys.orig_argv[1:]]
    os.execve(sys.executable, argv, environment)


def _inputs() -> list[tuple[float, float]]:
    # 512 pairs in [-4, 4) from integer arithmetic alone (exact on every machine), and pairs where this
    # glibc's (2.36) FMA and SSE2 variants of some function in ``_evaluations`` were found to round differently.
    values = [math.ldexp((i * 2654435761) % 2**32, -29) - 4.0 for i in range(512)]
    return list(zip(values, values[1:] + values[:1])) + [
        (float.fromhex(x), float.fromhex(y)) for x, y in _TELLING_INPUTS]


_TELLING_INPUTS = (
    ("0x1.5e53b80000000p+1", "-0x1.13fa3c4800000p+0"),
    ("0x1.04d445d000000p-1", "-0x1.a71bc4b000000p+1"),
    ("-0x1.e3bc5fb000000p+0", "0x1.25d0fa0400000p+1"),
    ("-0x1.52e2d13000000p+0", "0x1.6e3dc14400000p+1"),
    ("0x1.8b577ef000000p+0", "-0x1.22a516ac00000p+1"),
    ("0x1.b441eb8000000p-4", "-0x1.daaec6c800000p+1"),
    ("-0x1.3181d24400000p+1", "0x1.cc5aaf3000000p+0"),
    ("-0x1.b58fb2ec00000p+1", "0x1.887ddbc000000p-1"),
    ("0x1.8f312c0800000p+1", "-0x1.647ea87000000p-1"),
    ("0x1.c3f1527000000p+0", "-0x1.06582cec00000p+1"),
    ("0x1.564a235400000p+1", "-0x1.240d65a000000p+0"),
    ("0x1.ec41107000000p+1", "0x1.f81d260000000p-6"),
    ("0x1.d21c49f400000p+1", "-0x1.6348c30000000p-3"),
    ("0x1.1a36f32000000p+0", "-0x1.5b355c9400000p+1"),
    ("-0x1.96a450a000000p+1", "0x1.0215b27800000p+0"),
    ("-0x1.0370bda800000p+0", "0x1.95f6cb0800000p+1"),
    ("0x1.7261fa0000000p-2", "-0x1.ba0496e400000p+1"),
    ("-0x1.c519f41c00000p+1", "0x1.4a54d70000000p-1"),
    ("0x1.b67ce5cc00000p+1", "-0x1.8e9f82c000000p-2"),
    ("-0x1.dd772be000000p-2", "0x1.dc00446000000p+1"),
    ("-0x1.ea42516800000p+0", "0x1.228e012800000p+1"),
    ("0x1.ce87551800000p+0", "-0x1.010d2b9800000p+1"),
    ("0x1.806fc47000000p-1", "-0x1.8834e50800000p+1"),
    ("0x1.354469d800000p+0", "-0x1.4daea13800000p+1"),
    ("0x1.5a7105a000000p-1", "-0x1.91b494bc00000p+1"),
    ("0x1.9d0eaa3000000p+1", "-0x1.2d08afd000000p-1"),
    ("0x1.ecce7b3c00000p+1", "0x1.1f69460000000p-5"),
    ("-0x1.78340a6800000p+0", "0x1.5b9524a800000p+1"),
    ("-0x1.8906c3e800000p+0", "0x1.532bc7e800000p+1"),
)


def _evaluations(x: float, y: float):
    a = abs(x) + 0.5
    return (math.sin(x), math.cos(x), math.tan(x), math.atan(x), math.atan2(x, y), math.asin(x / 4),
            math.acos(x / 4), math.exp(x), math.log(a), math.pow(a, y), math.tanh(x), math.expm1(x / 2),
            math.log1p(a), math.sinh(x), math.cosh(x), math.sqrt(a))


def fingerprint() -> str:
    """16 hex digits: a hash of the C library's maths functions on fixed inputs."""
    digest = hashlib.sha256()
    for x, y in _inputs():
        digest.update(struct.pack("<16d", *_evaluations(x, y)))
    return digest.hexdigest()[:16]


def describe() -> dict:
    """What a run records of the arithmetic it ran with."""
    return {"libm_fingerprint": fingerprint(), "libm_pinned": is_pinned(),
            "libc": " ".join(platform.libc_ver()).strip(), "machine": platform.machine()}


class LibmMismatch(ValueError):
    """A process whose C library computes differently from the run's."""
