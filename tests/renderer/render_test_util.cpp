#include "tests/renderer/render_test_util.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "common/error.h"
#include "common/partial_render.h"

namespace darkroom::testing {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string load_error(const std::string& file,
                       const std::map<std::string, std::string>& defines,
                       const std::string& root) {
  try {
    load_scene(file, defines, root);
  } catch (const UserError& e) {
    return e.what();
  }
  return {};
}

std::string scene_xml(int width, int height, const std::string& origin, const std::string& target,
                      const std::string& up, float fov, const std::string& body, int max_depth,
                      bool mitsuba3) {
  // The same scene in either dialect: Mitsuba 3's snake_case names, or 0.6's camelCase ones.
  const auto name = [&](const char* snake, const char* camel) { return mitsuba3 ? snake : camel; };
  return fmt::format(R"(<?xml version="1.0"?>
<scene version="{}">
  <integrator type="path"><integer name="{}" value="{}"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="{}"/>
    <transform name="{}"><{} origin="{}" target="{}" up="{}"/></transform>
    <sampler type="independent"><integer name="{}" value="4"/></sampler>
    <film type="hdrfilm"><integer name="width" value="{}"/><integer name="height" value="{}"/><rfilter type="box"/></film>
  </sensor>
{}
</scene>
)",
                     mitsuba3 ? "3.0.0" : "0.6.0", name("max_depth", "maxDepth"), max_depth, fov,
                     name("to_world", "toWorld"), name("lookat", "lookAt"), origin, target, up,
                     name("sample_count", "sampleCount"), width, height, body);
}

ChannelStats channel_stats(const Image& image, int c) {
  PartialRenderInfo info;
  load_partial_info(image.attributes, info);
  double n = double(info.samples);
  int m2 = image.channel_index(kMoment2Channels[c]);
  double sum = 0, var_sum = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      double m = image.at(x, y, c), s2 = image.at(x, y, m2);
      sum += m;
      double sample_var = n > 1 ? std::max(0.0, (s2 - m * m) * n / (n - 1)) : 0;
      var_sum += sample_var / n;
    }
  double pixels = double(image.pixel_count());
  return ChannelStats{sum / pixels, std::sqrt(var_sum) / pixels};
}

}  // namespace darkroom::testing
