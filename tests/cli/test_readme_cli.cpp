// The README as a user meets it: its table of contents leads to headings that exist, and the
// quick starts' commands run as printed (issue 13: a README restructured by hand rots first
// in its links and its copy-paste lines).
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_binary.hpp"

namespace {

using liquefy::test::run_liquefy;
using liquefy::test::slurp;
using liquefy::test::TempDir;
namespace fs = std::filesystem;

std::vector<std::string> readme_lines() {
  std::istringstream in(slurp(std::string(LIQUEFY_SOURCE_DIR) + "/README.md"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// GitHub's anchor of a heading: lower case, punctuation but '-' and '_' dropped, spaces to '-'.
std::string slug(const std::string& heading) {
  std::string s;
  for (const char c : heading) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '_')
      s += static_cast<char>(std::tolower(u));
    else if (c == ' ')
      s += '-';
  }
  return s;
}

TEST(ReadmeCli, ContentsLinksLeadToHeadings) {
  std::set<std::string> anchors;
  std::vector<std::string> links;
  bool fence = false;
  const std::regex link(R"(\]\(#([^)]+)\))");
  for (const auto& l : readme_lines()) {
    if (l.rfind("```", 0) == 0) fence = !fence;
    if (fence) continue;
    if (std::smatch m; std::regex_match(l, m, std::regex("#{1,4} (.*)"))) anchors.insert(slug(m[1]));
    for (auto it = std::sregex_iterator(l.begin(), l.end(), link); it != std::sregex_iterator(); ++it)
      links.push_back((*it)[1]);
  }
  EXPECT_GE(links.size(), 20u) << "the table of contents";
  for (const auto& a : links) EXPECT_TRUE(anchors.count(a)) << "README link #" << a << " leads to no heading";
}

// Every `build/liquefy` line of the quick starts, in order (the fit writes the calibration the
// next line reads), in a scratch directory that sees the repository's models/ and fits/. The
// sweep line is left out: it packs a bed for minutes, and SweepCli covers the command.
TEST(ReadmeCli, QuickStartCommandsRunAsPrinted) {
  const auto lines = readme_lines();
  std::vector<std::string> commands;
  bool in_quick = false, fence = false, continued = false;
  for (const auto& l : lines) {
    if (l.rfind("## ", 0) == 0) in_quick = l == "## Quick starts";
    if (!in_quick) continue;
    if (continued) {  // the rest of a command broken over lines with a trailing backslash
      commands.back().pop_back();
      commands.back() += " " + l.substr(l.find_first_not_of(' '));
    } else if (l.rfind("```", 0) == 0) {
      fence = !fence;
    } else if (fence && l.rfind("build/liquefy ", 0) == 0 && l.find(" sweep ") == std::string::npos) {
      commands.push_back(l);
    } else {
      continue;
    }
    continued = fence && !commands.empty() && !commands.back().empty() && commands.back().back() == '\\';
  }
  ASSERT_GE(commands.size(), 8u) << "the engineer's, the researcher's and the teacher's commands";
  TempDir d("readme_quick");
  for (const char* shared : {"models", "fits"})
    fs::create_directory_symlink(fs::path(LIQUEFY_SOURCE_DIR) / shared, d.path / shared);
  const std::regex output(R"(--(?:out|plot) (\S+))");
  for (const auto& c : commands) {
    const auto r = run_liquefy(c.substr(std::string("build/liquefy ").size()), d.path.string());
    EXPECT_EQ(r.code, 0) << c << "\n" << r.err;
    for (auto it = std::sregex_iterator(c.begin(), c.end(), output); it != std::sregex_iterator(); ++it)
      EXPECT_GT(fs::file_size(d.path / (*it)[1].str()), 0u) << c;
  }
}

}  // namespace
