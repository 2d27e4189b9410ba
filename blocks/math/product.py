"""Elementwise product and quotient of several signals."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, jitable
from cosim.errors import BlockError, ParameterError

from .vectors import same_sizes


class Product(Block):
    """Multiply and divide signals of equal size, elementwise.

    y = u1^e_1 * u2^e_2 * ... * un^e_n, with e_i = +1 for '*' and -1 for '/' from the i-th
    character of ops ("*/" gives y = u1 / u2, "/" gives 1 / u1). One input per character;
    shown for the default "**".
    """

    type_name = "product"
    inputs = (Port("u1", size=INHERIT, doc="first factor"),
              Port("u2", size=INHERIT, doc="second factor"))
    outputs = (Port("y", size=INHERIT, doc="the elementwise product"),)
    params = (Param("ops", kind="str", default="**",
                    doc="one * (multiply) or / (divide) per input, e.g. '**/' for u1 u2 / u3"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        if not self.ops or set(self.ops) - {"*", "/"}:
            raise ParameterError(f"expects a string of * and / characters, got "
                                 f"{self.ops!r}", "ops", hint="e.g. '*/' for u1 / u2")

    def port_specs(self):
        ins = tuple(Port(f"u{i}", size=INHERIT, doc=f"factor {i} (op {op})")
                    for i, op in enumerate(self.ops, 1))
        return ins, self.outputs

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        return {"y": same_sizes(in_sizes, [f"u{i}" for i in range(1, len(self.ops) + 1)],
                                "ops")}

    def initialize(self, ctx) -> None:
        # p: +1 (multiply) or -1 (divide) per input; z: 1 + the input found zero, 0 none
        self.use_kernel([1.0 if op == "*" else -1.0 for op in self.ops], [0.0])
        z, f = self.kernel_data()[1], self.output

        def output(t: float) -> None:
            f(t)
            if z[0] != 0.0:
                raise BlockError("division by zero", port=self.zero_port())
        self.output = output

    def zero_port(self) -> str:
        """The divisor input the kernel found zero (recorded in z)."""
        return f"u{int(self.kernel_data()[1][0])}"

    def kernel_check(self) -> str | None:
        if self.kernel_data()[1][0] != 0.0:
            return f"division by zero (input {self.zero_port()})"
        return None


def product_output(t, p, x, z, u, y):
    """Kernel: y_i = (product of the * inputs' element i) / (product of the / inputs');
    a zero divisor makes y_i NaN and records the input (the first zero one) in z."""
    out = y[0]
    for i in range(len(out)):
        num, den, zero = 1.0, 1.0, 0
        for k in range(len(p)):
            if p[k] == 1.0:
                num *= u[k][i]
            else:
                den *= u[k][i]
                if zero == 0 and u[k][i] == 0.0:
                    zero = k + 1
        if den == 0.0:
            if z[0] == 0.0:
                z[0] = float(zero if zero else first_divisor(p))
            out[i] = math.nan
        else:
            out[i] = num / den                    # exact for den = 1.0 (no divisor)


@jitable
def first_divisor(p):
    """1 + the index of the first / input (the product of divisors underflowed to 0)."""
    for k in range(len(p)):
        if p[k] != 1.0:
            return k + 1
    return 1


Product.kernel = Kernel(output=product_output)
