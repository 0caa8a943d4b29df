"""Coefficients of cpp/src/fastmath.hpp: near-minimax (Chebyshev) fits, in 50-digit arithmetic.

    python3 scripts/fastmath_coefficients.py      (needs mpmath: pip install mpmath)

Prints the C++ arrays pasted into fastmath.hpp, with the fit's largest error on its interval:
  atan(t) = t + t^3 A(t^2) on |t| <= tan(pi/8) (12 coefficients),
  sin(x) = x + x^3 S(x^2), cos(x) = 1 - x^2/2 + x^4 C(x^2) on |x| <= pi/4 (7 each),
and the three-part split of pi/2 for the reduction x - k pi/2 (Cody and Waite): the first
two parts have 33 significant bits, so k times them is exact for |k| < 2^20.
"""

import mpmath as mp

mp.mp.dps = 50


def fit(f, b, n):
    poly, err = mp.chebyfit(f, [mp.mpf(0), b], n, error=True)
    return poly, err  # highest power first


def cxx(name, poly):
    body = ",\n    ".join(repr(float(c)) for c in poly)
    return f"constexpr double {name}[] = {{\n    {body}}};"


def split(x, bits):
    e = mp.floor(mp.log(abs(x), 2)) + 1
    scale = mp.mpf(2) ** (bits - e)
    return mp.floor(x * scale + mp.mpf(0.5)) / scale


def main():
    t = mp.tan(mp.pi / 8)
    atan_a = lambda u: (mp.atan(mp.sqrt(u)) - mp.sqrt(u)) / (u * mp.sqrt(u)) if u > 0 else mp.mpf(-1) / 3
    a, ea = fit(atan_a, t**2, 12)
    q = (mp.pi / 4) ** 2
    sin_s = lambda u: (mp.sin(mp.sqrt(u)) - mp.sqrt(u)) / (u * mp.sqrt(u)) if u > 0 else mp.mpf(-1) / 6
    cos_c = lambda u: (mp.cos(mp.sqrt(u)) - 1 + u / 2) / (u * u) if u > 0 else mp.mpf(1) / 24
    s, es = fit(sin_s, q, 7)
    c, ec = fit(cos_c, q, 7)
    print(f"// atan: largest error {mp.nstr(ea * t**3, 3)} on |t| <= tan(pi/8)")
    print(cxx("kAtan", a))
    print(
        f"// sin: largest error {mp.nstr(es * (mp.pi / 4) ** 3, 3)}, cos: {mp.nstr(ec * (mp.pi / 4) ** 4, 3)} on |x| <= pi/4"
    )
    print(cxx("kSin", s))
    print(cxx("kCos", c))
    h = mp.pi / 2
    p1 = split(h, 33)
    p2 = split(h - p1, 33)
    p3 = h - p1 - p2
    print(f"constexpr double kPio2[3] = {{{float(p1)!r}, {float(p2)!r}, {float(p3)!r}}};")
    p4 = mp.pi / 4
    print(f"constexpr double kPio4[2] = {{{float(p4)!r}, {float(p4 - mp.mpf(float(p4)))!r}}};")


if __name__ == "__main__":
    main()
