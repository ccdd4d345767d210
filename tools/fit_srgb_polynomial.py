#!/usr/bin/env python3
"""Fits m^(5/12) on [1, 2) by Chebyshev interpolation, in the power basis of x = m - 1.

The tone mapper's sRGB encode is c^(1/2.4) = 2^(5e/12) * m^(5/12) for c = m * 2^e. This prints
the coefficients for core/tonemap/body.h and the worst relative error of each degree, and
counts how many 8-bit sRGB codes (over a dense sweep of c) come out different from the exact
double-precision encode. Pure Python: run it, paste the constants.
"""
import math


def cheb_fit(f, n):
    nodes = [math.cos(math.pi * (k + 0.5) / (n + 1)) for k in range(n + 1)]  # in [-1, 1]
    xs = [(t + 1) / 2 for t in nodes]  # x in [0, 1]
    ys = [f(x) for x in xs]
    # Solve the Vandermonde system in x (n <= 6: well conditioned enough in double).
    a = [[x ** j for j in range(n + 1)] + [y] for x, y in zip(xs, ys)]
    for c in range(n + 1):
        p = max(range(c, n + 1), key=lambda r: abs(a[r][c]))
        a[c], a[p] = a[p], a[c]
        for r in range(n + 1):
            if r != c:
                k = a[r][c] / a[c][c]
                a[r] = [u - k * v for u, v in zip(a[r], a[c])]
    return [a[i][n + 1] / a[i][i] for i in range(n + 1)]


def f32(v):
    import struct
    return struct.unpack("f", struct.pack("f", v))[0]


def srgb_exact(c):
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def main():
    f = lambda x: (1 + x) ** (5 / 12)
    for n in (2, 3, 4, 5):
        coef = [f32(v) for v in cheb_fit(f, n)]
        worst = 0
        for i in range(20001):
            x = i / 20000
            p = 0
            for c in reversed(coef):
                p = p * x + c
            worst = max(worst, abs(p - f(x)) / f(x))
        wrong = total = 0
        c = 0.0031309
        while c < 1:
            e = math.floor(math.log2(c))
            m = c / 2 ** e
            p = 0
            for k in reversed(coef):
                p = p * (m - 1) + k
            v = 1.055 * (p * 2 ** (5 * e / 12)) - 0.055
            wrong += int(v * 255 + 0.5) != int(srgb_exact(c) * 255 + 0.5)
            total += 1
            c *= 1.0001
        print(f"degree {n}: max rel error {worst:.2e}, codes differing {wrong}/{total} ({100*wrong/total:.3f} %)")
        print("  " + ", ".join(f"{v:.9g}f" for v in coef))


if __name__ == "__main__":
    main()
