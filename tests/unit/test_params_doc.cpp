// Schema sanity (unique names, docs, defaults valid) and docs/parameters.md kept in step with the
// schema: the committed file must equal schema_markdown().
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "gadfly/params/parameters.hpp"

namespace gp = gadfly::params;

namespace {

const std::string kDocPath = std::string(GADFLY_SOURCE_DIR) + "/docs/parameters.md";

const std::string kMinimal =
    "InitCondFile ics.hdf5\n"
    "TimeBegin 0\n"
    "TimeMax 1\n"
    "TimeBetSnapshot 0.1\n";

bool type_matches(gp::ValueType t, const gp::Value& v) {
  switch (t) {
    case gp::ValueType::Int:
    case gp::ValueType::Bool:
      return std::holds_alternative<long long>(v);
    case gp::ValueType::Double:
      return std::holds_alternative<double>(v);
    case gp::ValueType::String:
      return std::holds_alternative<std::string>(v);
    case gp::ValueType::DoubleList:
      return std::holds_alternative<std::vector<double>>(v);
  }
  return false;
}

}  // namespace

TEST(ParamsSchema, NamesUniqueDocsPresentSectionsContiguous) {
  std::set<std::string> names, sections_seen;
  int last_section = -1;
  for (const gp::KeySpec& s : gp::schema()) {
    const std::string name(s.name);
    EXPECT_TRUE(names.insert(name).second) << "duplicate key " << name;
    EXPECT_FALSE(name.empty());
    EXPECT_EQ(name.find_first_of(" \t=%#"), std::string::npos) << name;
    EXPECT_FALSE(s.doc.empty()) << name;
    EXPECT_EQ(s.doc.find('\n'), std::string_view::npos) << name << ": doc must be one line";
    EXPECT_EQ(gp::find_key(s.name), &s);
    const int section = static_cast<int>(s.section);
    if (section != last_section) {
      const std::string sec(gp::section_name(s.section));
      EXPECT_TRUE(sections_seen.insert(sec).second) << "section " << sec << " is split";
      last_section = section;
    }
  }
  EXPECT_EQ(gp::find_key("NoSuchKey"), nullptr);
  EXPECT_GE(gp::schema().size(), 45u);
}

TEST(ParamsSchema, DefaultsHaveTheRightTypeAndPassTheirOwnChecks) {
  for (const gp::KeySpec& s : gp::schema()) {
    const std::string name(s.name);
    switch (s.presence) {
      case gp::Presence::Required:
        EXPECT_TRUE(std::holds_alternative<std::monostate>(s.default_value)) << name;
        break;
      case gp::Presence::Optional:
        EXPECT_TRUE(std::holds_alternative<std::monostate>(s.default_value)) << name;
        if (!s.default_from.empty()) {
          const gp::KeySpec* from = gp::find_key(s.default_from);
          ASSERT_NE(from, nullptr) << name;
          EXPECT_EQ(from->type, s.type) << name;
        }
        break;
      case gp::Presence::Defaulted: {
        ASSERT_TRUE(type_matches(s.type, s.default_value)) << name;
        const std::string text = gp::value_text(s.default_value);
        if (text.empty()) break;  // an empty string default cannot be written in a file
        // Writing the default explicitly must be accepted: it lies in its own range/set.
        if (name == "TimeBetSnapshot" || name == "TimeBegin" || name == "TimeMax" ||
            name == "InitCondFile")
          break;
        const gp::ParseResult r = gp::parse_text(kMinimal + name + " " + text + "\n", "d.param");
        EXPECT_TRUE(r.ok()) << name << ": " << gp::format_errors(r);
        break;
      }
    }
    if (s.type == gp::ValueType::DoubleList) {
      EXPECT_FALSE(s.allowed_counts.empty()) << name;
    }
    if (s.min.active && s.max.active) {
      EXPECT_LT(s.min.value, s.max.value) << name;
    }
  }
}

TEST(ParamsSchema, RequiredKeysAreReportedWhenMissing) {
  const gp::ParseResult r = gp::parse_text("% nothing\n", "empty.param");
  for (const gp::KeySpec& s : gp::schema()) {
    if (s.presence != gp::Presence::Required) continue;
    bool named = false;
    for (const std::string& e : r.errors)
      named |= e.find("missing required key '" + std::string(s.name) + "'") != std::string::npos;
    EXPECT_TRUE(named) << s.name;
  }
}

TEST(ParamsSchema, MarkdownListsEveryKeyAndSection) {
  const std::string md = gp::schema_markdown();
  for (const gp::KeySpec& s : gp::schema()) {
    EXPECT_NE(md.find("| `" + std::string(s.name) + "` |"), std::string::npos) << s.name;
    EXPECT_NE(md.find("\n## " + std::string(gp::section_name(s.section)) + "\n"),
              std::string::npos);
  }
}

TEST(ParamsDoc, CommittedDocMatchesSchema) {
  const std::string generated = gp::schema_markdown();
  if (std::getenv("GADFLY_REGENERATE_DOCS") != nullptr) {
    std::ofstream(kDocPath, std::ios::binary) << generated;
  }
  std::ifstream in(kDocPath, std::ios::binary);
  ASSERT_TRUE(in.good()) << kDocPath << " is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_TRUE(ss.str() == generated)
      << "docs/parameters.md differs from the schema (src/params/schema.cpp). Regenerate it with\n"
      << "  GADFLY_REGENERATE_DOCS=1 ./build/release/tests/test_params_doc\n"
      << "and commit the result.";
}
