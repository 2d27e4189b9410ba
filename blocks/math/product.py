"""Elementwise product and quotient of several signals."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Param, Port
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
        ports = [getattr(self, f"u{i}") for i in range(1, len(self.ops) + 1)]
        self._num = tuple(u for u, op in zip(ports, self.ops) if op == "*")
        self._den = tuple(u for u, op in zip(ports, self.ops) if op == "/")
        self._den_names = tuple(f"u{i}" for i, op in enumerate(self.ops, 1) if op == "/")

    def output(self, t: float) -> None:
        """y_i = (product of the * inputs' element i) / (product of the / inputs')."""
        y, num, den = self.y, self._num, self._den
        for i in range(len(y)):
            p = 1.0
            for u in num:
                p *= u[i]
            if den:
                q = 1.0
                for u in den:
                    q *= u[i]
                if q == 0.0:
                    self._divided_by_zero(i)
                p /= q
            y[i] = p

    def _divided_by_zero(self, i: int) -> None:
        raise BlockError("division by zero", port=self._zero_port(i))

    def _zero_port(self, i: int) -> str:
        for name, u in zip(self._den_names, self._den):
            if u[i] == 0.0:
                return name
        return self._den_names[0]  # the product of the divisors underflowed
