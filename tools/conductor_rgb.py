#!/usr/bin/env python3
"""Turns Mitsuba 3's measured conductor data (eta and k spectra, one `.spd` file each) into the RGB
values Mitsuba 3's RGB variants use, and writes renderer/bsdf/conductor_table.cpp.

Usage: tools/conductor_rgb.py IOR_FOLDER > renderer/bsdf/conductor_table.cpp
IOR_FOLDER is the `ior/` folder of the mitsuba-data repository (Mitsuba 3's resources/data).

What Mitsuba 3 does in an RGB variant (ior.h, ior_from_file -> spectrum_list_to_srgb with
bounded = false and no illuminant), reproduced here step by step:
  * 1000 wavelengths w_i = 360 + i/999 * 470 nm, i = 0..999; those outside the file's range are
    skipped (the spectrum is zero there);
  * at each, the file's values interpolated linearly, times the CIE 1931 2-degree colour matching
    functions (the 5 nm table below, 360..830 nm, itself interpolated linearly);
  * the sum times 470 / 1000 / 106.7502593994140625 (Mitsuba's Y normalisation): XYZ;
  * XYZ to linear sRGB with Mitsuba's matrix; negative components clamped to 0.
No white balance: a constant spectrum v maps to about (1.205, 0.948, 0.909) v (illuminant E in
sRGB), exactly as Mitsuba's RGB mode sees it.
"""
import os
import sys

# CIE 1931 2-degree colour matching functions, 360..830 nm in steps of 5 nm (CIE 15:2004 data).
CIE_X = [
    0.0001299, 0.0002321, 0.0004149, 0.0007416, 0.001368, 0.002236, 0.004243, 0.00765, 0.01431,
    0.02319, 0.04351, 0.07763, 0.13438, 0.21477, 0.2839, 0.3285, 0.34828, 0.34806, 0.3362, 0.3187,
    0.2908, 0.2511, 0.19536, 0.1421, 0.09564, 0.05795001, 0.03201, 0.0147, 0.0049, 0.0024, 0.0093,
    0.0291, 0.06327, 0.1096, 0.1655, 0.2257499, 0.2904, 0.3597, 0.4334499, 0.5120501, 0.5945,
    0.6784, 0.7621, 0.8425, 0.9163, 0.9786, 1.0263, 1.0567, 1.0622, 1.0456, 1.0026, 0.9384,
    0.8544499, 0.7514, 0.6424, 0.5419, 0.4479, 0.3608, 0.2835, 0.2187, 0.1649, 0.1212, 0.0874,
    0.0636, 0.04677, 0.0329, 0.0227, 0.01584, 0.01135916, 0.008110916, 0.005790346, 0.004109457,
    0.002899327, 0.00204919, 0.001439971, 0.0009999493, 0.0006900786, 0.0004760213, 0.0003323011,
    0.0002348261, 0.0001661505, 0.000117413, 8.307527e-05, 5.870652e-05, 4.150994e-05,
    2.935326e-05, 2.067383e-05, 1.455977e-05, 1.025398e-05, 7.221456e-06, 5.085868e-06,
    3.581652e-06, 2.522525e-06, 1.776509e-06, 1.251141e-06,
]
CIE_Y = [
    3.917e-06, 6.965e-06, 1.239e-05, 2.202e-05, 3.9e-05, 6.4e-05, 0.00012, 0.000217, 0.000396,
    0.00064, 0.00121, 0.00218, 0.004, 0.0073, 0.0116, 0.01684, 0.023, 0.0298, 0.038, 0.048, 0.06,
    0.0739, 0.09098, 0.1126, 0.13902, 0.1693, 0.20802, 0.2586, 0.323, 0.4073, 0.503, 0.6082, 0.71,
    0.7932, 0.862, 0.9148501, 0.954, 0.9803, 0.9949501, 1, 0.995, 0.9786, 0.952, 0.9154, 0.87,
    0.8163, 0.757, 0.6949, 0.631, 0.5668, 0.503, 0.4412, 0.381, 0.321, 0.265, 0.217, 0.175,
    0.1382, 0.107, 0.0816, 0.061, 0.04458, 0.032, 0.0232, 0.017, 0.01192, 0.00821, 0.005723,
    0.004102, 0.002929, 0.002091, 0.001484, 0.001047, 0.00074, 0.00052, 0.0003611, 0.0002492,
    0.0001719, 0.00012, 8.48e-05, 6e-05, 4.24e-05, 3e-05, 2.12e-05, 1.499e-05, 1.06e-05,
    7.4657e-06, 5.2578e-06, 3.7029e-06, 2.6078e-06, 1.8366e-06, 1.2934e-06, 9.1093e-07,
    6.4153e-07, 4.5181e-07,
]
CIE_Z = [
    0.0006061, 0.001086, 0.001946, 0.003486, 0.006450001, 0.01054999, 0.02005001, 0.03621,
    0.06785001, 0.1102, 0.2074, 0.3713, 0.6456, 1.0390501, 1.3856, 1.62296, 1.74706, 1.7826,
    1.77211, 1.7441, 1.6692, 1.5281, 1.28764, 1.0419, 0.8129501, 0.6162, 0.46518, 0.3533, 0.272,
    0.2123, 0.1582, 0.1117, 0.07824999, 0.05725001, 0.04216, 0.02984, 0.0203, 0.0134, 0.008749999,
    0.005749999, 0.0039, 0.002749999, 0.0021, 0.0018, 0.001650001, 0.0014, 0.0011, 0.001, 0.0008,
    0.0006, 0.00034, 0.00024, 0.00019, 0.0001, 4.999999e-05, 3e-05, 2e-05, 1e-05, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0,
]

CIE_MIN, CIE_MAX, CIE_SAMPLES = 360.0, 830.0, 95
Y_NORMALIZATION = 1.0 / 106.7502593994140625
XYZ_TO_SRGB = [(3.240479, -1.537150, -0.498535),
               (-0.969256, 1.875991, 0.041556),
               (0.055648, -0.204043, 1.057311)]


def read_spd(path):
    """(wavelengths, values) of a Mitsuba .spd file: '#' starts a comment, two numbers a line."""
    wavelengths, values = [], []
    with open(path) as f:
        for line in f:
            line = line.split('#', 1)[0].split()
            if not line:
                continue
            if len(line) != 2:
                raise SystemExit(f"{path}: expected 'wavelength value' on a line, got {line}")
            wavelengths.append(float(line[0]))
            values.append(float(line[1]))
    if len(wavelengths) < 2 or wavelengths != sorted(wavelengths):
        raise SystemExit(f"{path}: needs two or more wavelengths in increasing order")
    return wavelengths, values


def cmf(w):
    """The three matching functions at w nm, linear between the table's 5 nm samples."""
    t = (w - CIE_MIN) * ((CIE_SAMPLES - 1) / (CIE_MAX - CIE_MIN))
    i0 = min(max(int(t), 0), CIE_SAMPLES - 2)
    a = t - i0
    return tuple((1 - a) * table[i0] + a * table[i0 + 1] for table in (CIE_X, CIE_Y, CIE_Z))


def spectrum_to_rgb(wavelengths, values):
    steps = 1000
    xyz = [0.0, 0.0, 0.0]
    for i in range(steps):
        w = CIE_MIN + (i / (steps - 1)) * (CIE_MAX - CIE_MIN)
        if w < wavelengths[0] or w > wavelengths[-1]:
            continue
        # The last interval whose start is <= w (the end point belongs to the last interval).
        j = 0
        while j + 2 < len(wavelengths) and wavelengths[j + 1] <= w:
            j += 1
        w0, w1, v0, v1 = wavelengths[j], wavelengths[j + 1], values[j], values[j + 1]
        v = ((w - w1) * v0 + (w0 - w) * v1) / (w0 - w1)
        c = cmf(w)
        for k in range(3):
            xyz[k] += c[k] * v
    scale = (CIE_MAX - CIE_MIN) * Y_NORMALIZATION / steps
    xyz = [x * scale for x in xyz]
    rgb = [sum(m * x for m, x in zip(row, xyz)) for row in XYZ_TO_SRGB]
    return [max(c, 0.0) for c in rgb]


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    folder = sys.argv[1]
    names = sorted({f[:-len('.eta.spd')] for f in os.listdir(folder) if f.endswith('.eta.spd')})
    rows = []
    for name in names:
        eta = spectrum_to_rgb(*read_spd(os.path.join(folder, name + '.eta.spd')))
        k = spectrum_to_rgb(*read_spd(os.path.join(folder, name + '.k.spd')))
        rows.append((name, eta, k))
    print("// Generated by tools/conductor_rgb.py from Mitsuba 3's measured spectra (mitsuba-data, ior/):")
    print("// each material's eta and k turned into RGB as Mitsuba 3's RGB variants do. Do not edit.")
    print('#include "renderer/bsdf/ior.h"')
    print()
    print("namespace darkroom {")
    print()
    print("const std::vector<NamedConductor>& named_conductors() {")
    print("  static const std::vector<NamedConductor> table = {")
    for name, eta, k in rows:
        e = ", ".join("%.6ff" % c for c in eta)
        kk = ", ".join("%.6ff" % c for c in k)
        print(f'      {{"{name}", Color({e}), Color({kk})}},')
    print("  };")
    print("  return table;")
    print("}")
    print()
    print("}  // namespace darkroom")


if __name__ == "__main__":
    main()
