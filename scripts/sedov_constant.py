#!/usr/bin/env python3
"""The Sedov-Taylor constant xi0 of R(t) = xi0 (E t^2 / rho0)^(1/(n+2)) for a point blast in
n = 1, 2, 3 dimensions (planar, cylindrical, spherical) and a given gamma.

Integrates the self-similar Euler equations (Sedov 1959; Landau & Lifshitz, Fluid Mechanics,
section 106) from the strong shock at xi = 1 inwards, v = U f(xi), rho = rho0 g(xi),
p = rho0 U^2 h(xi), U = dR/dt = delta R / t, delta = 2 / (n + 2):
  (f - xi) g' + g f'                = -(n - 1) g f / xi
  (f - xi) f' + h' / g              = -(delta - 1) / delta f
  (f - xi) (h'/h - gamma g'/g)      = -2 (delta - 1) / delta
with the strong-shock values f = 2/(gamma+1), g = (gamma+1)/(gamma-1), h = 2/(gamma+1) at
xi = 1, and E = rho0 delta^2 R^(n+2) t^-2 S_n I, I = int_0^1 (g f^2/2 + h/(gamma-1)) xi^(n-1) dxi,
S_n = 2, 2 pi, 4 pi, so xi0 = (delta^2 S_n I)^(-1/(n+2)). Pure Python (RK4).
Check: n = 3, gamma = 1.4 gives 1.033 (Taylor 1950's 1.033); n = 2, gamma = 1.4: 1.004.
"""
import math
import sys


def solve3(a, b):
    # Cramer's rule for a 3x3 system
    def det(m):
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    d = det(a)
    out = []
    for k in range(3):
        m = [row[:] for row in a]
        for i in range(3):
            m[i][k] = b[i]
        out.append(det(m) / d)
    return out


def xi0(n, gamma, steps=200000, xi_end=1e-4):
    delta = 2.0 / (n + 2)
    k = (delta - 1) / delta

    def rhs(xi, y):
        f, g, h = y
        a = [[g, f - xi, 0.0],
             [f - xi, 0.0, 1.0 / g],
             [0.0, -(f - xi) * gamma / g, (f - xi) / h]]
        b = [-(n - 1) * g * f / xi, -k * f, -2 * k]
        return solve3(a, b)

    y = [2 / (gamma + 1), (gamma + 1) / (gamma - 1), 2 / (gamma + 1)]
    xi = 1.0
    dxi = -(1.0 - xi_end) / steps
    integrand = lambda xi, y: (y[1] * y[0] ** 2 / 2 + y[2] / (gamma - 1)) * xi ** (n - 1)
    I = 0.0
    prev = integrand(xi, y)
    for _ in range(steps):
        k1 = rhs(xi, y)
        k2 = rhs(xi + dxi / 2, [y[i] + dxi / 2 * k1[i] for i in range(3)])
        k3 = rhs(xi + dxi / 2, [y[i] + dxi / 2 * k2[i] for i in range(3)])
        k4 = rhs(xi + dxi, [y[i] + dxi * k3[i] for i in range(3)])
        y = [y[i] + dxi / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(3)]
        xi += dxi
        cur = integrand(xi, y)
        I += -dxi * 0.5 * (prev + cur)  # trapezoid
        prev = cur
    S = {1: 2.0, 2: 2 * math.pi, 3: 4 * math.pi}[n]
    return (delta ** 2 * S * I) ** (-1.0 / (n + 2))


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    gamma = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0 / 3.0
    print(f"n = {n}, gamma = {gamma:.6g}: xi0 = {xi0(n, gamma):.5f}")
