#include "tonemap/batch.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>

#include "common/error.h"
#include "common/parallel.h"
#include "common/version.h"
#include "tonemap/contact_sheet.h"
#include "tonemap/luminance.h"
#include "tonemap/tmqi.h"

namespace darkroom {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_float_format(const std::string& ext) { return ext == "exr" || ext == "hdr" || ext == "pfm"; }
bool is_integer_format(const std::string& ext) {
  return ext == "png" || ext == "tif" || ext == "tiff" || ext == "jpg" || ext == "jpeg";
}
void require_known_format(const std::string& ext, const std::string& what) {
  if (!is_float_format(ext) && !is_integer_format(ext))
    fail("{}: unknown output format '{}' (exr, hdr, pfm, png, tif, jpg)", what, ext);
}

// Straight colour for the operators: RGB / A where A > 0. Where A = 0 the colour is kept as it
// is: in an associated-alpha EXR that is light with no coverage (e.g. a flame's glow), which a
// division would turn into Inf.
void unpremultiply(Image& image) {
  if (!image.has_alpha()) return;
  parallel_for_rows(image.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < image.width; ++x) {
        float* p = image.pixel(x, y);
        if (p[3] > 0) {
          const float inv = 1.0f / p[3];
          p[0] *= inv, p[1] *= inv, p[2] *= inv;
        }
      }
  });
}

// The inverse of unpremultiply() (A = 0 colour again left as it is).
void premultiply(Image& image) {
  if (!image.has_alpha()) return;
  parallel_for_rows(image.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < image.width; ++x) {
        float* p = image.pixel(x, y);
        if (p[3] > 0) p[0] *= p[3], p[1] *= p[3], p[2] *= p[3];
      }
  });
}

DisplayEncodingParams encoding_for(const BatchOptions& options, const std::string& ext) {
  if (options.encoding) return *options.encoding;
  DisplayEncodingParams params;
  params.encoding = is_float_format(ext) ? DisplayEncoding::linear : DisplayEncoding::srgb;
  return params;
}

void print_statistics(std::FILE* log, const std::string& input, const Image& image,
                      const LuminanceWeights& weights, double delta) {
  const LuminanceStats s = luminance_stats(image, weights, delta);
  fmt::print(log, "{}: {}x{} {} channels, data window ({},{}) {}x{}, display window ({},{}) {}x{}\n",
             input, image.width, image.height, image.channels, image.data_window.x,
             image.data_window.y, image.data_window.width, image.data_window.height,
             image.display_window.x, image.display_window.y, image.display_window.width,
             image.display_window.height);
  fmt::print(log,
             "{}: luminance ({}) min {:.4g}, min>0 {:.4g}, max {:.4g}, log-average {:.4g} "
             "({}), dynamic range {:.1f} stops\n",
             input, format_luminance_weights(weights), s.min, s.min_positive, s.max, s.log_average,
             delta > 0 ? fmt::format("delta {:g}", delta) : std::string("of the non-black pixels"),
             s.dynamic_range_stops());
  fmt::print(log, "{}: pixels: {} NaN, {} +Inf, {} -Inf, {} negative, {} zero (of {})\n", input,
             s.nan, s.positive_infinite, s.negative_infinite, s.negative, s.zero, s.count);
}

void print_score(std::FILE* results, const std::string& picture, const TmqiScore& score) {
  fmt::print(results, "{}: TMQI Q={:.6f} S={:.6f} N={:.6f}\n", picture, score.q, score.s, score.n);
  std::fflush(results);
}

void fix_and_warn(const BatchOptions& options, const std::string& input, Image& image, std::FILE* log) {
  const BadPixelCounts bad = fix_bad_pixels(image, options.bad_pixels);
  const std::string warning = bad_pixel_warning(bad, options.bad_pixels);
  if (!warning.empty()) fmt::print(log, "tonemap: warning: {}: {}\n", input, warning);
}

// --tmqi-of: every picture scored against the one input, nothing written. Returns the failures.
int score_pictures(const BatchOptions& options, std::FILE* log, std::FILE* results) {
  const std::string& input = options.inputs.front();
  Image image = read_image(input, options.read);
  fix_and_warn(options, input, image, log);  // scored as the operators would see it (RGB as stored)
  const TmqiReference reference = tmqi_reference(image);
  int failures = 0;
  for (const std::string& picture : options.tmqi_of) {
    try {
      const Image ldr = read_image(picture);
      const auto bits = ldr.attributes.find(kBitsPerSampleAttribute);
      if (bits == ldr.attributes.end() || bits->second != AttributeValue(8))
        fail("{}: not an 8-bit image (TMQI is defined on 8-bit code values)", picture);
      print_score(results, picture, tmqi(reference, ldr));
    } catch (const UserError& e) {
      std::string message = e.what();
      if (message.find(picture) == std::string::npos) message = picture + ": " + message;
      fmt::print(log, "tonemap: error: {}\n", message);
      ++failures;
    }
  }
  return failures;
}

// One input, every operator. Throws UserError on the first failure.
void process_input(const BatchOptions& options, const std::string& input, std::FILE* log, std::FILE* results) {
  const std::vector<PlannedOutput> outputs = plan_outputs(options, input);
  for (const PlannedOutput& out : outputs)
    for (const std::string& other : options.inputs)
      if (!out.path.empty() && same_file(out.path, other))
        fail("{}: refusing to write over input {}", out.path, other);
  if (!options.sheet.empty() && same_file(options.sheet, input))
    fail("--sheet {}: refusing to write over input {}", options.sheet, input);

  StageTimes times;
  auto start = Clock::now();
  Image image = read_image(input, options.read);
  times.read = seconds_since(start);
  if (options.verbose) print_statistics(log, input, image, options.settings.reinhard.weights, options.settings.reinhard.delta);

  fix_and_warn(options, input, image, log);
  std::optional<TmqiReference> reference;
  const bool sheet = !options.sheet.empty();
  if (options.tmqi) reference = tmqi_reference(image);
  if (sheet && !reference && image.width >= kTmqiMinSide && image.height >= kTmqiMinSide) reference = tmqi_reference(image);
  std::optional<SheetInput> sheet_input;
  if (sheet) sheet_input = describe_input(image, fs::path(input).filename().string());
  std::vector<SheetPanel> panels;
  const DisplayEncodingParams sheet_encoding = encoding_for(options, "png");

  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const PlannedOutput& out = outputs[i];
    const std::string ext = out.path.empty() ? "png" : lower_extension(out.path);
    // The last operator may consume the input, unless the sheet needs it again for a second
    // encoding (its pictures are always encoded as a PNG would be).
    const bool reencode = sheet && !is_integer_format(ext);
    const bool last = i + 1 == outputs.size() && !reencode;
    const double before = times.tonemap;
    Image result = tonemap_image(last ? std::move(image) : image, out.op, options.settings,
                                 encoding_for(options, ext), ext == "exr", &times);
    const double seconds = times.tonemap - before;
    result.attributes["darkroom:input"] = fs::path(input).filename().string();
    result.attributes["darkroom:badPixels"] = std::string(to_string(options.bad_pixels));
    if (!out.path.empty()) {
      start = Clock::now();
      write_image(out.path, result, options.write);
      times.write += seconds_since(start);
      if (options.verbose) fmt::print(log, "{}: wrote {}\n", input, out.path);
    }
    // An 8-bit PNG or TIFF holds exactly these values' codes (write_image's quantisation).
    if (options.tmqi) print_score(results, out.path, tmqi(*reference, result));
    if (sheet) {
      SheetPanel panel{std::string(to_string(out.op)), reencode ? tonemap_image(image, out.op, options.settings, sheet_encoding, false)
                                                                : std::move(result),
                       std::nullopt, seconds};
      if (reference) panel.score = tmqi(*reference, panel.picture);
      panels.push_back(std::move(panel));
    }
  }
  if (sheet) {
    write_image(options.sheet, contact_sheet(*sheet_input, panels));
    if (options.verbose) fmt::print(log, "{}: wrote the contact sheet {}\n", input, options.sheet);
  }
  if (options.verbose)
    fmt::print(log, "{}: time read {:.3f} s, operator {:.3f} s, encode {:.3f} s, write {:.3f} s\n",
               input, times.read, times.tonemap, times.encode, times.write);
}

}  // namespace

void validate_batch(const BatchOptions& options) {
  if (options.inputs.empty()) fail("no input images given");
  if (!options.tmqi_of.empty()) {
    if (options.inputs.size() > 1)
      fail("--tmqi-of: scores pictures against one input, but {} inputs were given", options.inputs.size());
    if (!options.output.empty() || !options.outdir.empty() || options.tmqi)
      fail("--tmqi-of writes nothing: it takes no -o, --outdir or --tmqi");
    return;
  }
  if (!options.sheet.empty()) {
    if (options.inputs.size() > 1) fail("--sheet {}: makes the sheet of one input, but {} were given", options.sheet, options.inputs.size());
    if (!is_integer_format(lower_extension(options.sheet)))
      fail("--sheet {}: a contact sheet is a PNG, TIFF or JPEG", options.sheet);
  }
  if (!options.output.empty() && !options.outdir.empty())
    fail("name exactly one of -o OUTPUT (one input) or --outdir DIR");
  if (options.output.empty() && options.outdir.empty() && options.sheet.empty())
    fail("name exactly one of -o OUTPUT (one input) or --outdir DIR (or --sheet alone)");
  if (!options.output.empty()) {
    if (options.inputs.size() > 1)
      fail("-o {}: names one output but {} inputs were given; use --outdir DIR",
           options.output, options.inputs.size());
    require_known_format(lower_extension(options.output), "-o " + options.output);
  } else if (!options.outdir.empty()) {
    require_known_format(options.format, "--format");
  }
  if (options.operators.empty()) fail("--op: no operator chosen");
  if (options.tmqi) {
    if (options.output.empty() && options.outdir.empty()) fail("--tmqi: scores the outputs, but none is named (-o or --outdir)");
    const std::string ext = options.output.empty() ? options.format : lower_extension(options.output);
    if ((ext != "png" && ext != "tif" && ext != "tiff") || options.write.bits != 8)
      fail("--tmqi: scores 8-bit PNG or TIFF outputs (TMQI is defined on 8-bit code values); for "
           "other files, write them and score them with --tmqi-of");
  }
}

std::vector<PlannedOutput> plan_outputs(const BatchOptions& options, const std::string& input) {
  std::vector<PlannedOutput> plan;
  for (ToneOperator op : options.operators) {
    std::string path;
    if (options.output.empty() && options.outdir.empty()) {
      // --sheet alone: nothing written but the sheet
    } else if (!options.output.empty()) {
      if (options.operators.size() == 1) {
        path = options.output;
      } else {
        const fs::path out(options.output);
        path = (out.parent_path() / (out.stem().string() + "." + std::string(to_string(op)) +
                                     out.extension().string()))
                   .string();
      }
    } else {
      path = (fs::path(options.outdir) / (fs::path(input).stem().string() + "." +
                                          std::string(to_string(op)) + "." + options.format))
                 .string();
    }
    plan.push_back({op, path});
  }
  return plan;
}

Image operator_input_rgb(Image raw) {
  fix_bad_pixels(raw, BadPixelPolicy::clamp);
  unpremultiply(raw);
  Image rgb = Image::rgb(raw.width, raw.height);
  for (std::size_t i = 0; i < raw.pixel_count(); ++i)
    std::copy_n(&raw.pixels[i * std::size_t(raw.channels)], 3, &rgb.pixels[i * 3]);
  return rgb;
}

Image tonemap_image(Image image, ToneOperator op, const OperatorSettings& settings,
                    const DisplayEncodingParams& encoding, bool associated_output,
                    StageTimes* times) {
  auto start = Clock::now();
  image.attributes.clear();  // the input's header (compression, chromaticities...) is not ours
  unpremultiply(image);
  Attributes parameters = apply_operator(op, image, settings);
  if (times) times->tonemap += seconds_since(start);

  start = Clock::now();
  encode_display(image, encoding);
  if (associated_output) premultiply(image);
  if (times) times->encode += seconds_since(start);

  image.attributes = std::move(parameters);
  for (auto& [key, value] : display_encoding_attributes(encoding)) image.attributes[key] = value;
  image.attributes["darkroom:operator"] = std::string(to_string(op));
  image.attributes["darkroom:version"] = std::string(kVersion);
  image.attributes["Software"] = fmt::format("Darkroom tonemap {}", kVersion);
  return image;
}

int run_batch(const BatchOptions& options, std::FILE* log, std::FILE* results) {
  validate_batch(options);
  if (!options.tmqi_of.empty()) return score_pictures(options, log, results);
  if (!options.outdir.empty()) {
    std::error_code ec;
    fs::create_directories(options.outdir, ec);
    if (ec) fail("--outdir {}: cannot create the folder: {}", options.outdir, ec.message());
  }
  int failures = 0;
  const std::size_t n = options.inputs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& input = options.inputs[i];
    if (options.progress) fmt::print(log, "\r\x1b[K[{}/{}] {}", i + 1, n, input), std::fflush(log);
    try {
      process_input(options, input, log, results);
    } catch (const std::exception& e) {  // UserError, and e.g. bad_alloc on a huge image
      if (options.progress) fmt::print(log, "\r\x1b[K");
      std::string message = e.what();  // I/O errors name the file already; operators' do not
      if (message.find(input) == std::string::npos) message = input + ": " + message;
      fmt::print(log, "tonemap: error: {}\n", message);
      ++failures;
    }
  }
  if (options.progress)
    fmt::print(log, "\r\x1b[K{} of {} inputs done{}\n", n - failures, n,
               failures ? fmt::format(", {} failed", failures) : "");
  return failures;
}

}  // namespace darkroom
