// Colour conversions the scene parser needs: sRGB-encoded values and sampled spectra to the
// linear (Rec. 709 primaries) RGB the renderer works in.
#pragma once

#include <utility>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

// The sRGB electro-optical transfer function (IEC 61966-2-1), per component.
float srgb_to_linear(float encoded);
Color srgb_to_linear(const Color& encoded);

// A piecewise-linear spectrum given as (wavelength nm, value) pairs, sorted by wavelength and
// zero outside them (as Mitsuba's InterpolatedSpectrum), projected on the CIE 1931 2-degree
// matching functions and converted XYZ -> linear sRGB. The result is white-balanced so that a
// constant spectrum of value v maps to grey (v, v, v): reflectances stay reflectances.
Color spectrum_to_rgb(const std::vector<std::pair<float, float>>& samples);

// The same spectrum as Mitsuba 3 reads it in its RGB modes: XYZ scaled so that a constant 1 has
// Y = 1, to linear sRGB without white balance (a constant spectrum is the equal-energy white,
// slightly pink in sRGB), clamped to [0, 1] when `bounded` (reflectances) and at 0 otherwise
// (emitters, indices of refraction). `clamped`, when given, tells whether clamping happened.
Color spectrum_to_rgb_mitsuba3(const std::vector<std::pair<float, float>>& samples, bool bounded,
                               bool* clamped = nullptr);

// CIE 1931 colour matching functions, multi-lobe Gaussian fit of Wyman, Sloan and Shirley 2013,
// "Simple Analytic Approximations to the CIE XYZ Color Matching Functions" (JCGT 2(2)), eq. 2-4.
V3f cie_xyz_bar(float wavelength_nm);

}  // namespace darkroom
