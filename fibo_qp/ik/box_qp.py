"""The small dense QP of one inverse kinematics step, and the solvers that can take it.

The joint-range and joint-velocity limits on hinge and slide joints are boxes on Δq (mink's ``ConfigurationLimit``
and ``VelocityLimit`` give G = [P; −P] with P a selection of identity rows), so the QP is::

    minimise ½ Δqᵀ H Δq + fᵀ Δq   subject to   lb ≤ Δq ≤ ub,   G Δq ≤ h,   A Δq = b

with G, h the rows of any other limit and A, b those of equality constraints (usually none). DAQP takes the box as
simple bounds, and G and A as constraint rows. The same minimiser as mink's stacked G Δq ≤ h form: the feasible
set is the same, and H is positive definite (damping > 0).

Pitfall: ``daqp.solve`` needs C-contiguous arrays; given a strided view (a block of a larger matrix) it returns a
wrong answer without a word. :class:`BoxQP` owns contiguous buffers for that reason, and hands DAQP ``memoryview``
objects of them, made once: the same memory, whose buffer DAQP's typed arguments acquire for fewer instructions
than a NumPy array's.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import daqp
import numpy as np
import qpsolvers
from qpsolvers.warnings import SparseConversionWarning

from fibo_qp.errors import ConfigError

#: Bound that DAQP reads as "no bound" (its ``DAQP_INF``).
INF = 1e30

#: Options for the solvers reached through qpsolvers: tight enough that the limits hold to 1e-6 rad/s.
SOLVER_OPTIONS: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iter": 100_000},
    "proxqp": {"eps_abs": 1e-10},
}

#: DAQP exit flags (https://darnstrom.github.io/daqp/parameters), for error messages.
DAQP_EXITFLAGS = {
    2: "soft optimal",
    1: "optimal",
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "nonconvex",
    -6: "initial working set overdetermined",
}


#: QP solvers the IK supports (``daqp`` is called directly, the others through qpsolvers).
SUPPORTED_SOLVERS = ("daqp", "osqp", "proxqp", "quadprog")


def installed_solvers() -> list[str]:
    """QP solvers that can be chosen with ``ik.solver``: the supported ones that qpsolvers finds installed."""
    return sorted(s for s in qpsolvers.available_solvers if s in SUPPORTED_SOLVERS)


def check_solver(name: object) -> str:
    """Check the ``ik.solver`` setting.

    Returns:
        The solver name.

    Raises:
        ConfigError: ``name`` is not an installed QP solver; the message lists the installed ones.
    """
    installed = installed_solvers()
    if not isinstance(name, str) or name not in installed:
        raise ConfigError(
            f"ik.solver: unknown or not installed QP solver {name!r}; installed solvers: "
            f"{', '.join(installed)} (choose one of them, or install one: pip install 'fibo_qp[solvers]')"
        )
    return name


class BoxQP:
    """A dense QP with box constraints, preallocated, solved in place.

    Fill :attr:`H`, :attr:`f`, :attr:`lb` and :attr:`ub` in place (DAQP reads these very arrays), then call
    :meth:`solve`.

    Args:
        n: Number of variables.
        solver: QP solver name (see :func:`check_solver`); ``"daqp"`` is called directly, the others through
            ``qpsolvers``.

    Attributes:
        Hf: H's rows then f, shape (n + 1, n) (one product can write both).
        H: Hessian, shape (n, n) [cost/rad²] (a view of Hf).
        H_diag: A view of H's diagonal, shape (n,).
        f: Linear term, shape (n,) [cost/rad].
        lb: Lower bounds on the variables, shape (n,) [rad].
        ub: Upper bounds on the variables, shape (n,) [rad].
        x: Last solution, shape (n,) [rad] (a new array after each successful solve).
        x_values: The last solution as a list of floats (likewise).
        G: Inequality rows G Δq ≤ h besides the box, shape (m, n), or None.
        h: Their bounds, shape (m,), or None.
        A: Equality rows A Δq = b, shape (p, n), or None.
        b: Their right-hand side, shape (p,), or None.

    Args:
        n: Number of variables.
        solver: QP solver name; ``"daqp"`` is called directly, the others through ``qpsolvers``.
        options: Keyword arguments for the solver (default: :data:`SOLVER_OPTIONS`' for it); with any, DAQP too is
            reached through ``qpsolvers``, which forwards them.
        check: Whether to check ``solver`` against :data:`SUPPORTED_SOLVERS` (else qpsolvers says if it is unknown).
    """

    def __init__(self, n: int, solver: str = "daqp", options: dict[str, Any] | None = None, check: bool = True):
        self.solver = check_solver(solver) if check else solver
        self.n = n
        self.G: np.ndarray | None = None
        self.h: np.ndarray | None = None
        self.A: np.ndarray | None = None
        self.b: np.ndarray | None = None
        self.Hf = np.zeros((n + 1, n))  # H's rows, then f: both C-contiguous views
        self.H, self.f = self.Hf[:n], self.Hf[n]
        self.H_diag = self.H.reshape(-1)[:: n + 1]
        self._Hf_flat: Any = self.Hf.reshape(-1).data  # a memoryview of the same memory: floats by index
        self._diagonal = range(0, n * n, n + 1)
        self.lb = np.full(n, -INF)
        self.ub = np.full(n, INF)
        self.x = np.zeros(n)
        self.x_values = [0.0] * n
        self._no_rows = np.zeros((0, n))
        self._sense = np.zeros(n, dtype=np.intc)
        #: daqp.solve's arguments for the box alone: views of H, f, no rows, ub, lb, sense (the arrays' memory).
        self._box_args = tuple(a.data for a in (self.H, self.f, self._no_rows, self.ub, self.lb, self._sense))
        self._options = SOLVER_OPTIONS.get(solver, {}) if options is None else options
        self._direct = solver == "daqp" and not self._options
        self._catch = check  # unchecked (mink's drop-in): let the solver's own errors through, as mink does
        self._exitflag: int | None = None
        self._finite = True
        self._raised = ""

    def add_to_diagonal(self, mu: float) -> None:
        """H += μ·I [cost/rad²], element by element (fewer instructions than ``H_diag += mu`` for small n)."""
        flat = self._Hf_flat
        for i in self._diagonal:
            flat[i] += mu

    @property
    def status(self) -> str:
        """The solver's status at the last :meth:`solve`, as text."""
        if self._exitflag is None:
            return "not solved"
        if self._direct:
            text = f"daqp exitflag {self._exitflag} ({DAQP_EXITFLAGS.get(self._exitflag, 'unknown')})"
        else:
            text = f"{self.solver}: {'solution found' if self._exitflag > 0 else 'no solution found'}"
            if self._raised:
                text += f" ({self._raised})"
        return text if self._finite else f"{text}, but the solution is not finite"

    def solve(self) -> bool:
        """Solve the QP; the minimiser lands in :attr:`x`.

        Returns:
            Whether an optimal, finite solution was found (:attr:`status` says more).
        """
        self._finite, self._raised = True, ""
        if self._direct and self.G is None and self.A is None:
            x, _, exitflag, _ = daqp.solve(*self._box_args)
            self._exitflag = int(exitflag)
        elif self._direct:
            x, exitflag = self._solve_daqp_rows()
            self._exitflag = int(exitflag)
        else:
            problem = qpsolvers.Problem(self.H, self.f, self.G, self.h, self.A, self.b, self.lb, self.ub)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", SparseConversionWarning)
                    warnings.filterwarnings("ignore", category=PendingDeprecationWarning, module="osqp")
                    solution = qpsolvers.solve_problem(problem, solver=self.solver, **self._options)
            except Exception as exc:  # the solver's own failure (osqp raises on lb > ub, for one)
                if not self._catch:
                    raise
                self._exitflag, self._raised = 0, f"{type(exc).__name__}: {exc}"
                return False
            x = solution.x
            self._exitflag = 1 if solution.found and x is not None else 0
        if self._exitflag <= 0:
            return False
        values = x.tolist()
        self._finite = math.isfinite(sum(values))  # inf or nan anywhere makes the sum so
        if self._finite:
            self.x, self.x_values = x, values  # the solver's own new array
        return self._finite

    def _solve_daqp_rows(self) -> tuple[np.ndarray, int]:
        """DAQP with the box as simple bounds and G, A as constraint rows (equalities: sense 5), as qpsolvers does."""
        rows = [M for M in (self.G, self.A) if M is not None]
        upper = [self.ub] + [v for v in (self.h, self.b) if v is not None]
        m_ineq = 0 if self.G is None else self.G.shape[0]
        m_eq = 0 if self.A is None else self.A.shape[0]
        A_tot = np.ascontiguousarray(np.vstack(rows), dtype=float)
        bupper = np.ascontiguousarray(np.concatenate(upper), dtype=float)
        blower = np.concatenate([self.lb, np.full(m_ineq + m_eq, -INF)])
        sense = np.zeros(self.n + m_ineq + m_eq, dtype=np.intc)
        sense[self.n + m_ineq :] = 5
        x, _, exitflag, _ = daqp.solve(self.H, self.f, A_tot, bupper, blower, sense)
        return x, exitflag
