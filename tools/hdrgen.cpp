// hdrgen: writes Darkroom's procedural HDR test scene (common/synthetic_sky.h) as a float EXR.
// The demo tone-maps it; the benchmarks use it at 16 megapixels.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <exception>

#include "common/image_io.h"
#include "common/synthetic_sky.h"

int main(int argc, char** argv) {
  CLI::App app{"hdrgen: write the procedural sky-and-sun HDR test scene as a float EXR"};
  darkroom::SyntheticSkyParams params;
  std::string output;
  bool latlong = false;
  app.add_flag("--latlong", latlong,
               "a clear-sky environment map (latitude-longitude, zenith at the top) instead; "
               "default size 256 x 128");
  app.add_option("--width", params.width, "width in pixels")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_option("--height", params.height, "height in pixels")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_option("-o,--output", output, "output EXR")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    darkroom::Image image;
    if (latlong) {
      darkroom::LatLongSkyParams sky;
      if (app.count("--width")) sky.width = params.width;
      if (app.count("--height")) sky.height = params.height;
      image = darkroom::make_latlong_sky(sky);
      image.attributes["darkroom:generator"] = std::string("hdrgen --latlong clear sky");
    } else {
      image = darkroom::make_synthetic_sky(params);
      image.attributes["darkroom:generator"] = std::string("hdrgen synthetic sky");
    }
    darkroom::write_image(output, image);
  } catch (const std::exception& e) {
    fmt::print(stderr, "hdrgen: {}\n", e.what());
    return 1;
  }
  return 0;
}
