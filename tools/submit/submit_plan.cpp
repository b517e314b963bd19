// The plan's arithmetic and its files (submit_plan.h).
#include "tools/submit/submit_plan.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace darkroom::submit {
namespace fs = std::filesystem;

namespace {
constexpr const char* kPlanHeader = "darkroom-submit plan 1";

std::int64_t parse_count(const std::string& file, const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used == text.size() && value >= 0) return value;
  } catch (const std::exception&) {
  }
  fail("{}: {} '{}' is not a non-negative integer", file, key, text);
}
}  // namespace

std::vector<SampleRange> split_evenly(SampleRange whole, std::int64_t parts) {
  if (parts < 1 || parts > whole.count())
    fail("cannot split samples [{}, {}) into {} parts: each part needs at least one sample",
         whole.begin, whole.end, parts);
  std::vector<SampleRange> ranges;
  const std::int64_t base = whole.count() / parts, larger = whole.count() % parts;
  std::int64_t begin = whole.begin;
  for (std::int64_t i = 0; i < parts; ++i) {
    const std::int64_t end = begin + base + (i < larger ? 1 : 0);
    ranges.push_back({begin, end});
    begin = end;
  }
  return ranges;
}

std::vector<SampleRange> missing_ranges(std::int64_t total, std::vector<SampleRange> done,
                                        std::int64_t max_samples) {
  std::sort(done.begin(), done.end(),
            [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  std::vector<SampleRange> missing;
  auto add_hole = [&](std::int64_t begin, std::int64_t end) {
    if (end <= begin) return;
    const std::int64_t pieces = (end - begin + max_samples - 1) / max_samples;
    for (const SampleRange& r : split_evenly({begin, end}, pieces)) missing.push_back(r);
  };
  std::int64_t covered = 0;
  for (const SampleRange& r : done) {
    add_hole(covered, std::min(r.begin, total));
    covered = std::max(covered, r.end);
  }
  add_hole(covered, total);
  return missing;
}

std::string part_file_name(const Plan& plan, SampleRange range) {
  const int width = int(std::to_string(plan.total).size());
  return fmt::format("part_{:0{}}-{:0{}}.exr", range.begin, width, range.end, width);
}

bool parse_part_file_name(const std::string& name, SampleRange& range) {
  long long begin = 0, end = 0;
  int used = 0;
  if (std::sscanf(name.c_str(), "part_%lld-%lld.exr%n", &begin, &end, &used) != 2) return false;
  if (used != int(name.size()) || begin < 0 || end <= begin) return false;
  range = {begin, end};
  return true;
}

void write_text_file(const std::string& path, const std::string& text, bool executable) {
  const std::string temp = fmt::format("{}.tmp-{}", path, ::getpid());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) fail("cannot write {}: {}", path, std::strerror(errno));
  }
  if (executable) ::chmod(temp.c_str(), 0755);
  std::error_code error;
  fs::rename(temp, path, error);
  if (error) {
    fs::remove(temp, error);
    fail("cannot write {}: {}", path, error.message());
  }
}

bool has_plan(const std::string& dir) { return fs::exists(fs::path(dir) / "plan"); }

void write_plan(const std::string& dir, const Plan& plan) {
  std::ostringstream out;
  auto line = [&](const std::string& key, const std::string& value) {
    if (value.find('\n') != std::string::npos)
      fail("{} '{}' holds a line break: the plan keeps one value per line", key, value);
    out << key << ' ' << value << '\n';
  };
  out << kPlanHeader << '\n';
  line("scene", plan.scene);
  line("scene_hash", plan.scene_hash);
  line("total", std::to_string(plan.total));
  line("parts", std::to_string(plan.parts));
  line("seed", std::to_string(plan.seed));
  line("output", plan.output);
  line("render", plan.render_program);
  line("exrmerge", plan.exrmerge_program);
  for (const std::string& d : plan.defines) line("define", d);
  for (const std::string& a : plan.render_args) line("render_arg", a);
  write_text_file((fs::path(dir) / "plan").string(), out.str());
}

Plan read_plan(const std::string& dir) {
  const std::string file = (fs::path(dir) / "plan").string();
  std::ifstream in(file);
  if (!in) fail("{}: no plan here (is {} a darkroom-submit --outdir?)", file, dir);
  std::string header;
  std::getline(in, header);
  if (header != kPlanHeader) fail("{}: not a darkroom-submit plan (first line '{}')", file, header);
  Plan plan;
  std::string text;
  for (int number = 2; std::getline(in, text); ++number) {
    const std::size_t space = text.find(' ');
    const std::string key = text.substr(0, space);
    const std::string value = space == std::string::npos ? "" : text.substr(space + 1);
    if (key == "scene")
      plan.scene = value;
    else if (key == "scene_hash")
      plan.scene_hash = value;
    else if (key == "total")
      plan.total = parse_count(file, key, value);
    else if (key == "parts")
      plan.parts = int(parse_count(file, key, value));
    else if (key == "seed")
      plan.seed = std::uint32_t(parse_count(file, key, value));
    else if (key == "output")
      plan.output = value;
    else if (key == "render")
      plan.render_program = value;
    else if (key == "exrmerge")
      plan.exrmerge_program = value;
    else if (key == "define")
      plan.defines.push_back(value);
    else if (key == "render_arg")
      plan.render_args.push_back(value);
    else
      fail("{}:{}: unknown key '{}'", file, number, key);
  }
  if (plan.scene.empty() || plan.total < 1 || plan.parts < 1 || plan.parts > plan.total ||
      plan.render_program.empty() || plan.exrmerge_program.empty())
    fail("{}: incomplete plan (scene, total, parts, render and exrmerge are required)", file);
  return plan;
}

std::string round_file(const std::string& dir, int round) {
  return (fs::path(dir) / fmt::format("round-{}.ranges", round)).string();
}

void write_round(const std::string& dir, int round, const std::vector<SampleRange>& ranges) {
  std::string text;
  for (const SampleRange& r : ranges) text += fmt::format("{} {}\n", r.begin, r.end);
  write_text_file(round_file(dir, round), text);
}

std::vector<SampleRange> read_round(const std::string& dir, int round) {
  const std::string file = round_file(dir, round);
  std::ifstream in(file);
  if (!in) fail("{}: cannot read: {}", file, std::strerror(errno));
  std::vector<SampleRange> ranges;
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    long long begin = 0, end = 0;
    int used = 0;
    if (std::sscanf(text.c_str(), "%lld %lld%n", &begin, &end, &used) != 2 ||
        used != int(text.size()) || begin < 0 || end <= begin)
      fail("{}:{}: expected 'begin end' with begin < end, got '{}'", file, number, text);
    ranges.push_back({begin, end});
  }
  return ranges;
}

int latest_round(const std::string& dir) {
  int round = 0;
  while (fs::exists(round_file(dir, round + 1))) ++round;
  return round;
}

}  // namespace darkroom::submit
