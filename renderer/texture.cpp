#include "renderer/texture.h"

#include <cmath>

#include "common/error.h"
#include "common/image_io.h"
#include "renderer/color.h"

namespace darkroom {

namespace {

V2f apply_to_uv(const M44f& to_uv, const V2f& uv) {
  V3f p = transform_point(to_uv, V3f(uv.x, uv.y, 0));
  return V2f(p.x, p.y);
}

// A texel index along an axis of n texels, for any integer i, by the wrap mode.
int wrap_index(int i, int n, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::Clamp:
      return std::clamp(i, 0, n - 1);
    case TextureWrap::Mirror: {
      int m = ((i % (2 * n)) + 2 * n) % (2 * n);
      return m < n ? m : 2 * n - 1 - m;
    }
    case TextureWrap::Repeat:
      break;
  }
  return ((i % n) + n) % n;
}

Color bitmap_lookup(const BitmapTexture& t, const V2f& uv_in) {
  if (t.width == 0 || t.height == 0) return Color(0);
  V2f uv = apply_to_uv(t.to_uv, uv_in);
  // Far outside [0, 1) float has no fraction left; keep the index arithmetic in int range.
  if (!(std::fabs(uv.x) < 1e6f && std::fabs(uv.y) < 1e6f)) return Color(0);
  auto texel = [&](int xi, int yi) {
    return (*t.texels)[std::size_t(wrap_index(yi, t.height, t.wrap)) * t.width +
                       wrap_index(xi, t.width, t.wrap)];
  };
  if (t.filter == TextureFilter::Nearest)
    return texel(int(std::floor(uv.x * float(t.width))), int(std::floor(uv.y * float(t.height))));
  // Texel centres at half-integers.
  float x = uv.x * float(t.width) - 0.5f, y = uv.y * float(t.height) - 0.5f;
  int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  float fx = x - float(x0), fy = y - float(y0);
  return (texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx) * fy;
}

// d luminance / d(u, v) of the bilinear interpolation at uv_in: the four texels' differences
// weighted by the other axis's bilinear weights, per texel, times the resolution and to_uv.
V2f bitmap_gradient(const BitmapTexture& t, const V2f& uv_in) {
  if (t.width == 0 || t.height == 0 || t.filter == TextureFilter::Nearest) return V2f(0, 0);
  const V2f uv = apply_to_uv(t.to_uv, uv_in);
  if (!(std::fabs(uv.x) < 1e6f && std::fabs(uv.y) < 1e6f)) return V2f(0, 0);
  auto texel = [&](int xi, int yi) {
    return luminance((*t.texels)[std::size_t(wrap_index(yi, t.height, t.wrap)) * t.width +
                                 wrap_index(xi, t.width, t.wrap)]);
  };
  const float x = uv.x * float(t.width) - 0.5f, y = uv.y * float(t.height) - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - float(x0), fy = y - float(y0);
  const float f00 = texel(x0, y0), f10 = texel(x0 + 1, y0), f01 = texel(x0, y0 + 1),
              f11 = texel(x0 + 1, y0 + 1);
  // Per texel along x and y...
  const float dx = (1 - fy) * (f10 - f00) + fy * (f11 - f01);
  const float dy = (1 - fx) * (f01 - f00) + fx * (f11 - f10);
  // ...then per unit of to_uv's image, and back through its linear part (row vectors:
  // u' = u m00 + v m10 + ..., v' = u m01 + v m11 + ...).
  const float du_ = dx * float(t.width), dv_ = dy * float(t.height);
  const M44f& m = t.to_uv;
  return V2f(du_ * m[0][0] + dv_ * m[0][1], du_ * m[1][0] + dv_ * m[1][1]);
}

Color checkerboard_lookup(const CheckerboardTexture& t, const V2f& uv_in) {
  V2f uv = apply_to_uv(t.to_uv, uv_in);
  auto upper_half = [&](float x) {
    float whole = t.truncate ? std::trunc(x) : std::floor(x);
    float f = x - whole;
    return t.truncate && x < 0 ? f <= -0.5f : f > 0.5f;
  };
  return upper_half(uv.x) == upper_half(uv.y) ? t.color0 : t.color1;
}

}  // namespace

Color eval_texture_lookup(const Texture& texture, const TextureCoords& at) {
  return std::visit(
      [&](const auto& t) -> Color {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, ConstantTexture>) {
          return t.value;
        } else if constexpr (std::is_same_v<T, BitmapTexture>) {
          return bitmap_lookup(t, at.uv);
        } else if constexpr (std::is_same_v<T, CheckerboardTexture>) {
          return checkerboard_lookup(t, at.uv);
        } else if constexpr (std::is_same_v<T, MeshAttributeTexture>) {
          return eval_mesh_attribute(t.name, at.mesh) * t.scale;
        } else {
          return marble(t.marble, at.object_point);
        }
      },
      texture);
}

V2f eval_texture_gradient(const Texture& texture, const TextureCoords& at) {
  if (const auto* bitmap = std::get_if<BitmapTexture>(&texture))
    return bitmap_gradient(*bitmap, at.uv);
  return V2f(0, 0);
}

Color texture_mean(const Texture& texture) {
  return std::visit(
      [&](const auto& t) -> Color {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, ConstantTexture>) {
          return t.value;
        } else if constexpr (std::is_same_v<T, BitmapTexture>) {
          Color sum(0);
          for (const Color& c : *t.texels) sum += c;
          return t.texels->empty() ? Color(0) : sum / float(t.texels->size());
        } else if constexpr (std::is_same_v<T, CheckerboardTexture>) {
          return (t.color0 + t.color1) * 0.5f;
        } else if constexpr (std::is_same_v<T, MeshAttributeTexture>) {
          return Color(0.5f);
        } else {
          // Over many vein periods: a fixed lattice of 16^3 points through the unit cube of
          // object space (scaled), enough for the light-power estimate it serves.
          Color sum(0);
          constexpr int n = 16;
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
              for (int k = 0; k < n; ++k)
                sum += marble(t.marble, V3f(float(i) + 0.5f, float(j) + 0.5f, float(k) + 0.5f) /
                                            float(n) * 2.0f - V3f(1));
          return sum / float(n * n * n);
        }
      },
      texture);
}

BitmapTexture load_bitmap_texture(const std::string& path, bool raw) {
  const Image image = read_image(path);
  const auto bits = image.attributes.find(kBitsPerSampleAttribute);
  const auto space = image.attributes.find(kColourSpaceAttribute);
  const std::string* space_name =
      space != image.attributes.end() ? std::get_if<std::string>(&space->second) : nullptr;
  const bool linear = space_name && (*space_name == "Linear" || *space_name == "linear");
  // 8- and 16-bit files hold sRGB-encoded values unless they say otherwise (Mitsuba's rule);
  // float files (EXR, .hdr, PFM) are linear.
  const bool encoded = !raw && bits != image.attributes.end() && !linear;
  auto texels = std::make_shared<std::vector<Color>>(image.pixel_count());
  for (std::size_t i = 0; i < texels->size(); ++i) {
    const float* p = image.pixels.data() + i * image.channels;
    Color c(p[0], p[1], p[2]);  // read_image gives RGB or RGBA (grey files expanded)
    (*texels)[i] = encoded ? srgb_to_linear(c) : c;
  }
  BitmapTexture t;
  t.texels = std::move(texels);
  t.width = image.width;
  t.height = image.height;
  return t;
}

}  // namespace darkroom
