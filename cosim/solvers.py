"""Fixed-step explicit Runge-Kutta solvers for the diagram's continuous states.

All continuous states are advanced together from t to t+h. Before each stage after the
first, the engine sets the stage states and re-evaluates the outputs of the continuous-time
blocks that the derivatives depend on (``minor(t_stage)``: Simulink's minor time steps);
discrete blocks hold their outputs. Methods (Butcher tableaus in ``METHODS``):

- ``euler``: 1st order.
- ``rk4``: classical 4th-order Runge-Kutta.
- ``bs3``: Bogacki-Shampine 3rd order (c = 0, 1/2, 3/4; b = 2/9, 1/3, 4/9), Simulink's
  fixed-step ode3, the solver the paper used. The 4th (FSAL) stage only serves the
  embedded error estimate of variable-step use, so a fixed step needs three stages.

This module holds the one definition of each method: its :class:`Tableau`, whose
:meth:`~Tableau.stage_terms` and :meth:`~Tableau.final_terms` say which terms each update
sums and in what order, and the interpreted stepper :func:`make_stepper`, the reference.
:mod:`cosim.codegen` emits the same arithmetic from the same tableau, in the same order,
unrolled (tests check the two agree bit for bit).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge-Kutta method: nodes ``c``, lower-triangle rows ``a``, weights ``b``
    over the common denominator ``den``: x(t+h) = x0 + (h/den) * sum b_s k_s."""

    name: str
    order: int
    c: tuple[float, ...]
    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    den: float = 1.0

    @property
    def stages(self) -> int:
        return len(self.c)

    def stage_terms(self, s: int) -> list[tuple[int, float]]:
        """(j, a[s][j]) for the nonzero coefficients of stage s: x_s = x0 + h * sum a*k_j."""
        return [(j, coef) for j, coef in enumerate(self.a[s]) if coef]

    def final_terms(self) -> list[tuple[int, float]]:
        """(s, b[s]) for every stage: x(t+h) = x0 + (h/den) * sum b*k_s."""
        return list(enumerate(self.b))


METHODS: dict[str, Tableau] = {m.name: m for m in (
    Tableau("euler", 1, (0.0,), ((),), (1.0,)),
    Tableau("rk4", 4, (0.0, 0.5, 0.5, 1.0), ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
            (1 / 6, 1 / 3, 1 / 3, 1 / 6)),
    Tableau("bs3", 3, (0.0, 0.5, 0.75), ((), (0.5,), (0.0, 0.75)), (2 / 9, 1 / 3, 4 / 9)),
)}
"""The diagram's solvers (``simulation.solver``)."""

RK4_FACTORED = Tableau("rk4", 4, METHODS["rk4"].c, METHODS["rk4"].a, (1.0, 2.0, 2.0, 1.0), 6.0)
"""Classical RK4 written as x0 + h/6 (k1 + 2 k2 + 2 k3 + k4), as C implementations (the
test FMUs' doStep) write it; :func:`cosim.testing.integrate` uses it so that a Python block
integrated alone matches such an FMU bit for bit. It rounds differently from
``METHODS["rk4"]`` (whose traces stay as they are) in the last bit."""


def tableau(method: str | Tableau) -> Tableau:
    """The method's tableau; ValueError naming the choices if there is none."""
    if isinstance(method, Tableau):
        return method
    try:
        return METHODS[method]
    except KeyError:
        raise ValueError(f"unknown solver {method!r} (choose one of "
                         f"{', '.join(METHODS)})") from None


def _combine(x0: list, coefs: Sequence[tuple[float, list]], h: float) -> list:
    """x0 + h * (c1*k1 + c2*k2 + ...), summed left to right as the generated code does."""
    out = []
    for e, a in enumerate(x0):
        acc = None
        for c, k in coefs:
            term = c * k[e]
            acc = term if acc is None else acc + term
        out.append(a + h * (acc if acc is not None else 0.0))
    return out


def make_stepper(method: str | Tableau, xs: Sequence[list], derivs: Sequence[Callable],
                 minor: Callable[[float], None]) -> Callable[[float, float], None]:
    """Return ``step(t, h)`` advancing every list in ``xs`` in place.

    ``derivs[i](t)`` returns d(xs[i])/dt from the current (stage) states and inputs.
    """
    tab = tableau(method)
    c = tab.c
    stage_terms = [tab.stage_terms(s) for s in range(tab.stages)]
    final_terms = tab.final_terms()
    den = tab.den
    xs, derivs = list(xs), list(derivs)

    def step(t: float, h: float) -> None:
        x0 = [x[:] for x in xs]
        ks: list[list] = []
        for s in range(len(c)):
            ts = t
            if s:
                ts = t + c[s] * h
                for i, x in enumerate(xs):
                    x[:] = _combine(x0[i], [(coef, ks[j][i]) for j, coef in stage_terms[s]], h)
                minor(ts)
            ks.append([d(ts) for d in derivs])
        hb = h if den == 1.0 else h / den
        for i, x in enumerate(xs):
            x[:] = _combine(x0[i], [(coef, ks[s][i]) for s, coef in final_terms], hb)
    return step
