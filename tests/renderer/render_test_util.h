// Helpers for the renderer tests: scenes written as XML strings, image statistics with their
// Monte Carlo standard errors.
#pragma once

#include <map>
#include <string>

#include "common/image.h"
#include "renderer/render.h"
#include "renderer/scene/scene_parser.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {

void write_text(const std::string& path, const std::string& text);

// The UserError message of loading the scene file `file` (empty when it loads).
std::string load_error(const std::string& file,
                       const std::map<std::string, std::string>& defines = {},
                       const std::string& root = {});

// Fixture: scenes given as the body of a Mitsuba 3 file, written to s.xml in the test's folder.
class Mitsuba3BodyTest : public TempDirTest {
 protected:
  std::string write_scene(const std::string& body) {
    write_text(path("s.xml"), "<scene version=\"3.0.0\">\n" + body + "\n</scene>");
    return path("s.xml");
  }
  Scene scene_of(const std::string& body) { return load_scene(write_scene(body)); }
  // The UserError message of loading it (empty when it loads).
  std::string error_of(const std::string& body) { return load_error(write_scene(body)); }
};

// A complete scene file: a sensor (perspective, fov degrees, lookAt) with a film of w x h (and a
// box pixel filter: each pixel its own square),
// followed by `body` (shapes, BSDFs, emitters); a 0.6 file, or with `mitsuba3` a 3.0 one
// (snake_case names: the body must then use them too).
std::string scene_xml(int width, int height, const std::string& origin, const std::string& target,
                      const std::string& up, float fov, const std::string& body,
                      int max_depth = -1, bool mitsuba3 = false);

// Mean over all pixels of channel c, and the standard error of that mean from the moment2
// channel: each pixel's sample variance s^2 = n/(n-1) (m2 - m^2), var(mean) = sum(s^2 / n) / P^2.
struct ChannelStats {
  double mean = 0, standard_error = 0;
};
ChannelStats channel_stats(const Image& image, int channel);

}  // namespace darkroom::testing
