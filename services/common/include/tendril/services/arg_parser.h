#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tendril::services {

/// The one command-line parser of Tendril's programs: each option says what
/// its value must be (a number in a range, an integer, one of some words, a
/// non-empty text), so a bad value is refused with a message naming the
/// option instead of silently becoming 0.
///
/// Options are `--name VALUE` or `--name=VALUE`; flags take no value; other
/// words are positional arguments, accepted only when Positionals() was
/// given somewhere to put them. `-h`/`--help` asks for the usage text.
class ArgParser {
 public:
  /// What Parse() decided.
  enum class Outcome { kRun, kHelp, kError };

  /// `program` prefixes every error; `usage` is printed for --help.
  ArgParser(std::string program, std::string usage);

  /// A flag: present sets *out to true.
  void Flag(const std::string& name, bool* out);
  /// A finite number in [min, max].
  void Number(const std::string& name, double* out, double min, double max);
  /// An integer in [min, max].
  void Integer(const std::string& name, long* out, long min, long max);
  /// A text; empty is refused unless allow_empty.
  void Text(const std::string& name, std::string* out,
            bool allow_empty = false);
  /// One of `choices`.
  void Choice(const std::string& name, std::string* out,
              std::vector<std::string> choices);
  /// A repeatable text option: each use appends.
  void Repeated(const std::string& name, std::vector<std::string>* out);
  /// Where positional arguments go (else they are refused).
  void Positionals(std::vector<std::string>* out);
  /// An option that must be given.
  void Require(const std::string& name);

  /// Parses argv[first …]. On kError, error() says what is wrong.
  Outcome Parse(int argc, const char* const* argv, int first = 1);
  /// True when `name` was given in the last Parse().
  bool Given(const std::string& name) const;
  const std::string& error() const { return error_; }
  const std::string& usage() const { return usage_; }

  /// Parse(), then the usual handling: prints the usage to stdout on
  /// --help (returns 0) or the error to stderr (returns 2); nullopt means
  /// run.
  std::optional<int> ParseOrExitCode(int argc, const char* const* argv,
                                     int first = 1);

 private:
  struct Option {
    bool takes_value = true;
    // Returns an empty string when the value is good, else why not.
    std::function<std::string(const std::string&)> set;
  };
  void Add(const std::string& name, Option option);

  std::string program_;
  std::string usage_;
  std::map<std::string, Option> options_;
  std::vector<std::string> required_;
  std::vector<std::string> given_;
  std::vector<std::string>* positionals_ = nullptr;
  std::string error_;
};

/// Parses a whole string as a finite double; nullopt when it is not one.
std::optional<double> ParseNumber(const std::string& text);
/// Parses a whole string as a base-10 integer; nullopt when it is not one.
std::optional<long> ParseInteger(const std::string& text);

}  // namespace tendril::services
