"""The one compiled part: the policy's step in a fixed order of operations (policies/_forward.c).

Metadata and dependencies are in setup.cfg.  The flags forbid what would let the compiler change the
result from one machine to another: fast-math's reordering and the fusing of a multiply and an add.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "policies._forward",
            sources=["policies/_forward.c"],
            extra_compile_args=["-O2", "-fno-fast-math", "-ffp-contract=off"],
        )
    ]
)
