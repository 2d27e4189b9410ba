"""Sum of several signals with signs."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from .specialise import ElementMath
from .vectors import same_sizes


class Sum(Block):
    """Add and subtract signals of equal size, elementwise.

    y = s_1 u1 + s_2 u2 + ... + s_n un, with s_i = +1 or -1 from the i-th character of
    signs ("+-" gives y = u1 - u2). One input u1..un per sign; shown for the default "++".
    """

    type_name = "sum"
    inputs = (Port("u1", size=INHERIT, doc="first term"),
              Port("u2", size=INHERIT, doc="second term"))
    outputs = (Port("y", size=INHERIT, doc="the signed sum"),)
    params = (Param("signs", kind="str", default="++",
                    doc="one + or - per input, e.g. '+-+' for y = u1 - u2 + u3"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        if not self.signs or set(self.signs) - {"+", "-"}:
            raise ParameterError(f"expects a string of + and - characters, got "
                                 f"{self.signs!r}", "signs", hint="e.g. '+-' for u1 - u2")

    def port_specs(self):
        ins = tuple(Port(f"u{i}", size=INHERIT, doc=f"term {i} (sign {s})")
                    for i, s in enumerate(self.signs, 1))
        return ins, self.outputs

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        return {"y": same_sizes(in_sizes, [f"u{i}" for i in range(1, len(self.signs) + 1)],
                                "signs")}

    def initialize(self, ctx) -> None:
        terms = [(1.0 if s == "+" else -1.0, getattr(self, f"u{i}"))
                 for i, s in enumerate(self.signs, 1)]
        rows = [[{"s": s, "u": (u, i)} for s, u in terms] for i in range(len(self.y))]
        self._math = ElementMath(signed, self.y, rows, start=0.0)
        self.output = self._math.compile("sum_output", owner=self)
        self.use_kernel([1.0 if s == "+" else -1.0 for s in self.signs], interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def signed(s, u):
    """The math of the sum, per term: s u (s = +1 or -1), added to 0.0 left to right."""
    return s * u


def sum_output(t, p, x, z, u, y):
    """Kernel: p = the signs (+1.0 / -1.0), one per input."""
    out = y[0]
    for i in range(len(out)):
        acc = 0.0
        for j in range(len(p)):
            acc = acc + signed(p[j], u[j][i])
        out[i] = acc


Sum.kernel = Kernel(output=sum_output)
