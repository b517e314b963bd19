// The reference pages in docs/ cannot drift from the programs: every option a program's --help
// declares is named on its page, every option the page's tables list is one --help knows, and
// every relative link of README.md and docs/*.md reaches a file (and a heading, for #anchors).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;
using darkroom::testing::bin_path;
using darkroom::testing::run_command;

const fs::path kSourceDir = DARKROOM_SOURCE_DIR;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The option names CLI11 declares in --help: lines of the form "  -o,--output TEXT  help...".
std::set<std::string> declared_options(const std::string& help) {
  std::set<std::string> names;
  std::istringstream lines(help);
  std::string line;
  const std::regex declaration(R"(^  (-[^ ]+))");
  std::smatch match;
  while (std::getline(lines, line)) {
    if (!std::regex_search(line, match, declaration)) continue;
    std::stringstream names_list(match[1].str());
    std::string name;
    while (std::getline(names_list, name, ',')) names.insert(name);
  }
  return names;
}

// Whether `name` occurs in `text` as a whole option token (not as the prefix of a longer one).
bool mentions(const std::string& text, const std::string& name) {
  for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const auto is_name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-'; };
    const bool starts = at == 0 || !is_name_char(text[at - 1]);
    const std::size_t end = at + name.size();
    const bool ends = end == text.size() || !is_name_char(text[end]);
    if (starts && ends) return true;
  }
  return false;
}

// The options named in the first cell of the page's table rows ("| `--spp N` | ...").
std::set<std::string> tabled_options(const std::string& page) {
  std::set<std::string> names;
  std::istringstream lines(page);
  std::string line;
  const std::regex option(R"(`(--?[A-Za-z][A-Za-z0-9-]*))");
  while (std::getline(lines, line)) {
    if (line.rfind("| `-", 0) != 0) continue;
    const std::string first_cell = line.substr(0, line.find(" | ", 2));
    for (std::sregex_iterator it(first_cell.begin(), first_cell.end(), option), end; it != end; ++it)
      names.insert((*it)[1].str());
    // A cell may list several: "`--drago-start S`, `--drago-slope K`" or "`-o, --output FILE`".
    const std::regex bare(R"([ ,](--[A-Za-z][A-Za-z0-9-]*))");
    for (std::sregex_iterator it(first_cell.begin(), first_cell.end(), bare), end; it != end; ++it)
      names.insert((*it)[1].str());
  }
  return names;
}

struct ProgramPage {
  std::string program;
  std::string page;  // relative to the source folder
};
void PrintTo(const ProgramPage& p, std::ostream* out) { *out << p.program << " -> " << p.page; }

std::vector<ProgramPage> program_pages() {
  std::vector<ProgramPage> pages = {{"tonemap", "docs/tonemap.md"}};
#ifdef DARKROOM_WITH_RENDERER
  pages.push_back({"render", "docs/render.md"});
  pages.push_back({"exrmerge", "docs/exrmerge.md"});
  pages.push_back({"exrcompare", "docs/exrcompare.md"});
  pages.push_back({"darkroom-submit", "docs/darkroom-submit.md"});
  pages.push_back({"denoise", "docs/denoise.md"});
#endif
  return pages;
}

class ProgramPageTest : public ::testing::TestWithParam<ProgramPage> {};

TEST_P(ProgramPageTest, EveryHelpOptionIsOnThePageAndEveryTabledOptionExists) {
  const ProgramPage& p = GetParam();
  std::string help;
  ASSERT_EQ(run_command(bin_path(p.program) + " --help", &help), 0) << help;
  const std::string page = read_text(kSourceDir / p.page);
  ASSERT_FALSE(page.empty()) << p.page << " is missing or empty";

  const std::set<std::string> declared = declared_options(help);
  ASSERT_GE(declared.size(), 3u) << "no options parsed from --help:\n" << help;
  for (const std::string& name : declared)
    EXPECT_TRUE(mentions(page, name)) << p.page << " does not document " << p.program << " " << name;

  const std::set<std::string> tabled = tabled_options(page);
  EXPECT_FALSE(tabled.empty()) << p.page << " has no option table";
  for (const std::string& name : tabled)
    EXPECT_TRUE(mentions(help, name)) << p.page << " documents " << name << ", which " << p.program
                                      << " --help does not know";
}

INSTANTIATE_TEST_SUITE_P(Docs, ProgramPageTest, ::testing::ValuesIn(program_pages()),
                         [](const auto& test) {
                           std::string name = test.param.program;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

// GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens.
std::set<std::string> heading_anchors(const std::string& page) {
  std::set<std::string> anchors;
  std::istringstream lines(page);
  std::string line;
  bool in_code = false;
  while (std::getline(lines, line)) {
    if (line.rfind("```", 0) == 0) in_code = !in_code;
    if (in_code || line.empty() || line[0] != '#') continue;
    std::string title = line.substr(line.find_first_not_of('#'));
    std::string anchor;
    for (char c : title) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (std::isalnum(u)) anchor += static_cast<char>(std::tolower(u));
      else if (c == ' ' || c == '-') anchor += '-';
      else if (c == '_' || u >= 0x80) anchor += c;
    }
    while (!anchor.empty() && anchor.front() == '-') anchor.erase(anchor.begin());
    anchors.insert(anchor);
  }
  return anchors;
}

TEST(DocsLinks, EveryRelativeLinkReachesAFileAndItsHeading) {
  std::vector<fs::path> pages = {kSourceDir / "README.md", kSourceDir / "CHANGELOG.md"};
  for (const auto& entry : fs::directory_iterator(kSourceDir / "docs"))
    if (entry.path().extension() == ".md") pages.push_back(entry.path());
  ASSERT_GE(pages.size(), 8u);
  const std::regex link(R"(\]\(([^)#\s]*)(#[^)\s]*)?\))");
  int links = 0;
  for (const fs::path& page : pages) {
    const std::string text = read_text(page);
    for (std::sregex_iterator it(text.begin(), text.end(), link), end; it != end; ++it) {
      const std::string target = (*it)[1].str();
      const std::string anchor = (*it)[2].matched ? (*it)[2].str().substr(1) : "";
      if (target.find("://") != std::string::npos) continue;
      const fs::path file = target.empty() ? page : page.parent_path() / target;
      ++links;
      ASSERT_TRUE(fs::exists(file)) << page.filename() << " links to missing " << target;
      if (!anchor.empty() && file.extension() == ".md") {
        EXPECT_TRUE(heading_anchors(read_text(file)).count(anchor))
            << page.filename() << " links to #" << anchor << ", not a heading of " << target;
      }
    }
  }
  EXPECT_GT(links, 20);
}

}  // namespace
}  // namespace darkroom
