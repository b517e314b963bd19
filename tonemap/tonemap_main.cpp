// tonemap: HDR image(s) in, display image(s) out. Parses options and calls run_batch().
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <exception>
#include <memory>
#include <optional>

#include "common/allocator.h"
#include "common/error.h"
#include "common/version.h"
#include "tonemap/batch.h"

namespace {

// The options whose text must become typed values after parsing.
struct TextOptions {
  std::string op = "reinhard";
  std::string bad_pixels = "clamp";
  std::string lum_weights;
  std::string encoding;
  std::optional<double> gamma, drago_start, drago_slope;
  std::optional<double> white;
  double view_exposure = 0;
  bool half = false;
  bool exact = false;
  int threads = 0;
  // durand --paper: the paper's mapping for each of these options not given beside it.
  bool durand_paper = false;
  CLI::Option *contrast = nullptr, *robust_range = nullptr, *base_floor = nullptr,
              *noise_snr = nullptr;
};

void add_options(CLI::App& app, darkroom::BatchOptions& o, TextOptions& t) {
  using namespace darkroom;
  app.add_option("inputs", o.inputs, "HDR images: EXR (any variant), Radiance .hdr, PFM, float TIFF")
      ->required();
  app.add_option("-o,--output", o.output,
                 "output file for one input; its extension picks the format. With several "
                 "operators: <stem>.<op><ext> beside it");
  app.add_option("--outdir", o.outdir, "output folder: <outdir>/<input stem>.<op>.<format>");
  app.add_option("--format", o.format, "format with --outdir: png, tif, jpg, exr, hdr, pfm")
      ->capture_default_str();
  app.add_option("--op", t.op, "operator: reinhard, reinhard-local, durand, drago; view transform: "
                 "agx, pbr-neutral, aces; or all")
      ->capture_default_str();
  app.add_flag("--exact", t.exact, "the reference path of each operator that has a fast one: direct "
               "convolution (reinhard-local), brute-force bilateral filter (durand, slow by design), "
               "eq. 4 at every pixel instead of its table (drago), the AgX curve per channel instead of its "
               "table (agx)");
  app.add_option("--threads", t.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-v,--verbose", o.verbose,
               "per input: size, luminance statistics, bad-pixel counts, time of each stage");

  const char* quality = "Quality (TMQI: Yeganeh & Wang 2013, the authors' reference conventions)";
  app.add_flag("--tmqi", o.tmqi, "print each output's score against its input on stdout, "
               "'<output>: TMQI Q=<q> S=<s> N=<n>' (8-bit PNG or TIFF outputs)")->group(quality);
  app.add_option("--tmqi-of", o.tmqi_of, "score these existing 8-bit pictures (e.g. another tool's) "
                 "against the one input, one line each as --tmqi prints them; writes nothing")
      ->group(quality);
  app.add_option("--sheet", o.sheet, "write a contact sheet (PNG, TIFF or JPEG) of the one input: every "
                 "operator's picture, 480 px wide, labelled with its name, TMQI and time, and the input's "
                 "luminance histogram and dynamic range; -o and --outdir become optional")
      ->group(quality);

  const char* in = "Input";
  app.add_option("--part", o.read.part, "EXR multipart: part name or index (default: first with RGB)")
      ->group(in);
  app.add_option("--view", o.read.view, "EXR multiview: view name (default: the default view)")->group(in);
  app.add_option("--bad-pixels", t.bad_pixels, kBadPixelPolicyHelp)->capture_default_str()->group(in);

  const char* out = "Output";
  app.add_option("--encoding", t.encoding, std::string(kDisplayEncodingHelp) +
                 "; default srgb for png/tif/jpg, linear for exr/hdr/pfm")->group(out);
  app.add_option("--gamma", t.gamma, "gamma G for --encoding gamma|drago (default 2.2); alone it "
                 "selects --encoding gamma (--gamma 1 = no gamma, the report's choice)")->group(out);
  app.add_option("--drago-start", t.drago_start, "end of the linear toe of --encoding drago "
                 "(default from gamma: 0.012 for 2.2)")->group(out);
  app.add_option("--drago-slope", t.drago_slope, "slope of the linear toe of --encoding drago "
                 "(default from gamma: 6.75 for 2.2)")->group(out);
  app.add_option("--bits", o.write.bits, "bits per channel of PNG and TIFF outputs: 8 or 16")
      ->capture_default_str()->check(CLI::IsMember({8, 16}))->group(out);
  app.add_flag("--half", t.half, "EXR outputs in half instead of float")->group(out);
  app.add_option("--compression", o.write.exr_compression,
                 "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab")
      ->capture_default_str()->group(out);
  app.add_option("--quality", o.write.jpeg_quality, "JPEG quality 1..100")
      ->capture_default_str()->check(CLI::Range(1, 100))->group(out);
  app.add_option("--png-level", o.write.png_level,
                 "PNG zlib compression level: 0 (stored, fastest) .. 9 (smallest); lower is much "
                 "faster on photographs (level 3: 13% larger, 3.6x faster on a 16.8-Mpx photograph)")
      ->capture_default_str()->check(CLI::Range(0, 9))->group(out);
  app.add_option("--png-filter", o.write.png_filter,
                 "PNG row filter: sampled (each 2-MB strip avg, or paeth deflated with rle where that "
                 "is smaller than avg would be: no larger than avg, often much faster), none, sub, up, "
                 "avg, paeth, or adaptive (libpng's heuristic, each row's best of the five)")
      ->capture_default_str()->check(CLI::IsMember({"sampled", "none", "sub", "up", "avg", "paeth", "adaptive"}))
      ->group(out);
  app.add_option("--png-strategy", o.write.png_strategy,
                 "PNG deflate strategy: sampled (each 2-MB strip of rows by whichever of rle and "
                 "filtered deflates an eighth of it, sampled across it, smaller), rle (zlib's run-length matches only: fastest, "
                 "smaller on noisy photographs, larger on renders and smooth or grey images) or "
                 "filtered (zlib's full search at --png-level, libpng's choice)")
      ->capture_default_str()->check(CLI::IsMember({"sampled", "rle", "filtered"}))->group(out);

  app.add_option("--lum-weights", t.lum_weights, std::string(kLuminanceWeightsHelp) +
                 " (default: reinhard for reinhard, reinhard-local and durand (the report's), "
                 "drago for drago)");
  app.add_option("--delta", o.settings.reinhard.delta,
                 "delta of the log-average exp(mean(log(delta + Lw))) (Reinhard 2002 eq. 1). 0: the "
                 "geometric mean of the non-black pixels, black ones left out, so scaling the "
                 "radiance changes nothing; the paper's 1e-6 counts black pixels as log(delta), "
                 "which is not scale-invariant")
      ->capture_default_str();

  const char* rh = "Reinhard 2002 (global)";
  app.add_option("--key", o.settings.reinhard.key, "key a, eq. 2 (0.045 ... 0.72 typical)")
      ->capture_default_str()->group(rh);
  app.add_option("--lwhite", t.white, "Lwhite of eq. 4 in scaled units (default: the largest "
                 "scaled luminance, so the brightest pixel maps to white); for reinhard-local it "
                 "selects the report's variant L(1 + L/Lwhite^2)/(1 + V1) (default: eq. 9)")->group(rh);
  app.add_flag("--auto", o.settings.reinhard.auto_estimate, kReinhardAutoHelp)->group(rh);
  app.add_option("--auto-low", o.settings.reinhard.auto_low_percentile,
                 "percentile taken as Lmin by --auto")->capture_default_str()->group(rh);
  app.add_option("--auto-high", o.settings.reinhard.auto_high_percentile,
                 "percentile taken as Lmax by --auto")->capture_default_str()->group(rh);

  const char* rl = "Reinhard 2002 (local dodging-and-burning; also takes --key, --lwhite)";
  ReinhardLocalParams& local = o.settings.reinhard_local;
  app.add_option("--phi", local.phi, "sharpening phi, eq. 7")->capture_default_str()->group(rl);
  app.add_option("--epsilon", local.epsilon, "threshold epsilon on |V|, eq. 8")
      ->capture_default_str()->group(rl);
  app.add_option("--epsilon-band", local.epsilon_band, "relative half-width beta in [0, 1) of the "
                 "band |V| in epsilon(1 +- beta) over which a scale's pass weight falls from 1 to 0 "
                 "(0: the paper's hard threshold)")->capture_default_str()->group(rl);
  app.add_option("--centre-ratio", local.centre_ratio, "ours, against a dark rim around small "
                 "bright sources: a scale passes eq. 8 only where its centre V1 is also within this "
                 "factor of the pixel's own L, and where even s_1 fails the pixel takes its own L "
                 "(0: the paper's scan, which keeps s_1 there)")->capture_default_str()->group(rl);
  app.add_option("--scales", local.scales, "number of scales s = first * ratio^k")
      ->capture_default_str()->group(rl);
  app.add_option("--first-scale", local.first_scale, "smallest scale s_1 in pixels")
      ->capture_default_str()->group(rl);
  app.add_option("--scale-ratio", local.scale_ratio, "ratio of successive scales")
      ->capture_default_str()->group(rl);

  const char* du = "Durand & Dorsey 2002 (bilateral)";
  DurandParams& durand = o.settings.durand;
  app.add_option("--sigma-spatial-fraction", durand.sigma_spatial_fraction,
                 "spatial sigma as a fraction of the image's larger side")
      ->capture_default_str()->group(du);
  app.add_option("--sigma-spatial", durand.sigma_spatial,
                 "spatial sigma in pixels (overrides the fraction; 0 = use the fraction)")->group(du);
  app.add_option("--sigma-range", durand.sigma_range, "range sigma in log10 units")
      ->capture_default_str()->group(du);
  t.contrast = app.add_option("--contrast", durand.contrast, "target contrast of the base layer "
                              "(ours; the paper's is 5, see --paper)")
                   ->capture_default_str()->group(du);
  t.robust_range = app.add_flag("--robust-range", durand.robust_range, "base range from percentiles "
                                "of log F instead of its min and max (on by default; "
                                "--robust-range=false: min and max)")->group(du);
  app.add_flag("--paper", t.durand_paper, "the paper's mapping: --contrast 5 over the base's min and "
               "max, --base-floor 0, --noise-snr 0 (each unless given)")->group(du);
  app.add_option("--robust-low", durand.robust_low_percentile, "low percentile of --robust-range")
      ->capture_default_str()->group(du);
  app.add_option("--robust-high", durand.robust_high_percentile, "high percentile of --robust-range")
      ->capture_default_str()->group(du);

  t.base_floor = app.add_option("--base-floor", durand.base_floor_stops, "ours, against dark noise: the base range "
                 "compressed to --contrast reaches at most this many stops below the "
                 "--base-floor-percentile of the luminance; darker base keeps the scene's contrast "
                 "(0 = the paper's min-max range, which lifts a noisy background to 1/contrast)")
      ->capture_default_str()->group(du);
  t.noise_snr = app.add_option("--noise-snr", durand.noise_snr, "ours, against lifted noise: where "
                 "the input's local signal is under SNR times its noise and the base is below its "
                 "median, an edge-preserving 5x5 smoothing of the picture; pixels at SNR or above "
                 "are not changed (0 = off)")->capture_default_str()->group(du);
  app.add_flag("--noise-by-level", durand.noise_by_level, "--noise-snr reads the larger of the "
               "local SNR and the SNR of the pixel's level by the image's own noise there (on by "
               "default; =false: the local SNR alone, which takes texture for noise)")->group(du);
  app.add_option("--base-floor-percentile", durand.floor_percentile,
                 "the luminance percentile --base-floor counts from (robust to a sun or hot pixels)")
      ->capture_default_str()->group(du);

  const char* vt = "View transforms (agx: Sobotka/Blender 4; pbr-neutral: Khronos; aces: Hill's fit)";
  app.add_option("--view-exposure", t.view_exposure, kViewExposureHelp)->capture_default_str()->group(vt);

  const char* dr = "Drago 2003";
  app.add_option("--exposure", o.settings.drago.exposure, "multiplies Lw/Lwa and Lwmax/Lwa")
      ->capture_default_str()->group(dr);
  app.add_option("--bias", o.settings.drago.bias, "bias b of the bias function, in (0, 1]")
      ->capture_default_str()->group(dr);
  app.add_option("--ldmax", o.settings.drago.ld_max, "display maximum luminance Ld_max, cd/m2")
      ->capture_default_str()->group(dr);
}

// Turns the text options into typed settings; throws UserError naming the option.
void resolve(darkroom::BatchOptions& o, const TextOptions& t) {
  using namespace darkroom;
  o.operators = parse_operators(t.op);
  o.bad_pixels = parse_bad_pixel_policy(t.bad_pixels);
  OperatorSettings& s = o.settings;
  s.reinhard.white = t.white;
  s.reinhard_local.white = t.white;
  s.reinhard_local.key = s.reinhard.key;
  s.reinhard_local.delta = s.drago.delta = s.reinhard.delta;
  if (t.durand_paper) {
    const DurandParams paper = DurandParams::paper();
    if (t.contrast->count() == 0) s.durand.contrast = paper.contrast;
    if (t.robust_range->count() == 0) s.durand.robust_range = paper.robust_range;
    if (t.base_floor->count() == 0) s.durand.base_floor_stops = paper.base_floor_stops;
    if (t.noise_snr->count() == 0) s.durand.noise_snr = paper.noise_snr;
  }
  s.reinhard_local.exact = s.durand.exact = s.drago.exact = s.agx.exact = t.exact;
  s.agx.exposure_stops = s.pbr_neutral.exposure_stops = s.aces.exposure_stops = t.view_exposure;
  if (!t.lum_weights.empty()) {
    const LuminanceWeights w = parse_luminance_weights(t.lum_weights);
    s.reinhard.weights = s.reinhard_local.weights = s.durand.weights = s.drago.weights = w;
  }
  if (!t.encoding.empty() || t.gamma || t.drago_start || t.drago_slope) {
    DisplayEncodingParams e;
    e.encoding = !t.encoding.empty() ? parse_display_encoding(t.encoding)
                 : (t.drago_start || t.drago_slope) ? DisplayEncoding::drago
                                                    : DisplayEncoding::gamma;
    if (t.gamma) e.gamma = *t.gamma;
    e.start = t.drago_start;
    e.slope = t.drago_slope;
    o.encoding = e;
  }
  o.write.exr_pixel_type = t.half ? ExrPixelType::Half : ExrPixelType::Float;
}

}  // namespace

int main(int argc, char** argv) {
  darkroom::keep_freed_memory();
  CLI::App app{"tonemap: HDR images to display images with the operators of Reinhard et al. 2002 "
               "(global and local), Durand & Dorsey 2002 and Drago et al. 2003, or the view transforms "
               "AgX, Khronos PBR Neutral and ACES. Output: -o OUTPUT (one input) or --outdir DIR; "
               "--tmqi-of scores pictures instead."};
  app.footer("Examples:\n  tonemap beauty.exr -o beauty.png\n"
             "  tonemap shots/*.exr --op all --outdir out --format tif --bits 16");
  app.set_version_flag("--version", fmt::format("Darkroom tonemap {}", darkroom::kVersion));
  darkroom::BatchOptions options;
  TextOptions text;
  add_options(app, options, text);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    resolve(options, text);
    options.progress = options.inputs.size() > 1 && !options.verbose && isatty(STDERR_FILENO);
    std::unique_ptr<tbb::global_control> threads;
    if (text.threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      text.threads);
    return darkroom::run_batch(options, stderr) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "tonemap: error: {}\n", e.what());
    return 2;
  }
}
