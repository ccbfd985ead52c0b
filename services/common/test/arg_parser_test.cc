#include "tendril/services/arg_parser.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tendril::services {
namespace {

struct Parsed {
  bool flag = false;
  double number = 1.5;
  long integer = 7;
  std::string text = "default";
  std::string choice = "nearest";
  std::vector<std::string> repeated, positionals;
};

ArgParser MakeParser(Parsed* p) {
  ArgParser a("prog", "usage: prog\n");
  a.Flag("--flag", &p->flag);
  a.Number("--number", &p->number, 0.0, 10.0);
  a.Integer("--integer", &p->integer, 0, 232);
  a.Text("--text", &p->text);
  a.Choice("--choice", &p->choice, {"nearest", "farthest", "random"});
  a.Repeated("--topic", &p->repeated);
  a.Positionals(&p->positionals);
  return a;
}

ArgParser::Outcome Parse(ArgParser* a, std::vector<const char*> argv) {
  argv.insert(argv.begin(), "prog");
  return a->Parse(static_cast<int>(argv.size()), argv.data());
}

TEST(ArgParserTest, DefaultsStayWhenNothingIsGiven) {
  Parsed p;
  ArgParser a = MakeParser(&p);
  EXPECT_EQ(Parse(&a, {}), ArgParser::Outcome::kRun);
  EXPECT_FALSE(p.flag);
  EXPECT_EQ(p.number, 1.5);
  EXPECT_EQ(p.integer, 7);
  EXPECT_FALSE(a.Given("--number"));
}

TEST(ArgParserTest, ParsesEveryKindInBothSpellings) {
  Parsed p;
  ArgParser a = MakeParser(&p);
  EXPECT_EQ(
      Parse(&a, {"--flag", "--number", "2.5", "--integer=232", "--text", "x y",
                 "--choice=random", "--topic", "a", "scene.yaml", "--topic=b"}),
      ArgParser::Outcome::kRun);
  EXPECT_TRUE(p.flag);
  EXPECT_EQ(p.number, 2.5);
  EXPECT_EQ(p.integer, 232);
  EXPECT_EQ(p.text, "x y");
  EXPECT_EQ(p.choice, "random");
  EXPECT_EQ(p.repeated, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(p.positionals, (std::vector<std::string>{"scene.yaml"}));
  EXPECT_TRUE(a.Given("--integer"));
}

TEST(ArgParserTest, RefusesBadValuesNamingTheOption) {
  const std::vector<std::vector<const char*>> bad = {
      {"--number", "abc"},
      {"--number", "nan"},
      {"--number", "inf"},
      {"--number", "11"},
      {"--number", "-0.1"},
      {"--number", "1e400"},
      {"--number", ""},
      {"--number", " 1"},
      {"--number", "2x"},
      {"--integer", "1.5"},
      {"--integer", "233"},
      {"--integer", "-1"},
      {"--integer", "99999999999999999999"},
      {"--text", ""},
      {"--choice", "closest"},
      {"--topic", ""},
      {"--number"},
  };
  for (const auto& argv : bad) {
    Parsed p;
    ArgParser a = MakeParser(&p);
    EXPECT_EQ(Parse(&a, argv), ArgParser::Outcome::kError) << argv[0];
    EXPECT_NE(a.error().find(argv[0]), std::string::npos) << a.error();
    EXPECT_EQ(p.number, 1.5);  // Nothing half-set.
    EXPECT_EQ(p.integer, 7);
  }
}

TEST(ArgParserTest, RefusesUnknownOptionsStrayDashesAndFlagValues) {
  for (const std::vector<const char*>& argv :
       std::vector<std::vector<const char*>>{
           {"--bogus"}, {"-x"}, {"--"}, {"--flag=1"}}) {
    Parsed p;
    ArgParser a = MakeParser(&p);
    EXPECT_EQ(Parse(&a, argv), ArgParser::Outcome::kError) << argv[0];
    EXPECT_FALSE(a.error().empty());
  }
}

TEST(ArgParserTest, PositionalsAreRefusedWhereNoneAreTaken) {
  bool flag = false;
  ArgParser a("prog", "");
  a.Flag("--flag", &flag);
  EXPECT_EQ(Parse(&a, {"stray"}), ArgParser::Outcome::kError);
  EXPECT_NE(a.error().find("stray"), std::string::npos);
}

TEST(ArgParserTest, RequiredOptionsAndHelp) {
  std::string scene;
  ArgParser a("prog", "usage");
  a.Text("--scene", &scene);
  a.Require("--scene");
  EXPECT_EQ(Parse(&a, {}), ArgParser::Outcome::kError);
  EXPECT_NE(a.error().find("--scene is required"), std::string::npos);
  EXPECT_EQ(Parse(&a, {"--scene", "s.yaml"}), ArgParser::Outcome::kRun);
  EXPECT_EQ(Parse(&a, {"--help"}), ArgParser::Outcome::kHelp);
  EXPECT_EQ(Parse(&a, {"-h", "--bogus"}), ArgParser::Outcome::kHelp);
}

TEST(ArgParserTest, ExitCodes) {
  std::string scene;
  ArgParser a("prog", "usage\n");
  a.Text("--scene", &scene);
  const char* help[] = {"prog", "--help"};
  EXPECT_EQ(a.ParseOrExitCode(2, help), 0);
  const char* bad[] = {"prog", "--bogus"};
  EXPECT_EQ(a.ParseOrExitCode(2, bad), 2);
  const char* good[] = {"prog", "--scene", "x"};
  EXPECT_FALSE(a.ParseOrExitCode(3, good).has_value());
}

TEST(ArgParserTest, DeclaringAnOptionTwiceIsAProgrammingError) {
  bool f = false;
  ArgParser a("prog", "");
  a.Flag("--flag", &f);
  EXPECT_THROW(a.Flag("--flag", &f), std::logic_error);
  EXPECT_THROW(a.Flag("flag", &f), std::logic_error);
}

TEST(ParseNumberTest, WholeStringsOnly) {
  EXPECT_EQ(ParseNumber("0.25"), 0.25);
  EXPECT_EQ(ParseNumber("-3e2"), -300.0);
  EXPECT_FALSE(ParseNumber("0.25m"));
  EXPECT_FALSE(ParseNumber(""));
  EXPECT_EQ(ParseInteger("42"), 42);
  EXPECT_FALSE(ParseInteger("42.0"));
  EXPECT_FALSE(ParseInteger("0x10"));
}

}  // namespace
}  // namespace tendril::services
