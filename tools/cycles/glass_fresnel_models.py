#!/usr/bin/env python3
"""Where Cycles 3.4's rough Glass BSDF and Mitsuba's roughdielectric part: one air-glass interface
(GGX, isotropic alpha, relative IOR eta), the fraction of incident flux reflected and transmitted
at incidence cos(theta), under both models, by Monte Carlo over the visible normals (Heitz 2018).

- roughdielectric (Walter et al. 2007; Mitsuba, ours): each microfacet m reflects F(i.m) and
  transmits 1 - F(i.m); the outgoing direction is then masked by G1(o, m).
- Cycles 3.4 Glass BSDF, GGX: a reflection closure of weight F(n.i) (n the shading normal) and a
  refraction closure of weight 1 - F(n.i), neither with a Fresnel factor of its own; each masked
  by G1(o, m) the same way.
Flux, not radiance: no 1/eta^2 factor (it cancels through a closed object anyway).

    python3 tools/cycles/glass_fresnel_models.py [--alpha 0.2] [--eta 1.5] [--samples 200000]
"""
import argparse
import math
import random


def fresnel_dielectric(cos_i, eta):
    """Unpolarised Fresnel reflectance for light arriving at cos_i > 0 from the outside."""
    sin_t2 = (1 - cos_i * cos_i) / (eta * eta)
    if sin_t2 >= 1:
        return 1.0
    cos_t = math.sqrt(1 - sin_t2)
    rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    return 0.5 * (rs * rs + rp * rp)


def g1(alpha, w, m):
    """Smith masking of GGX for direction w (unit, z = normal) and microfacet m."""
    if (w[0] * m[0] + w[1] * m[1] + w[2] * m[2]) * w[2] <= 0:
        return 0.0
    cos2 = w[2] * w[2]
    tan2 = (1 - cos2) / cos2
    return 2 / (1 + math.sqrt(1 + alpha * alpha * tan2))


def visible_normal(alpha, w, u1, u2):
    """A GGX microfacet normal seen from w, by Heitz 2018's construction."""
    vh = (alpha * w[0], alpha * w[1], w[2])
    n = math.sqrt(vh[0] ** 2 + vh[1] ** 2 + vh[2] ** 2)
    vh = (vh[0] / n, vh[1] / n, vh[2] / n)
    l2 = vh[0] ** 2 + vh[1] ** 2
    t1 = (-vh[1] / math.sqrt(l2), vh[0] / math.sqrt(l2), 0.0) if l2 > 0 else (1.0, 0.0, 0.0)
    t2 = (vh[1] * t1[2] - vh[2] * t1[1], vh[2] * t1[0] - vh[0] * t1[2], vh[0] * t1[1] - vh[1] * t1[0])
    r, phi = math.sqrt(u1), 2 * math.pi * u2
    p1 = r * math.cos(phi)
    s = 0.5 * (1 + vh[2])
    p2 = (1 - s) * math.sqrt(max(0.0, 1 - p1 * p1)) + s * r * math.sin(phi)
    p3 = math.sqrt(max(0.0, 1 - p1 * p1 - p2 * p2))
    nh = [t1[k] * p1 + t2[k] * p2 + vh[k] * p3 for k in range(3)]
    m = (alpha * nh[0], alpha * nh[1], max(0.0, nh[2]))
    n = math.sqrt(m[0] ** 2 + m[1] ** 2 + m[2] ** 2)
    return (m[0] / n, m[1] / n, m[2] / n)


def split(alpha, eta, cos_i, samples, rng):
    """(R, T) of roughdielectric and of Cycles' glass at incidence cos_i."""
    wi = (math.sqrt(1 - cos_i * cos_i), 0.0, cos_i)
    f_macro = fresnel_dielectric(cos_i, eta)
    walter_r = walter_t = cycles_r = cycles_t = 0.0
    for _ in range(samples):
        m = visible_normal(alpha, wi, rng.random(), rng.random())
        c = wi[0] * m[0] + wi[1] * m[1] + wi[2] * m[2]
        wr = tuple(2 * c * m[k] - wi[k] for k in range(3))
        gr = g1(alpha, wr, m) if wr[2] > 0 else 0.0
        f = fresnel_dielectric(c, eta)
        gt = 0.0
        sin_t2 = (1 - c * c) / (eta * eta)
        if sin_t2 < 1:
            cos_t = math.sqrt(1 - sin_t2)
            wt = tuple(-wi[k] / eta + (c / eta - cos_t) * m[k] for k in range(3))
            gt = g1(alpha, wt, m) if wt[2] < 0 else 0.0
        walter_r += f * gr
        walter_t += (1 - f) * gt
        cycles_r += f_macro * gr
        cycles_t += (1 - f_macro) * gt
    n = float(samples)
    return walter_r / n, walter_t / n, cycles_r / n, cycles_t / n


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--alpha", type=float, default=0.2)
    p.add_argument("--eta", type=float, default=1.5)
    p.add_argument("--samples", type=int, default=200000)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = random.Random(a.seed)
    print("GGX alpha %g, eta %g, %d samples per angle (same samples for both models)"
          % (a.alpha, a.eta, a.samples))
    print("%-8s %-26s %-26s %s" % ("cos_i", "roughdielectric R T", "Cycles glass R T",
                                    "Cycles - roughdielectric: R T total"))
    for cos_i in (1.0, 0.9, 0.7, 0.5, 0.3, 0.2, 0.1, 0.05):
        wr, wt, cr, ct = split(a.alpha, a.eta, cos_i, a.samples, rng)
        print("%-8.2f %.5f %.5f            %.5f %.5f            %+.5f %+.5f %+.5f"
              % (cos_i, wr, wt, cr, ct, cr - wr, ct - wt, cr + ct - wr - wt))


main()
