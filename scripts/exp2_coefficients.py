"""Derives the polynomial for 2^r on |r| <= 1/2 in `crates/slung-core/src/power.rs`.

The degree-11 polynomial interpolating 2^r at the 12 Chebyshev nodes of [-1/2, 1/2], in
60-digit decimal arithmetic, its coefficients rounded to doubles. Prints them and the
largest relative error of the rounded polynomial (evaluated exactly) on a fine grid:
2.0e-17, below the double rounding of the result. Run: ``python scripts/exp2_coefficients.py``.
"""

from __future__ import annotations

from decimal import Decimal, getcontext

getcontext().prec = 60
DEGREE = 11


def cos(x: Decimal) -> Decimal:
    total, term, i = Decimal(0), Decimal(1), 0
    while abs(term) > Decimal(10) ** -58:
        total += term
        i += 2
        term = -term * x * x / (i * (i - 1))
    return total


def solve(a: list[list[Decimal]], b: list[Decimal]) -> list[Decimal]:
    """Gauss-Jordan elimination with partial pivoting."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]
                m[r] = [m[r][k] - f * m[c][k] for k in range(n + 1)]
    return [m[i][n] / m[i][i] for i in range(n)]


def power(x: Decimal, j: int) -> Decimal:
    return x**j if j else Decimal(1)


def main() -> None:
    ln2 = Decimal(2).ln()
    pi = Decimal("3.14159265358979323846264338327950288419716939937510582097494")
    n = DEGREE + 1
    nodes = [Decimal("0.5") * cos(pi * (2 * k + 1) / (2 * n)) for k in range(n)]
    exact = [(x * ln2).exp() for x in nodes]
    vandermonde = [[power(x, j) for j in range(n)] for x in nodes]
    coefficients = [float(c) for c in solve(vandermonde, exact)]
    worst = Decimal(0)
    for i in range(-2000, 2001):
        x = Decimal(i) / 4000
        p = sum(Decimal(c) * power(x, j) for j, c in enumerate(coefficients))
        worst = max(worst, abs(p / (x * ln2).exp() - 1))
    for j, c in enumerate(coefficients):
        print(f"c{j} = {c!r}")
    print(f"largest relative error on |r| <= 1/2: {float(worst):.2e}")


if __name__ == "__main__":
    main()
